"""Array type aliases used in signatures."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

__all__ = ["FloatArray", "ComplexArray", "readonly"]


def readonly(array: np.ndarray) -> np.ndarray:
    """Return ``array`` (a fresh copy if it is a view of caller data) with its write flag cleared."""
    out = np.array(array, copy=True)
    out.setflags(write=False)
    return out
