"""Options shared by ``identify`` and ``demo``: the fit and the structure reduction, parsed once."""

from __future__ import annotations

import argparse
import math
from typing import TYPE_CHECKING, TypedDict

from ..errors import ArgumentError
from ._records import parse_band, parse_pair

if TYPE_CHECKING:  # the ident layer (scipy) loads only when a command runs
    from ..ident.fit import FitOptions
    from ..ident.reduction import ReductionSettings

__all__ = ["add_fit_arguments", "add_reduction_arguments", "reduction_settings", "fit_settings", "FitSettings"]


class FitSettings(TypedDict):
    """The keywords of ``PipelineOptions`` that :func:`fit_settings` fills in."""

    pairs: tuple[tuple[str, str], ...] | None
    bands: dict[tuple[str, str], tuple[float, float]]
    coherence_min: float
    omega_min: float | None
    fit: FitOptions
    servo_lag: bool


MAX_EVALUATIONS = 10**6
"""Largest ``--max-evaluations``: a fit converges in tens to a few thousand evaluations (docs/bad-inputs.md);
a million is hours of work, and a larger limit is a typo, not a wish."""
MAX_STARTS = 1000
"""Largest ``--starts`` of ``--plain-fit``: each start is a whole fit (up to ``--max-evaluations``); the
far-start strategy needs 8, and a thousand is already hours."""


def add_fit_arguments(parser: argparse.ArgumentParser) -> None:
    """``--pairs``, ``--band``, ``--coherence-min``, ``--omega-min``, ``--max-evaluations``, ``--hessian``."""
    parser.add_argument("--pairs", nargs="+", default=None, metavar="OUT/IN",
                        help="fit these pairs (by hand) instead of the selection, e.g. p/lat q/lon")
    parser.add_argument("--band", action="append", default=[], metavar="OUT/IN=LO:HI",
                        help="fitted band of one pair [rad/s], e.g. p/lat=2:40 (repeatable)")
    parser.add_argument("--coherence-min", type=float, default=0.6, help="coherence threshold γ² (default 0.6)")
    parser.add_argument("--omega-min", type=float, default=None, metavar="W",
                        help="lowest trusted frequency [rad/s] (default: 5 periods of the longest window)")
    parser.add_argument("--max-evaluations", type=int, default=500, metavar="N",
                        help=f"limit on cost evaluations of the fit (default 500, at most {MAX_EVALUATIONS:,})")
    parser.add_argument("--hessian", choices=["gauss-newton", "full", "residual-variance"], default="gauss-newton",
                        help="Hessian convention of the CR bounds (default gauss-newton, H = ½∂²J/∂θ²)")
    parser.add_argument("--servo-lag", action=argparse.BooleanOptionalAction, default=True,
                        help="decide between the delays and a shared first-order servo lag when the start has "
                             "no actuators (default on; minirotor.ident.actuator)")


def add_reduction_arguments(parser: argparse.ArgumentParser) -> None:
    """``--reduce/--no-reduce``, ``--reduce-anyway``, ``--max-rise``, ``--max-f``."""
    parser.add_argument("--reduce", action=argparse.BooleanOptionalAction, default=True,
                        help="run the structure-reduction loop (default on)")
    parser.add_argument("--reduce-anyway", action="store_true",
                        help="reduce also a fit that failed its cost guidelines or did not converge")
    parser.add_argument("--max-rise", type=float, default=None, metavar="DJ",
                        help="largest accepted rise of J_ave per removed parameter (default 1)")
    parser.add_argument("--max-f", type=float, default=None, metavar="F",
                        help="largest accepted partial F-statistic of a removal (default 4; 0 or less "
                             "switches the test off)")


def reduction_settings(args: argparse.Namespace) -> ReductionSettings:
    """Keyword arguments of ``reduce_structure`` from the options; bad combinations are errors."""
    if args.max_f is not None and math.isnan(args.max_f):
        raise ArgumentError("--max-f nan: expected a partial F-statistic (0 or less switches the test off)")
    if args.max_rise is not None and math.isnan(args.max_rise):
        raise ArgumentError("--max-rise nan (j_ave_rise_max=nan): expected a rise of J_ave per removed parameter")
    if not args.reduce and (args.max_rise is not None or args.max_f is not None or args.reduce_anyway):
        raise ArgumentError("--max-rise, --max-f and --reduce-anyway set the structure-reduction loop, which "
                         "--no-reduce switches off")
    out: ReductionSettings = {} if args.max_rise is None else {"j_ave_rise_max": args.max_rise}
    if args.max_f is not None:
        out["f_remove_max"] = args.max_f if args.max_f > 0 else None
    return out


def fit_settings(args: argparse.Namespace) -> FitSettings:
    """Selection and fit keywords of ``PipelineOptions`` (pairs, bands, thresholds, fit options)."""
    from ..ident.fit import FitOptions

    if not 1 <= args.max_evaluations <= MAX_EVALUATIONS:
        raise ArgumentError(f"--max-evaluations {args.max_evaluations}: expected a positive number of evaluations, "
                            f"at most {MAX_EVALUATIONS:,}")
    pairs = None if args.pairs is None else _unique_pairs(args.pairs)
    bands = _bands(args.band, pairs)
    starts = getattr(args, "starts", None)
    fit = FitOptions(n_starts=1 if starts is None else starts, convention=args.hessian,
                     max_evaluations=args.max_evaluations)
    if starts is not None and not 1 <= starts <= MAX_STARTS:
        raise ArgumentError(f"--starts {starts}: expected a number of starts from 1 to {MAX_STARTS:,}")
    if starts is not None and not getattr(args, "plain_fit", False):
        raise ArgumentError(f"--starts {starts} applies to --plain-fit only: the default fit from a far start "
                            "(minirotor.ident.strategy.robust_fit) draws its own starts; give --plain-fit, or "
                            "leave --starts out")
    return {
        "pairs": pairs,
        "bands": bands,
        "coherence_min": args.coherence_min,
        "omega_min": args.omega_min,
        "fit": fit,
        "servo_lag": args.servo_lag,
    }


def _unique_pairs(items: list[str]) -> tuple[tuple[str, str], ...]:
    """``--pairs``: each pair once (a pair given twice is a typo for another, never fitted twice)."""
    pairs: dict[tuple[str, str], str] = {}
    for item in items:
        pair = parse_pair(item)
        if pair in pairs:
            raise ArgumentError(f"--pairs {'/'.join(pair)} is given twice ({pairs[pair]!r} and {item!r}); expected "
                                "each pair once")
        pairs[pair] = item
    return tuple(pairs)


def _bands(items: list[str], pairs: tuple[tuple[str, str], ...] | None) -> dict[tuple[str, str], tuple[float, float]]:
    """``--band``: each pair's band once, and with ``--pairs`` only for the pairs fitted."""
    bands: dict[tuple[str, str], tuple[float, float]] = {}
    given: dict[tuple[str, str], str] = {}
    for item in items:
        pair, band = parse_band(item)
        if pair in given:
            raise ArgumentError(f"--band for pair {'/'.join(pair)} is given twice ({given[pair]!r} and {item!r}); "
                                "expected one band per pair")
        if pairs is not None and pair not in pairs:
            raise ArgumentError(f"--band {item!r} is for pair {'/'.join(pair)}, which is not fitted: --pairs "
                                f"fits {' '.join('/'.join(p) for p in pairs)}; add it to --pairs or drop the band")
        given[pair], bands[pair] = item, band
    return bands
