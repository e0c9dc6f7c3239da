"""One loop checked whole: margins and the closed loop's eigenvalues together (docs/control.md §5).

A loop with good-looking margins can be unstable: an open loop with unstable poles needs encirclements
of −1 that no single crossing shows.  :func:`check_loop` takes both the margins of the broken loop and
the eigenvalues of the closed loop; :meth:`LoopCheck.require` refuses an unstable closed loop whatever
its margins, and a stable one that misses a bound of the :class:`DesignSpec`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .._threads import single_threaded
from .._typing import ComplexArray, FloatArray
from ..errors import DesignError
from .loops import Block, Realised, closed_loop_eigenvalues, is_stable, siso_loop
from .margins import LoopMargins, loop_margins
from .plant import DiscretePlant
from .spec import DesignSpec

__all__ = ["LoopCheck", "check_loop", "spec_violations"]


def spec_violations(m: LoopMargins, spec: DesignSpec, dt: float) -> dict[str, float]:
    """Each bound of ``spec`` that the margins miss, with the shortfall (dB, degrees, periods, ratio)."""
    out = {}
    gm = abs(m.gain_margin_db)
    if gm < spec.gain_margin_db:
        out["|gain margin| [dB]"] = spec.gain_margin_db - gm
    pm = math.degrees(m.phase_margin)
    if pm < spec.phase_margin_deg:
        out["phase margin [deg]"] = spec.phase_margin_deg - pm
    if m.disk_margin < spec.disk_margin:
        out["disk margin"] = spec.disk_margin - m.disk_margin
    if m.delay_margin / dt < spec.delay_margin_periods:
        out["delay margin [loop periods]"] = spec.delay_margin_periods - m.delay_margin / dt
    if m.sensitivity_peak_db > spec.sensitivity_peak_db:
        out["sensitivity peak [dB]"] = m.sensitivity_peak_db - spec.sensitivity_peak_db
    return out


@dataclass(frozen=True)
class LoopCheck:
    """Margins of the broken loop, eigenvalues (z) of the closed loop, and what fails."""

    margins: LoopMargins
    eigenvalues: ComplexArray
    stable: bool
    violations: dict[str, float]

    def require(self) -> None:
        """Raise :class:`DesignError` for an unstable closed loop or a missed bound."""
        m = self.margins
        if not self.stable:
            rho = float(np.max(np.abs(self.eigenvalues)))
            raise DesignError(
                f"the closed loop is unstable (largest |z| = {rho:.6g} > 1) although the broken loop shows phase "
                f"margin {math.degrees(m.phase_margin):.4g} deg and gain margin {m.gain_margin_db:.4g} dB: margins "
                "alone do not prove stability (an unstable open loop needs encirclements of -1); refused")
        if self.violations:
            worst = ", ".join(f"{k} short by {v:.3g}" for k, v in self.violations.items())
            raise DesignError(f"the loop misses its specification: {worst}; refused")


@single_threaded
def check_loop(plant: DiscretePlant, blocks: Sequence[Block], input: str, omega: FloatArray,
               spec: DesignSpec | None = None) -> LoopCheck:
    """Check the loop of ``blocks`` broken at ``input``: margins, closed-loop eigenvalues, violations."""
    spec = DesignSpec() if spec is None else spec
    margins = loop_margins(siso_loop(plant, blocks, input), omega)
    realised = [Realised(b.input, (b.signal,), b.tf.state_space()) for b in blocks]
    eig = closed_loop_eigenvalues(plant, realised)
    return LoopCheck(margins, eig, is_stable(eig), spec_violations(margins, spec, plant.dt))
