"""Seed tables used by the qualities tests (values exactly as printed in the seed)."""

from __future__ import annotations

import pytest

# Seed Table 1: identified hover parameters (units: s, 1/s^2, rad per full deflection, 1).
R50_TABLE1 = dict(tau_f=0.046, tau_s=0.34, Lb=166.0, Ma=82.6, Ab=-0.189, Ba=0.368, Ac=0.644, Bd=0.71,
                  Alat=0.015, Alon=0.05, Blat=0.07, Blon=-0.007, Clon=0.13, Dlat=0.135)
XCELL_TABLE1 = dict(tau_f=0.052, tau_s=0.22, Lb=320.0, Ma=204.0, Ab=0.0, Ba=0.0, Ac=1.15, Bd=1.15,
                    Alat=0.0, Alon=0.53, Blat=0.42, Blon=0.0, Clon=0.11, Dlat=0.11)
# Seed Table 2: physical parameters (T [N], inertias [kg m^2], h [m], k_beta [N m/rad]); rotor speed
# Omega [rad/s] from Table 5.
R50_TABLE2 = dict(T=680.0, Ixx=5.98, Iyy=9.99, h=0.57, k_beta=471.0, I_beta=1.18, gamma_f=3.8,
                  gamma_s=0.51, Omega=89.0)
XCELL_TABLE2 = dict(T=77.0, Ixx=0.18, Iyy=0.35, h=0.24, k_beta=112.0, I_beta=0.035, gamma_f=2.0,
                    gamma_s=0.58, Omega=167.0)


@pytest.fixture
def r50() -> dict[str, float]:
    return dict(R50_TABLE1)


@pytest.fixture
def xcell() -> dict[str, float]:
    return dict(XCELL_TABLE1)


@pytest.fixture
def r50_physical() -> dict[str, float]:
    return dict(R50_TABLE2)


@pytest.fixture
def xcell_physical() -> dict[str, float]:
    return dict(XCELL_TABLE2)
