"""Vectorised design sweeps: minirotor.scaling against a plain-Python loop over the same equations.

A million random designs (weight, radius, rotor speed, blade area, chord; a cloud around the six
vehicles of seed Table 5): every characteristic of Tables 5 and 6 plus T_max/W (Eqs. 17, 23–27).
The peer is the obvious scalar implementation with ``math`` (what a spreadsheet-style script does),
timed on 20,000 designs and compared per design.  Target: ≥ 1e6 designs/s.
Run: ``python benchmarks/bench_scaling.py``.
"""

from __future__ import annotations

import math
import timeit

import numpy as np

from minirotor.scaling import rotor_characteristics
from minirotor.scaling.rotor import AIR_DENSITY, DYNAMIC_VISCOSITY, GRAVITY, SPEED_OF_SOUND


def designs(n: int, rng: np.random.Generator) -> dict[str, np.ndarray]:
    radius = np.exp(rng.uniform(np.log(0.3), np.log(8.0), n))
    return {
        "weight": 431.0 * (radius / 1.52) ** 3 * rng.uniform(0.7, 1.5, n),
        "radius": radius,
        "rotor_speed": 89.0 * (1.52 / radius) ** rng.uniform(0.5, 1.0, n),
        "blade_area": 0.3364 * (radius / 1.52) ** 2 * rng.uniform(0.8, 1.2, n),
        "chord": 0.1036 * radius / 1.52,
    }


def python_loop(d: dict[str, np.ndarray], n: int) -> list[tuple[float, ...]]:
    out = []
    for w, r, om, ab, c in zip(*(d[k][:n].tolist() for k in ("weight", "radius", "rotor_speed", "blade_area",
                                                             "chord")), strict=True):
        v = om * r
        area = math.pi * r * r
        ct = w / (AIR_DENSITY * area * v * v)
        dl = w / area
        vi = math.sqrt(dl / (2 * AIR_DENSITY))
        tmax = 0.1 * AIR_DENSITY * ab * v * v
        out.append((1.52 / r, v * v / (r * GRAVITY), v / SPEED_OF_SOUND, v, ct, dl, vi, math.sqrt(ct / 2), w * vi,
                    AIR_DENSITY * v * c / DYNAMIC_VISCOSITY, w / (AIR_DENSITY * ab * v * v), tmax, tmax / w))
    return out


def main() -> None:
    rng = np.random.default_rng(2004)
    n, n_loop = 1_000_000, 20_000
    d = designs(n, rng)

    def ours():
        return rotor_characteristics(d["weight"], d["radius"], d["rotor_speed"], blade_area=d["blade_area"],
                                     chord=d["chord"], blade_loading_max=0.1, reference_radius=1.52)

    c = ours()
    ref = np.array(python_loop(d, 1000))
    mine = np.column_stack([c.scale_ratio, c.froude_number, c.tip_mach, c.tip_speed, c.thrust_coefficient,
                            c.disc_loading, c.induced_velocity, c.inflow_ratio, c.induced_power, c.tip_reynolds,
                            c.blade_loading, c.thrust_max, c.thrust_to_weight_max])[:1000]
    print(f"agreement with the scalar loop (1000 designs, 13 characteristics): max relative difference "
          f"{np.max(np.abs(mine / ref - 1)):.1e}")
    t_ours = min(timeit.repeat(ours, number=1, repeat=5))
    t_loop = min(timeit.repeat(lambda: python_loop(d, n_loop), number=1, repeat=3)) / n_loop
    rate_ours, rate_loop = n / t_ours, 1.0 / t_loop
    print(f"minirotor.scaling.rotor_characteristics: {n:,} designs in {1e3 * t_ours:.1f} ms = "
          f"{rate_ours:.3g} designs/s (target >= 1e6)")
    print(f"plain-Python loop (math):                {rate_loop:.3g} designs/s")
    print(f"ratio minirotor / loop: {rate_ours / rate_loop:.1f}x")


if __name__ == "__main__":
    main()
