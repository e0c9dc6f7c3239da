"""State space of a python-control TransferFunction, MIMO included (for ``LinearModel.from_control``)."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["tf_to_ss"]


def tf_to_ss(tf: Any) -> Any:
    """State space of a python-control TransferFunction: ``control.ss`` for SISO; for MIMO each element's
    realisation, stacked block-diagonally (A), into its input's column of B and its output's row of C."""
    import control

    if tf.ninputs == 1 and tf.noutputs == 1:
        return control.ss(tf)
    blocks = [(i, j, control.ss(control.tf(tf.num[i][j], tf.den[i][j])))
              for i in range(tf.noutputs) for j in range(tf.ninputs)]
    n = sum(b.nstates for _, _, b in blocks)
    A, B = np.zeros((n, n)), np.zeros((n, tf.ninputs))
    C, D = np.zeros((tf.noutputs, n)), np.zeros((tf.noutputs, tf.ninputs))
    k = 0
    for i, j, b in blocks:
        m = b.nstates
        A[k:k + m, k:k + m], B[k:k + m, j], C[i, k:k + m] = b.A, b.B[:, 0], b.C[0]
        D[i, j] = b.D[0, 0]
        k += m
    return control.ss(A, B, C, D)
