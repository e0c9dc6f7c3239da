"""The design specification: hard constraints, the crossover target and the robust requirements.

Defaults (docs/control.md §6): gain margin ≥ 6 dB and phase margin ≥ 45° (MIL-F-9490D, ADS-33's
bandwidth definition), symmetric disk margin α ≥ 0.5 (±4.4 dB and ±28° at once), delay margin ≥ 2 loop
periods, sensitivity peak ≤ 6 dB, the attitude disturbance-rejection peak DRP ≤ 6 dB (CONDUIT's DRP
threshold is not settled in the sources, so it defaults to the sensitivity bound), closed loop stable;
robust worst case over the draws: phase margin ≥ 40°, gain margin ≥ 5 dB.  A TOML file overrides any of
them in a ``[spec]`` table with the same names.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from pathlib import Path

from .._toml import read_toml
from ..errors import ArgumentError

__all__ = ["DesignSpec"]


@dataclass(frozen=True)
class DesignSpec:
    """Hard constraints and targets.  Margins in the units of their names (dB, degrees, periods)."""

    gain_margin_db: float = 6.0
    phase_margin_deg: float = 45.0
    disk_margin: float = 0.5
    delay_margin_periods: float = 2.0
    sensitivity_peak_db: float = 6.0
    drp_db: float = 6.0
    crossover_rad_s: float = 0.0  # 0: from the rotor mode and the loop rate (docs/control.md §6)
    robust_phase_margin_deg: float = 40.0
    robust_gain_margin_db: float = 5.0
    draws: int = 256
    seed: int = 0

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
                raise ArgumentError(f"spec {f.name} = {v!r}; expected a finite number >= 0")
        if self.disk_margin >= 2.0:
            raise ArgumentError(f"spec disk_margin = {self.disk_margin}; expected < 2 (alpha of a symmetric disk)")
        if int(self.draws) != self.draws or int(self.seed) != self.seed:
            raise ArgumentError(f"spec draws = {self.draws!r}, seed = {self.seed!r}; expected integers")
        if self.draws < 1:
            raise ArgumentError(f"spec draws = {self.draws!r}; expected at least 1 robust draw")

    @classmethod
    def from_toml(cls, path: str | Path) -> DesignSpec:
        """Read a ``[spec]`` table; unknown keys are refused."""
        data = read_toml(path, what="design spec", expected="a TOML file with a [spec] table", error=ArgumentError)
        table = data.get("spec")
        if not isinstance(table, dict):
            raise ArgumentError(f"{str(path)!r} has no [spec] table; expected keys among {[f.name for f in fields(cls)]}")
        unknown = sorted(set(table) - {f.name for f in fields(cls)})
        if unknown:
            raise ArgumentError(f"{str(path)!r}: unknown spec keys {unknown}; known: {[f.name for f in fields(cls)]}")
        return replace(cls(), **table)

    def to_dict(self) -> dict[str, float]:
        return {f.name: getattr(self, f.name) for f in fields(self)}
