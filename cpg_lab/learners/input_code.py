"""The learner's input x (Section 2.2.1): 8 thermometer units for size, 2 for shape."""
from __future__ import annotations

import math

import numpy as np

SHAPE_CODES: dict[str, tuple[float, float]] = {
    "sphere": (0.0, 1.0),
    "cylinder": (1.0, 0.0),
    "cube": (1.0, 1.0),
}
SIZE_UNITS = 8
N_INPUTS = SIZE_UNITS + 2


def thermometer_units_on(size: float, max_size: float, units: int = SIZE_UNITS) -> int:
    """Number of size units on: round-half-up(size / max_size · units), clipped to [0, units].

    The paper says only "the larger the size, the larger the number of units activated". Rounding
    to nearest (half up, not Python's half-to-even) keeps the paper's three sizes apart with
    max_size = 0.036 m: 0.028 → 6, 0.032 → 7, 0.036 → 8 units (ceil would merge the last two).
    """
    if not (max_size > 0):
        raise ValueError(f"learner.input.max_size must be > 0, got {max_size}")
    if not (size >= 0 and math.isfinite(size)):
        raise ValueError(f"object size must be finite and >= 0, got {size}")
    return int(min(units, max(0, math.floor(size / max_size * units + 0.5))))


def input_code(size: float, shape: str, max_size: float, units: int = SIZE_UNITS) -> np.ndarray:
    """x (units + 2,): `units` thermometer elements (the first k on) then the shape code.

    Shape codes: sphere (0, 1), cylinder (1, 0), cube (1, 1).
    """
    if shape not in SHAPE_CODES:
        raise ValueError(f"object shape {shape!r} has no input code; use one of {list(SHAPE_CODES)}")
    x = np.zeros(units + 2)
    x[:thermometer_units_on(size, max_size, units)] = 1.0
    x[units:] = SHAPE_CODES[shape]
    return x
