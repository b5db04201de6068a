"""Built-in models, loadable by name: ``locodyn.load("snake3d", n_links=30)``.

Each model's parameters live in one data file, ``<name>.json`` next to this module: a
"description" of the geometry and, per parameter, its default "value", "units", "doc" and the
constraints an override must meet ("type", "minimum", "exclusive_minimum", "maximum",
"choices", "count", "min_count", "nonzero"). :func:`load` reads the file, applies the keyword
overrides, validates them and builds the model with :class:`~locodyn.ModelBuilder`; inertias
come from the shapes of :mod:`locodyn.model.builtin.shapes`, and each of those solids is also
the body's collision geometry (``model.geometries``, placed as the inertia was computed). Every
model carries gravity (0, 0, −9.81) m/s² in the world frame unless ``gravity=`` says otherwise.
SI units throughout.

``"snake3d"`` — free base. N identical solid cylinders (length L, radius r, density ρ) in a
    chain along x; the base is the head link ``link_0`` with its frame at the head tip, +x
    forward; link k spans x ∈ [−L, 0] of its frame. Joint k (between link k−1 and link k)
    turns about z (yaw) for odd k and y (pitch) for even k. nq = 7 + N − 1, nv = 6 + N − 1.
    Frames ``head`` (head tip) and ``tail`` (tail tip, at (−N L, 0, 0) when q = 0).
    Geometry: a collision cylinder (r, L) along x on each link, spanning x ∈ [−L, 0].
    Parameters: n_links (10), link_length, link_radius, density, joint_axes, joint_limit.
``"snake_ground"`` — free base. A snake on the ground: N identical solid capsules (radius r,
    total length L, density ρ) in a chain along x, joined by yaw (z) joints; the base is the
    head link ``link_0``, frame at the head tip, +x forward; link k spans x ∈ [−L, 0] of its
    frame and its capsule's cylinder x ∈ [−L + r, −r], the half balls of neighbours touching at
    the joints. On the plane z = 0 with the base frame at height r; each capsule touches it at
    its two end balls (:class:`locodyn.forces.Ground`, with the anisotropic friction of Hu et
    al. 2009). nq = 7 + N − 1, nv = 6 + N − 1. Frames ``head`` and ``tail``. Geometry: the
    collision capsules. Parameters: n_links (10), link_length (0.05), link_radius (0.01),
    density, joint_limit.
``"eel"`` — free base (``planar`` = 0) or planar base (``planar`` = 1, the world x–y plane). An
    eel-like swimmer (Boyer, Porez & Khalil 2006): N identical solid links of elliptic
    cross-section (semi-axes half_width along y, half_height along z; mass ρ π a b L, the solid
    elliptic cylinder's inertia) in a chain along x, joined by yaw (z) joints; the base is the
    head link ``link_0``, frame at the head tip, +x forward; link k spans x ∈ [−L, 0] of its
    frame. nq = 7 + N − 1 (3 + N − 1 planar), nv = 6 + N − 1 (3 + N − 1). Frames ``head`` and
    ``tail`` (tail tip), with the link's axes: x forward, y and z the section's axes (what
    :class:`locodyn.forces.LighthillTail` reads). Geometry: a collision cylinder along x on
    each link, of radius max(half_width, half_height) (the envelope: elliptic sections are no
    geometry kind), its frame's x and y along the link's y and z. With fluid_density > 0 each
    link carries the strip-theory added mass of its elliptic section
    (:func:`locodyn.fluid.immerse_sections`); 0 (default) is the dry eel.
    Parameters: n_links (12), link_length (0.05), half_width (0.01), half_height (0.02),
    density, fluid_density (0), planar (0), joint_limit.
``"arm7"`` — fixed base. KUKA LBR iiwa 14-like: 8 solid cylinders (link_0 welded to the
    world) stacked along z, segment lengths 0.1575 … 0.045 m (1.306 m to the flange), masses
    of Drake's iiwa14 URDF (30.6 kg), joint axes z, y, z, −y, z, y, z at q = 0, limits
    ±170°/±120°/…/±175°. nq = nv = 7. Frame ``tool`` at the flange. The CoMs lie on the chain's
    axis (the real links' offsets of a few cm are dropped). Geometry: each link's cylinder along
    z from its joint to the next.
    Parameters: segment_lengths, link_masses, link_radii, joint_axes, joint_limits.
``"cat"`` — free base. Kane and Scher's (1969) two-link cat: two identical solid cylinders,
    ``front`` (the base, frame at the waist, x ∈ [0, L], +x to the head) and ``rear``
    (x ∈ [−L, 0] of its frame). The waist is a universal joint by default (waist_dofs = 2):
    ``bend`` about y (pitch), through a massless body ``spine``, then ``turn`` about z (yaw) —
    two shape variables, the fewest with which a cat can reorient itself at zero angular
    momentum; waist_dofs = 1 keeps ``bend`` only (no net rotation over a cycle). The universal
    joint stands in for Kane and Scher's no-twist condition. nq = 7 + waist_dofs,
    nv = 6 + waist_dofs. Frames ``head`` and ``tail`` at the two ends. Geometry: the two
    cylinders (none on the spine).
    Parameters: half_length, half_radius, half_mass, waist_dofs (2), waist_axes, waist_limit.
``"purcell"`` — planar base. Purcell's (1977) three-link swimmer in the world x–y plane: three
    identical solid cylinders (length L, radius r, density ρ) in a row along x; the base is the
    middle link ``middle`` (frame at its centre, x ∈ [−L/2, L/2], +x forward); joints ``front``
    and ``rear`` turn the outer links (same names) about z at x = ±L/2; front spans x ∈ [0, L]
    of its frame, rear x ∈ [−L, 0]. nq = nv = 3 + 2. Frames ``head`` and ``tail`` at the tips.
    Geometry: the three collision cylinders, the segments of resistive force theory. The fluid
    is not part of the model: pass ``forces.ResistiveForceTheory(c_t, c_n)`` (or
    ``ResistiveForceTheory.from_ratio(drag_ratio)``) to ``viscous_connection``,
    ``geometric_phase(drag=)`` or ``simulate(forces=)``; only ``simulate`` reads the density.
    Parameters: link_length, link_radius, density, joint_limit.
``"chaplygin_sleigh"`` — planar base. Chaplygin's sleigh: one homogeneous box (mass m, edges
    length × width × height) on a knife edge; the base ``sleigh`` has its frame at the blade's
    contact point P, +x along the blade, and its CoM at (blade_offset, 0, 0). Its constraint
    (:func:`locodyn.constraints.builtin_constraints`) is a Wheel at frame ``blade`` (P) with
    axle y. nq = nv = 3. Geometry: the box, centred on the CoM.
    Parameters: mass, length, width, height, blade_offset.
``"four_bar"`` — fixed base. A planar four-bar linkage: the ground link ``ground`` (the base,
    crank pivot at its origin, rocker pivot at (ground_length, 0, 0), frame ``ground_pivot``),
    then the chain ``crank``, ``coupler``, ``rocker`` of solid cylinders along x on revolute z
    joints of the same names, each joint at the previous link's end; the loop closes at the
    rocker's tip (frame ``rocker_tip``) through the Loop of
    :func:`locodyn.constraints.builtin_constraints`. nq = nv = 3 (one dof once closed).
    Geometry: each link's cylinder. Parameters: crank_length, coupler_length, rocker_length,
    ground_length, link_radius, density.
``"snakeboard"`` — planar base. The snakeboard (Ostrowski 1998): a box ``board`` (board_size,
    board_mass; frame at its centre, +x forward), two trucks ``front`` and ``back`` (solid
    cylinders along their y axle: truck_mass, truck_radius, truck_width) turning about z on
    joints of the same names at (±axle_distance, 0, 0), and a disc ``rotor`` (rotor_mass,
    rotor_radius) on joint ``rotor`` about z at the centre. Constraints
    (:func:`locodyn.constraints.builtin_constraints`): a Wheel at each truck's pivot (frames
    ``front_wheel``, ``back_wheel``), axle the truck's y axis: rank A = 2 < 3, the mixed case.
    nq = nv = 6. Geometry: the box, the two cylinders, the disc.
``"wheeled_snake"`` — planar base. An ACM-R5-like snake: N solid cylinders (length L, radius r,
    density ρ) along x, head first (``link_0``, frame at the head tip), yaw joints at the link
    junctions (link k spans x ∈ [−L, 0] of its frame); a passive wheeled axle on every link at
    frame ``wheel_k``, wheel_position behind the link's front end, axle the link's y axis
    (:func:`locodyn.constraints.builtin_constraints`: one Wheel per link). N = 3: fully
    constrained except where the two joint angles are equal; N > 3: over-constrained.
    nq = nv = 3 + N − 1. Frames ``head``, ``tail``, ``wheel_k``. Geometry: the cylinders.
    Parameters: n_links (3), link_length, link_radius, density, wheel_position, joint_limit.
``"satellite"`` — free base. A box ``hub`` (1 × 0.8 × 0.6 m, 100 kg, frame at its centre)
    with three disc rotors ``rotor_x``, ``rotor_y``, ``rotor_z`` (5 kg, r = 0.15 m, 3 cm thick)
    on revolute joints of the same names about the hub's x, y, z axes, mounted off the hub's
    centre (the locked inertia is not diagonal). nq = 10, nv = 9. Geometry: the hub's box, each
    rotor's cylinder along its axis (a disc when rotor_thickness = 0).
    Parameters: hub_size, hub_mass, rotor_mass, rotor_radius, rotor_thickness,
    rotor_positions, rotor_axes.
"""

from __future__ import annotations

import json
import math
from importlib import resources

from locodyn.errors import ModelError
from locodyn.model.builtin.models import BUILDERS
from locodyn.model.model import Model

#: Keys every parameter entry of a data file must have.
REQUIRED_KEYS = ("value", "type", "units", "doc")
TYPES = ("int", "float", "vector", "vectors", "floats")


def available() -> list[str]:
    """Names of the built-in models, sorted."""
    return sorted(BUILDERS)


def data_file(name: str) -> dict:
    """The parsed data file ``<name>.json`` of a built-in model (a fresh dict each call)."""
    _check_name(name)
    source = resources.files(__name__).joinpath(f"{name}.json")
    try:
        data = json.loads(source.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        raise ModelError(f"built-in model {name!r}: cannot read {name}.json: {exc}") from None
    if not isinstance(data.get("description"), str) or not isinstance(data.get("parameters"), dict):
        raise ModelError(f"{name}.json: needs a 'description' string and a 'parameters' object")
    for key, spec in data["parameters"].items():
        missing = [k for k in REQUIRED_KEYS if k not in spec]
        if missing or spec["type"] not in TYPES:
            raise ModelError(f"{name}.json: parameter {key!r} needs {list(REQUIRED_KEYS)} with type in "
                             f"{list(TYPES)}; missing {missing}, type {spec.get('type')!r}")
    return data


def parameters(name: str, **overrides) -> dict:
    """The validated parameter values of model ``name`` (defaults of its data file, then
    ``overrides``): ints, floats, tuples of floats (vectors, lists) and tuples of tuples."""
    specs = data_file(name)["parameters"]
    unknown = sorted(set(overrides) - set(specs))
    if unknown:
        raise ModelError(f"built-in model {name!r}: unknown parameter(s) {unknown}; "
                         f"parameters: {sorted(specs)}")
    values = {}
    for key, spec in specs.items():
        given = key in overrides
        where = f"built-in model {name!r}" + ("" if given else f" ({name}.json default)") + f", parameter {key}"
        values[key] = _validate(overrides[key] if given else spec["value"], spec, where)
    return values


def load(name: str, **overrides) -> Model:
    """Build the built-in model ``name`` (one of :func:`available`) with its documented
    parameters, any of which a keyword overrides, e.g. ``load("snake3d", n_links=30)`` or
    ``load("cat", gravity=(0, 0, 0))``.

    Raises ModelError naming the model and listing what exists when ``name`` or a parameter
    is unknown, and naming the parameter and its constraint when a value is invalid.
    """
    values = parameters(name, **overrides)
    return BUILDERS[name](values)


def _check_name(name):
    if not isinstance(name, str) or name not in BUILDERS:
        raise ModelError(f"unknown built-in model {name!r}; available: {available()}")


def _number(x, spec, where, integer=False):
    """A finite real (or integer) meeting the bounds of ``spec``."""
    kind = "an integer" if integer else "a finite number"
    ok = isinstance(x, int) if integer else isinstance(x, (int, float))
    if isinstance(x, bool) or (not ok and not _is_numpy_scalar(x, integer)):
        raise ModelError(f"{where}: must be {kind}, found {x!r}")
    x = int(x) if integer else float(x)
    if not math.isfinite(x):
        raise ModelError(f"{where}: must be {kind}, found {x!r}")
    if "minimum" in spec and x < spec["minimum"]:
        raise ModelError(f"{where}: must be ≥ {spec['minimum']}, found {x!r}")
    if "exclusive_minimum" in spec and x <= spec["exclusive_minimum"]:
        raise ModelError(f"{where}: must be > {spec['exclusive_minimum']}, found {x!r}")
    if "maximum" in spec and x > spec["maximum"]:
        raise ModelError(f"{where}: must be ≤ {spec['maximum']}, found {x!r}")
    if "choices" in spec and x not in spec["choices"]:
        raise ModelError(f"{where}: must be one of {spec['choices']}, found {x!r}")
    return x


def _is_numpy_scalar(x, integer):
    kind = getattr(getattr(x, "dtype", None), "kind", None)
    return getattr(x, "shape", None) == () and kind in (("i", "u") if integer else ("i", "u", "f"))


def _sequence(x, where, what):
    if isinstance(x, (str, bytes, dict)) or not hasattr(x, "__len__"):
        raise ModelError(f"{where}: must be {what}, found {x!r}")
    return list(x)


def _floats(x, spec, where, count, what):
    items = _sequence(x, where, what)
    if count is not None and len(items) != count:
        raise ModelError(f"{where}: must be {what}, found {len(items)} entries: {x!r}")
    return tuple(_number(v, spec, f"{where}[{i}]") for i, v in enumerate(items))


def _validate(x, spec, where):
    """``x`` checked against the constraints of ``spec`` and put in canonical form."""
    t = spec["type"]
    if t in ("int", "float"):
        return _number(x, spec, where, integer=t == "int")
    if t == "vector":
        return _floats(x, spec, where, 3, "3 numbers")
    if t == "floats":
        return _floats(x, spec, where, spec.get("count"), f"a list of {spec.get('count', 'some')} numbers")
    # t == "vectors": a list of 3-vectors (axes or positions)
    what = f"a list of {spec['count'] if 'count' in spec else 'at least ' + str(spec.get('min_count', 0))} 3-vectors"
    items = _sequence(x, where, what)
    if len(items) != spec.get("count", len(items)) or len(items) < spec.get("min_count", 0):
        raise ModelError(f"{where}: must be {what}, found {len(items)}: {x!r}")
    vectors = []
    for i, item in enumerate(items):
        v = _floats(item, {}, f"{where}[{i}]", 3, "3 numbers")
        norm = math.sqrt(sum(c * c for c in v))
        if spec.get("nonzero"):
            if norm < 1e-12:
                raise ModelError(f"{where}[{i}]: must be a non-zero direction, found {item!r}")
            v = tuple(c / norm for c in v)
        vectors.append(v)
    return tuple(vectors)


__all__ = ["available", "data_file", "load", "parameters"]
