"""What a fleet run identifies: one :class:`FleetEntry` per identification, from a manifest or from plain logs.

A manifest is a TOML or a CSV file.  TOML::

    [defaults]                      # optional: what every entry inherits
    start = "r50-hover"             # preset name or model TOML (relative to the manifest's folder)
    fix = ["tau_ped=0"]

    [[entry]]
    vehicle = "heli-01"
    flight = "2026-12-01a"          # a date or a flight id; flights of a vehicle are compared in this order
    files = ["sweep_lat.csv", "sweep_lon.csv"]   # the sweeps of one identification
    mapping = "columns.toml"        # optional: column layout of the CSV tables

    design = "ardupilot-heli"       # optional: also design the rate/attitude gains (or "px4")
    mixer_gain = 1.0                # required with design: model input per unit of normalised output
    design_spec = "spec.toml"       # optional: the design's constraints (minirotor.control.DesignSpec)

CSV: one row per entry with the columns ``vehicle, flight, files`` (``;`` between files) and optionally
``start, mapping, fix, free, window, band_all, fixed_delays, design, mixer_gain, design_spec`` (``;``
between list items).  Relative paths
are taken from the manifest's folder.  Plain log arguments make one entry per file (the vehicle is the
file's folder name, the flight its stem).

Every key is checked: an unknown key, a wrong type or an empty file list is an
:class:`~minirotor.errors.ArgumentError` naming the entry and the key, before any work starts.
"""

from __future__ import annotations

import csv
import hashlib
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from .._toml import read_toml
from ..errors import ArgumentError, MinirotorError

__all__ = ["FleetEntry", "read_manifest", "entries_from_logs", "ENTRY_OPTIONS", "DESIGN_TARGETS", "MAX_ENTRIES"]

ENTRY_OPTIONS = ("start", "mapping", "fix", "free", "window", "band_all", "fixed_delays", "design", "mixer_gain",
                 "design_spec")
"""Per-entry options (also ``[defaults]``): the ``identify`` options of the same name, and the ``design``
verb's ``--target``, ``--mixer-gain`` and ``--spec``."""
DESIGN_TARGETS = ("ardupilot-heli", "px4")
MAX_ENTRIES = 100_000
"""Largest number of entries of one run (a manifest is read whole; a row per entry stays in memory)."""


@dataclass(frozen=True, slots=True)
class FleetEntry:
    """One identification of a fleet: a vehicle's flight, its log files and how to identify them.

    Paths are absolute (resolved against the manifest's folder), so a worker on another machine that
    sees the same file system reads its own files; nothing but this small object is shipped to it.
    """

    vehicle: str
    flight: str
    files: tuple[str, ...]
    start: str
    mapping: str | None = None
    fix: tuple[str, ...] = ()
    free: tuple[str, ...] = ()
    window: tuple[float | None, float | None] | None = None
    band_all: tuple[float, float] | None = None
    fixed_delays: bool = False
    design: str | None = None
    mixer_gain: float | None = None
    design_spec: str | None = None
    checksums: Mapping[str, str] = field(default_factory=dict)

    @property
    def label(self) -> str:
        return f"{self.vehicle}/{self.flight}"

    def options(self) -> dict[str, Any]:
        """The identification options of this entry (JSON-ready), as the table records them."""
        return {"start": self.start, "mapping": self.mapping, "fix": list(self.fix), "free": list(self.free),
                "window": list(self.window) if self.window else None,
                "band_all": list(self.band_all) if self.band_all else None, "fixed_delays": self.fixed_delays,
                **({"design": self.design, "mixer_gain": self.mixer_gain, "design_spec": self.design_spec}
                   if self.design is not None else {})}

    def with_checksums(self) -> FleetEntry:
        """This entry with the SHA-256 of every file it reads (logs, mapping, start model file).

        A file that cannot be read gets the checksum ``"unreadable: <reason>"``: the entry then fails in
        its own row when it runs, and runs again once the file can be read (its checksum, so its key, changes).
        """
        sums = {}
        paths = [*self.files, *([self.mapping] if self.mapping else []),
                 *([self.start] if _is_file_spec(self.start) else []),
                 *([self.design_spec] if self.design_spec else [])]
        for p in paths:
            sums[p] = file_sha256(p)
        return replace(self, checksums=sums)

    @property
    def key(self) -> str:
        """SHA-256 of what determines the result: vehicle, flight, options and the inputs' checksums."""
        text = json.dumps({"vehicle": self.vehicle, "flight": self.flight, "options": self.options(),
                           "files": list(self.files), "checksums": dict(sorted(self.checksums.items()))},
                          sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()


def file_sha256(path: str) -> str:
    """The SHA-256 of a file, read in 1 MiB blocks; ``"unreadable: ..."`` when it cannot be read."""
    h = hashlib.sha256()
    try:
        if not Path(path).is_file():
            return "unreadable: not a regular file" if Path(path).exists() else "unreadable: does not exist"
        with open(path, "rb") as f:
            while block := f.read(1 << 20):
                h.update(block)
    except OSError as exc:
        return f"unreadable: {exc.strerror or exc}"
    return h.hexdigest()


def _is_file_spec(start: str) -> bool:
    return start.endswith(".toml") or Path(start).is_file()


def _resolve(base: Path, path: str) -> str:
    p = Path(path).expanduser()
    return str(p if p.is_absolute() else (base / p).resolve())


def _text(where: str, key: str, value: Any) -> str:
    if not isinstance(value, str) or not value.strip():
        raise ArgumentError(f"{where}: {key} = {value!r}; expected a non-empty string")
    return value.strip()


def _strings(where: str, key: str, value: Any) -> tuple[str, ...]:
    if isinstance(value, str):
        items = [v.strip() for v in value.split(";") if v.strip()]
    elif isinstance(value, list) and all(isinstance(v, str) for v in value):
        items = [v.strip() for v in value if v.strip()]
    else:
        raise ArgumentError(f"{where}: {key} = {value!r}; expected a list of strings (or ';'-separated text)")
    return tuple(items)


def _numbers(where: str, key: str, value: Any, n: int) -> tuple[float, ...]:
    items: list[Any]
    if isinstance(value, str):
        items = [v for v in value.replace(";", " ").replace(":", " ").split() if v]
    elif isinstance(value, list):
        items = value
    else:
        raise ArgumentError(f"{where}: {key} = {value!r}; expected {n} numbers")
    try:
        out = tuple(float(v) for v in items)
    except (TypeError, ValueError):
        raise ArgumentError(f"{where}: {key} = {value!r}; expected {n} numbers") from None
    if len(out) != n or not all(abs(v) < float("inf") for v in out):
        raise ArgumentError(f"{where}: {key} = {value!r}; expected {n} finite numbers")
    return out


def _window(where: str, value: Any) -> tuple[float | None, float | None]:
    if isinstance(value, str):
        lo, sep, hi = value.partition(":")
        if not sep:
            raise ArgumentError(f"{where}: window = {value!r}; expected T0:T1 [s], either end may be left out")
        try:
            a = float(lo) if lo.strip() else None
            b = float(hi) if hi.strip() else None
        except ValueError:
            raise ArgumentError(f"{where}: window = {value!r}; expected T0:T1 [s] with numbers") from None
    else:
        a, b = _numbers(where, "window", value, 2)
    if a is not None and b is not None and not a < b:
        raise ArgumentError(f"{where}: window = {value!r}; expected T0 < T1")
    return a, b


def _flag(where: str, key: str, value: Any) -> bool:
    if isinstance(value, bool):
        return value
    if isinstance(value, str) and value.strip().lower() in ("", "0", "1", "true", "false", "yes", "no"):
        return value.strip().lower() in ("1", "true", "yes")
    raise ArgumentError(f"{where}: {key} = {value!r}; expected true or false")


def _entry(where: str, raw: Mapping[str, Any], defaults: Mapping[str, Any], base: Path,
           default_start: str | None, design: Mapping[str, Any] | None = None) -> FleetEntry:
    known = {"vehicle", "flight", "files", *ENTRY_OPTIONS}
    unknown = sorted(set(raw) - known)
    if unknown:
        raise ArgumentError(f"{where}: unknown key(s) {unknown}; expected {sorted(known)}")
    merged = {**defaults, **{k: v for k, v in raw.items() if v not in ("", None)}}
    if "design" not in merged and design:  # the command line's design, whole, for entries that name none
        merged.update(design)
    for key in ("vehicle", "flight", "files"):
        if key not in merged:
            raise ArgumentError(f"{where}: {key} is missing; every entry names vehicle, flight and files")
    files = _strings(where, "files", merged["files"])
    if not files:
        raise ArgumentError(f"{where}: files is empty; expected the log files of one identification")
    start = merged.get("start", default_start)
    if start is None:
        raise ArgumentError(f"{where}: no start model; give start = NAME|FILE in the entry, in [defaults] or --start")
    start = _text(where, "start", start)
    start = _resolve(base, start) if _is_file_spec(_resolve(base, start)) or start.endswith(".toml") else start
    mapping = merged.get("mapping")
    target = merged.get("design")
    target = None if target is None else _text(where, "design", target)
    if target is not None and target not in DESIGN_TARGETS:
        raise ArgumentError(f"{where}: design = {target!r}; expected one of {list(DESIGN_TARGETS)}")
    mixer = merged.get("mixer_gain")
    if target is not None and mixer is None:
        raise ArgumentError(f"{where}: design = {target!r} needs mixer_gain = K (the model's input per unit of the "
                            "firmware's normalised output: 1 for a model identified against RATE.ROut/POut/YOut); "
                            "never guessed")
    if target is None and (mixer is not None or merged.get("design_spec") is not None):
        raise ArgumentError(f"{where}: mixer_gain and design_spec belong to a design; give design = TARGET too")
    mixer_gain = None
    if mixer is not None:
        try:
            if isinstance(mixer, bool) or not isinstance(mixer, (int, float, str)):
                raise ValueError
            mixer_gain = float(mixer)  # a CSV cell is text
        except ValueError:
            raise ArgumentError(f"{where}: mixer_gain = {mixer!r}; expected a number") from None
        from ..control.plant import mixer_gain_error

        why = mixer_gain_error(mixer_gain)
        if why is not None:
            raise ArgumentError(f"{where}: {why}")
    spec = merged.get("design_spec")
    if spec is not None:
        spec = _resolve(base, _text(where, "design_spec", spec))
        _check_spec(where, spec)
    return FleetEntry(
        vehicle=_text(where, "vehicle", merged["vehicle"]),
        flight=_text(where, "flight", str(merged["flight"]) if isinstance(merged["flight"], int) else merged["flight"]),
        files=tuple(_resolve(base, f) for f in files),
        start=start,
        mapping=_resolve(base, _text(where, "mapping", mapping)) if mapping is not None else None,
        fix=_strings(where, "fix", merged.get("fix", [])),
        free=_strings(where, "free", merged.get("free", [])),
        window=_window(where, merged["window"]) if merged.get("window") not in (None, "") else None,
        band_all=_numbers(where, "band_all", merged["band_all"], 2) if merged.get("band_all") else None,  # type: ignore[arg-type]
        fixed_delays=_flag(where, "fixed_delays", merged.get("fixed_delays", False)),
        design=target,
        mixer_gain=mixer_gain,
        design_spec=spec,
    )


def _check_spec(where: str, path: str) -> None:
    """A design spec is read before any work starts: a missing or bad one is refused naming the entry."""
    from ..control.spec import DesignSpec

    if not Path(path).is_file():
        raise ArgumentError(f"{where}: design_spec = {path!r}: no such file; expected a design spec TOML")
    try:
        DesignSpec.from_toml(path)
    except (MinirotorError, ValueError, OSError) as exc:
        raise ArgumentError(f"{where}: design_spec = {path!r}: {exc}") from None


def read_manifest(path: str | Path, *, start: str | None = None,
                  options: Mapping[str, Any] | None = None) -> list[FleetEntry]:
    """The entries of a TOML or CSV manifest (module docstring); ``start`` is the default start model.

    ``options``: the command line's ``design``, ``mixer_gain``, ``design_spec``, applied together to the
    entries that name no design (neither they nor ``[defaults]``).
    """
    path = Path(path)
    base = path.resolve().parent
    if path.suffix.lower() == ".toml":
        data = read_toml(path, what="fleet manifest", expected="a TOML file with [[entry]] tables",
                         error=ArgumentError)
        unknown = sorted(set(data) - {"defaults", "entry"})
        if unknown:
            raise ArgumentError(f"fleet manifest {str(path)!r}: unknown table(s) {unknown}; expected [defaults] and "
                                "[[entry]]")
        defaults = data.get("defaults", {})
        if not isinstance(defaults, dict):
            raise ArgumentError(f"fleet manifest {str(path)!r}: defaults = {defaults!r}; expected a table [defaults]")
        bad = sorted(set(defaults) - set(ENTRY_OPTIONS))
        if bad:
            raise ArgumentError(f"fleet manifest {str(path)!r}: [defaults] has unknown key(s) {bad}; expected "
                                f"{list(ENTRY_OPTIONS)}")
        raw = data.get("entry", [])
        if not isinstance(raw, list) or not all(isinstance(e, dict) for e in raw):
            raise ArgumentError(f"fleet manifest {str(path)!r}: entry must be an array of tables [[entry]]")
        rows: list[tuple[str, Mapping[str, Any]]] = [(f"{path.name} entry {k}", e) for k, e in enumerate(raw, 1)]
    elif path.suffix.lower() == ".csv":
        defaults = {}
        try:
            with open(path, newline="", encoding="utf-8") as f:
                reader = csv.DictReader(f)
                rows = []
                for k, row in enumerate(reader, 2):
                    if None in row:
                        raise ArgumentError(f"fleet manifest {str(path)!r} line {k}: more cells than header columns")
                    rows.append((f"{path.name} line {k}", {c.strip(): (v or "").strip() for c, v in row.items()}))
                    if len(rows) > MAX_ENTRIES:
                        raise ArgumentError(f"fleet manifest {str(path)!r}: more than {MAX_ENTRIES} entries")
        except UnicodeDecodeError:
            raise ArgumentError(f"fleet manifest {str(path)!r} is not UTF-8 text; expected a CSV table") from None
    else:
        raise ArgumentError(f"fleet manifest {str(path)!r}: expected a .toml or .csv file")
    if not rows:
        raise ArgumentError(f"fleet manifest {str(path)!r} names no entry")
    if len(rows) > MAX_ENTRIES:
        raise ArgumentError(f"fleet manifest {str(path)!r}: {len(rows)} entries; at most {MAX_ENTRIES}")
    entries = [_entry(where, raw, defaults, base, start, _options(options)) for where, raw in rows]
    _check_unique(entries)
    return entries


def _options(options: Mapping[str, Any] | None) -> dict[str, Any]:
    given = {k: v for k, v in (options or {}).items() if v is not None}
    bad = sorted(set(given) - {"design", "mixer_gain", "design_spec"})
    if bad:
        raise ArgumentError(f"unknown entry option(s) {bad}; expected some of {list(ENTRY_OPTIONS)}")
    return given


def entries_from_logs(paths: Sequence[str | Path], *, start: str, mapping: str | None = None,
                      options: Mapping[str, Any] | None = None) -> list[FleetEntry]:
    """One entry per log file: vehicle = the file's folder name, flight = its stem; ``options`` as
    :func:`read_manifest`'s."""
    if not start:
        raise ArgumentError("plain log files need --start NAME|FILE (a manifest can name one per entry)")
    base = Path.cwd()
    out = []
    for p in paths:
        path = Path(p).resolve()
        out.append(_entry(str(p), {"vehicle": path.parent.name or "-", "flight": path.stem, "files": [str(path)]},
                          {"start": start, **({"mapping": mapping} if mapping else {})}, base, None,
                          _options(options)))
    _check_unique(out)
    return out


def _check_unique(entries: Sequence[FleetEntry]) -> None:
    seen: dict[tuple[str, str], int] = {}
    for k, e in enumerate(entries, 1):
        if (e.vehicle, e.flight) in seen:
            raise ArgumentError(f"entry {k}: vehicle {e.vehicle!r} flight {e.flight!r} is also entry "
                                f"{seen[(e.vehicle, e.flight)]}; expected one entry per vehicle and flight")
        seen[(e.vehicle, e.flight)] = k
