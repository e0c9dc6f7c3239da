"""Synthetic frequency responses and small structures for the identification tests."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from minirotor.ident.response import FrequencyResponse
from minirotor.model import LinearModel, Parameter, ParameterSet, load_preset
from minirotor.model.structure import ModelStructure

R50_PAIRS = (
    ("p", "lat"), ("q", "lat"), ("v", "lat"), ("ay", "lat"), ("r", "lat"),
    ("p", "lon"), ("q", "lon"), ("u", "lon"), ("w", "lon"),
    ("r", "ped"), ("w", "col"), ("r", "col"),
)
"""Twelve pairs of the R-50 fit (on-axis, main couplings, specific force ay)."""
R50_BANDS = {("v", "lat"): (0.5, 6.0), ("u", "lon"): (0.5, 6.0)}
"""Speed responses are fitted at low frequency only (their lightly damped zeros near 8–12 rad/s would
otherwise be fitted by noise-free data only; flight data have no coherence there)."""
R50_OMEGA = np.geomspace(0.5, 40.0, 381)
"""Grid whose every 20th point is one of geomspace(0.5, 40, 20): interpolation is exact there."""


def r50_truth() -> tuple[ModelStructure, ParameterSet]:
    """The R-50 preset with delays of 20 ms freed and the unobservable yaw-damper scale Kr fixed."""
    preset = load_preset("r50-hover")
    params = preset.parameters.free("tau_lat", "tau_lon").with_values(tau_lat=0.02, tau_lon=0.02).fix("Kr")
    return preset.structure, params


def responses_of(structure, params, omega=R50_OMEGA, outputs: Sequence[str] | None = None):
    """Exact responses (coherence 1) of the model of ``params``."""
    model = LinearModel.from_parameters(structure, params)
    if outputs is None:
        wanted = {o for o, _ in R50_PAIRS}
        outputs = [o for o in model.outputs if o in wanted] if wanted <= set(model.outputs) else model.outputs
    return FrequencyResponse.from_model(model, omega, outputs=outputs)


def perturbed(params: ParameterSet, rng: np.random.Generator, spread: float = 0.3) -> ParameterSet:
    """Every free parameter scaled by a uniform factor in 1 ± spread."""
    theta = params.vector()
    return params.with_vector(theta * (1 + rng.uniform(-spread, spread, theta.size)))


def longitudinal_structure(*, redundant: bool = False) -> tuple[ModelStructure, ParameterSet]:
    """3-state hover longitudinal model (u, q, θ; input lon) with an unstable phugoid (§8 test 6).

    u̇ = Xu u − g θ + Xlon δ,  q̇ = Mu u + Mq q + Mlon δ,  θ̇ = q.  With ``redundant`` a term
    ``F[u,q] = Xq`` whose true value is 0 is added: its effect on the responses is nil, so its CR %
    and I % must exceed the guidelines.
    """
    entries = ["F[u,u] = Xu", "F[u,theta] = -g", "G[u,lon] = Xlon",
               "F[q,u] = Mu", "F[q,q] = Mq", "G[q,lon] = Mlon", "F[theta,q] = 1"]
    params = [
        Parameter("g", 9.81, "m/s^2", free=False),
        Parameter("Xu", -0.3, "1/s"), Parameter("Xlon", 2.0, "m/s^2"),
        Parameter("Mu", 0.4, "rad/(m*s)"), Parameter("Mq", -3.0, "1/s"), Parameter("Mlon", 25.0, "1/s^2"),
    ]
    if redundant:
        entries.append("F[u,q] = Xq")
        params.append(Parameter("Xq", 0.0, "m/s"))
    structure = ModelStructure(("u", "q", "theta"), ("lon",), tuple(entries), ("u", "q", "theta"), {}, "long3")
    return structure, ParameterSet(params)


def noisy(fr, rng: np.random.Generator, magnitude: float = 0.02, phase_deg: float = 1.0, coherence: float = 0.9):
    """Responses with multiplicative random errors (fraction, deg) and a constant coherence."""
    h = np.asarray(fr.H)
    err = np.exp(rng.normal(scale=magnitude, size=h.shape) + 1j * np.radians(rng.normal(scale=phase_deg, size=h.shape)))
    return FrequencyResponse(fr.omega, h * err, np.full(h.shape, coherence), np.full(h.shape, magnitude),
                             fr.outputs, fr.inputs, "synthetic")
