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


def fluid_density(where, name, value, also=""):
    """``value`` as a fluid's density ρ_f ≥ 0 (kg/m³, a float), or None for None.

    ``where`` (the function, e.g. "simulate_soft") and ``name`` (the argument, e.g.
    "buoyancy") head every message; ``also`` names the other accepted forms, if any (e.g. "a
    locodyn.cosserat.LighthillTail"), for the message on a value of the wrong kind. A bool,
    a non-number, a non-finite or a negative value is a ValueError that says what was expected
    and what was found."""
    if value is None:
        return None
    # a bool is a number to float(): refuse it by name (True would read as 1 kg/m³)
    if isinstance(value, bool):
        forms = f", {also}" if also else ""
        raise ValueError(f"{where}: {name} must be the fluid's density ρ_f (kg/m³, a number "
                         f"≥ 0){forms} or None, found {value!r}")
    label = f"{where}: {name} (the fluid's density ρ_f, kg/m³)"
    rho = finite_number(label, value)
    if rho < 0.0:
        raise ValueError(f"{label} must be ≥ 0, found {value!r}")
    return rho
