"""The 13-state hover structure of the seed's Fig. 4 (Eq. 1), as data.

States ``u v p q phi theta a b w r rfb c d``; inputs ``lat lon ped col`` (fractions of full
deflection).  The rotor and stabilizer-bar flapping rows carry their time constants in M
(Eqs. 2–3: ``τ_f ȧ = −τ_f q − a + A_c c + A_lon δ_lon``, ``τ_s ċ = −τ_s q − c + C_lon δ_lon``), and
the fuselage couples to flapping through ``L_b`` and ``M_a`` (Eq. 5).  Outputs are the 13 states
plus the body-axis specific forces about hover, ``ax = u̇ + gθ``, ``ay = v̇ − gφ``, ``az = ẇ``
(accelerometer at the c.g.; trim −g on ``az`` removed), and each input has a pure delay parameter.
"""

from __future__ import annotations

from .structure import Entry, ModelStructure

__all__ = ["HOVER_STATES", "HOVER_INPUTS", "HOVER_OUTPUTS", "HOVER_ENTRIES", "HOVER_DELAYS", "hover_structure"]

HOVER_STATES = ("u", "v", "p", "q", "phi", "theta", "a", "b", "w", "r", "rfb", "c", "d")
HOVER_INPUTS = ("lat", "lon", "ped", "col")
HOVER_OUTPUTS = (*HOVER_STATES, "ax", "ay", "az")

# Fig. 4, row by row (M ẋ = F x + G u).
HOVER_ENTRIES: tuple[str, ...] = (
    # u̇ = Xu u − g θ + Xa a
    "F[u,u] = Xu", "F[u,theta] = -g", "F[u,a] = Xa",
    # v̇ = Yv v + g φ + Yb b + Yped δped
    "F[v,v] = Yv", "F[v,phi] = g", "F[v,b] = Yb", "G[v,ped] = Yped",
    # ṗ = Lu u + Lv v + Lb b + Lw w
    "F[p,u] = Lu", "F[p,v] = Lv", "F[p,b] = Lb", "F[p,w] = Lw",
    # q̇ = Mu u + Mv v + Ma a + Mw w + Mcol δcol
    "F[q,u] = Mu", "F[q,v] = Mv", "F[q,a] = Ma", "F[q,w] = Mw", "G[q,col] = Mcol",
    # φ̇ = p, θ̇ = q (hover kinematics)
    "F[phi,p] = 1", "F[theta,q] = 1",
    # τf ȧ = −τf q − a + Ab b + Ac c + Alat δlat + Alon δlon   (Eq. 2)
    "M[a,a] = tau_f", "F[a,q] = -tau_f", "F[a,a] = -1", "F[a,b] = Ab", "F[a,c] = Ac",
    "G[a,lat] = Alat", "G[a,lon] = Alon",
    # τf ḃ = −τf p + Ba a − b + Bd d + Blat δlat + Blon δlon
    "M[b,b] = tau_f", "F[b,p] = -tau_f", "F[b,a] = Ba", "F[b,b] = -1", "F[b,d] = Bd",
    "G[b,lat] = Blat", "G[b,lon] = Blon",
    # ẇ = Za a + Zb b + Zw w + Zr r + Zcol δcol
    "F[w,a] = Za", "F[w,b] = Zb", "F[w,w] = Zw", "F[w,r] = Zr", "G[w,col] = Zcol",
    # ṙ = Nv v + Np p + Nw w + Nr r + Nrfb rfb + Nped δped + Ncol δcol
    "F[r,v] = Nv", "F[r,p] = Np", "F[r,w] = Nw", "F[r,r] = Nr", "F[r,rfb] = Nrfb",
    "G[r,ped] = Nped", "G[r,col] = Ncol",
    # ṙfb = Kr r + Krfb rfb   (yaw-rate damper)
    "F[rfb,r] = Kr", "F[rfb,rfb] = Krfb",
    # τs ċ = −τs q − c + Clon δlon   (Eq. 3)
    "M[c,c] = tau_s", "F[c,q] = -tau_s", "F[c,c] = -1", "G[c,lon] = Clon",
    # τs ḋ = −τs p − d + Dlat δlat
    "M[d,d] = tau_s", "F[d,p] = -tau_s", "F[d,d] = -1", "G[d,lat] = Dlat",
    # specific forces about hover: ax = u̇ + gθ, ay = v̇ − gφ, az = ẇ
    "H1[ax,u] = 1", "H0[ax,theta] = g",
    "H1[ay,v] = 1", "H0[ay,phi] = -g",
    "H1[az,w] = 1",
)

HOVER_DELAYS = {"lat": "tau_lat", "lon": "tau_lon", "ped": "tau_ped", "col": "tau_col"}


def hover_structure() -> ModelStructure:
    """The Fig. 4 hover structure with specific-force outputs and per-input delays."""
    entries = tuple(Entry.parse(e) for e in HOVER_ENTRIES)
    return ModelStructure(HOVER_STATES, HOVER_INPUTS, entries, HOVER_OUTPUTS, HOVER_DELAYS, "hover")
