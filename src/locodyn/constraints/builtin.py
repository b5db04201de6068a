"""The constraints of the built-in models that have some, built from their named frames.

A built-in model stays a plain :class:`~locodyn.Model` (no new field): its constraints are
derived from the model itself, so that parameter overrides (``load("four_bar",
crank_length=0.2)``) reach them too.
"""

from __future__ import annotations

from locodyn.constraints.descriptions import Loop, Wheel


def _frame(model, name):
    f = model.frame_index(name)
    return model.body_names[int(model.frame_bodies[f])], model.frame_translations[f], model.frame_rotations[f]


def _chaplygin_sleigh(model):
    # the blade: no lateral (body y) velocity at the contact point
    body, point, R = _frame(model, "blade")
    return [Wheel(body, point, R[:, 1])]


def _four_bar(model):
    # the cut joint at D: the rocker's tip on the ground pivot
    body_a, point_a, _ = _frame(model, "rocker_tip")
    body_b, point_b, _ = _frame(model, "ground_pivot")
    return [Loop(body_a, point_a, body_b, point_b)]


def _wheeled_snake(model):
    # one passive axle per link: no lateral (link y) velocity at frame wheel_k
    out = []
    k = 0
    while f"wheel_{k}" in model.frame_names:
        body, point, R = _frame(model, f"wheel_{k}")
        out.append(Wheel(body, point, R[:, 1]))
        k += 1
    return out


def _snakeboard(model):
    # each truck's wheels: no lateral (truck y) velocity at its pivot
    out = []
    for name in ("front_wheel", "back_wheel"):
        body, point, R = _frame(model, name)
        out.append(Wheel(body, point, R[:, 1]))
    return out


BUILTIN_CONSTRAINTS = {"chaplygin_sleigh": _chaplygin_sleigh, "four_bar": _four_bar, "snakeboard": _snakeboard,
                       "wheeled_snake": _wheeled_snake}


def builtin_constraints(model) -> list:
    """The constraints of a built-in model (:func:`locodyn.load`): ``chaplygin_sleigh`` — the
    blade, a :class:`~locodyn.constraints.Wheel` at frame ``blade`` with axle its y axis;
    ``four_bar`` — the cut joint, a :class:`~locodyn.constraints.Loop` of frame ``rocker_tip``
    on frame ``ground_pivot``; ``wheeled_snake`` — a Wheel at each frame ``wheel_k`` (k = 0 … N − 1)
    with axle its y axis; ``snakeboard`` — a Wheel at frames ``front_wheel`` and ``back_wheel``
    (each truck's pivot) with axle the truck's y axis; every other built-in model: none ([]).
    Any model's own ``couplings`` (``load_urdf(..., mimic="couple")``) come after them.

    Args:
        model: a Model loaded with :func:`locodyn.load` (recognised by ``model.name``).
    """
    make = BUILTIN_CONSTRAINTS.get(model.name)
    return ([] if make is None else make(model)) + list(model.couplings)


__all__ = ["BUILTIN_CONSTRAINTS", "builtin_constraints"]
