"""Argument checks shared by the Cosserat modules: a ValueError that names the argument."""

from __future__ import annotations

import math


def finite_number(label, value, positive=False):
    """``value`` as a finite float (> 0 when ``positive``), else a ValueError naming ``label``."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{label} must be a number, found {value!r}") from None
    if not math.isfinite(x) or (positive and x <= 0.0):
        raise ValueError(f"{label} must be finite{' and > 0' if positive else ''}, found {value!r}")
    return x
