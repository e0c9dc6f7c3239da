"""Plain-JSON form of the values minirotor stores in metadata and prints with ``--json``."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, Literal

import numpy as np

__all__ = ["jsonable"]

NonFinite = Literal["null", "string", "keep"]


def jsonable(obj: object, *, nonfinite: NonFinite = "null") -> Any:
    """Convert mappings, sequences, numpy arrays and scalars, and complex numbers to JSON-ready values.

    Complex numbers become ``[re, im]``.  Non-finite floats (JSON has no NaN) become ``None``
    (``"null"``), their text ``"inf"``/``"nan"`` (``"string"``), or stay as they are (``"keep"``:
    Python's json module writes and reads them as ``NaN``/``Infinity``).
    """
    if isinstance(obj, Mapping) or (hasattr(obj, "items") and not isinstance(obj, np.ndarray)):
        return {str(k): jsonable(v, nonfinite=nonfinite) for k, v in obj.items()}
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist(), nonfinite=nonfinite)
    if isinstance(obj, (list, tuple)):
        return [jsonable(v, nonfinite=nonfinite) for v in obj]
    if isinstance(obj, (complex, np.complexfloating)):
        return [jsonable(float(obj.real), nonfinite=nonfinite), jsonable(float(obj.imag), nonfinite=nonfinite)]
    if isinstance(obj, (np.bool_, bool)):
        return bool(obj)
    if isinstance(obj, (np.integer, int)):
        return int(obj)
    if isinstance(obj, (np.floating, float)):
        f = float(obj)
        if math.isfinite(f) or nonfinite == "keep":
            return f
        return None if nonfinite == "null" else str(f)
    return obj
