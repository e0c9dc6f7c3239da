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
                        help="limit on cost evaluations of the fit (default 500)")
    parser.add_argument("--hessian", choices=["gauss-newton", "full", "residual-variance"], default="gauss-newton",
                        help="Hessian convention of the CR bounds (default gauss-newton, H = ½∂²J/∂θ²)")


def add_reduction_arguments(parser: argparse.ArgumentParser) -> None:
    """``--reduce/--no-reduce``, ``--reduce-anyway``, ``--max-rise``, ``--max-f``."""
    parser.add_argument("--reduce", action=argparse.BooleanOptionalAction, default=True,
                        help="run the structure-reduction loop (default on)")
    parser.add_argument("--reduce-anyway", action="store_true",
                        help="reduce also a fit that failed its cost guidelines or did not converge")
    parser.add_argument("--max-rise", type=float, default=None, metavar="DJ",
                        help="largest accepted rise of J_ave per removed parameter (default "
                             "minirotor.ident.reduction.J_AVE_RISE_MAX)")
    parser.add_argument("--max-f", type=float, default=None, metavar="F",
                        help="largest accepted partial F-statistic of a removal (default "
                             "minirotor.ident.reduction.F_REMOVE_MAX = 4; 0 or less switches the test off)")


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

    if args.max_evaluations < 1:
        raise ArgumentError(f"--max-evaluations {args.max_evaluations}: expected a positive number of evaluations")
    pairs = None if args.pairs is None else tuple(parse_pair(p) for p in args.pairs)
    return {
        "pairs": pairs,
        "bands": dict(parse_band(b) for b in args.band),
        "coherence_min": args.coherence_min,
        "omega_min": args.omega_min,
        "fit": FitOptions(n_starts=getattr(args, "starts", 1), convention=args.hessian,
                          max_evaluations=args.max_evaluations),
    }
