"""Builders of the built-in models that need ideal constraints to be what they are: the
Chaplygin sleigh (a knife edge), the four-bar linkage (a loop), the wheeled snake (a
wheel on every link) and the snakeboard (two trucks). Their constraints are built
from their named frames by :func:`locodyn.constraints.builtin_constraints`, so that overridden
parameters reach both the model and its constraints."""

from __future__ import annotations

import numpy as np

from locodyn.model.builder import ModelBuilder
from locodyn.model.builtin import shapes
from locodyn.model.geometry import rotation_z_to
from locodyn.model.model import Model

X_AXIS = (1.0, 0.0, 0.0)
Z_AXIS = (0.0, 0.0, 1.0)
#: frame of a cylinder along the body's x axis: the shape's z axis is the body's x
ALONG_X = rotation_z_to(X_AXIS)


def build_chaplygin_sleigh(p: dict) -> Model:
    """A box on a planar base; the base frame at the blade, the CoM at (a, 0, 0)."""
    size = (p["length"], p["width"], p["height"])
    com = (p["blade_offset"], 0.0, 0.0)
    b = ModelBuilder("chaplygin_sleigh", base="planar", gravity=p["gravity"])
    # I_c = m/12 diag(w² + h², l² + h², l² + w²) about the CoM
    b.add_base("sleigh", mass=p["mass"], com=com, inertia=shapes.box_inertia(p["mass"], size))
    b.add_geometry("sleigh", "box", size=size, xyz=com)
    b.add_frame("blade", body="sleigh")
    return b.build()


def build_four_bar(p: dict) -> Model:
    """Ground (fixed base), then crank, coupler, rocker on revolute z joints; the rocker's tip
    meets the ground pivot D through the loop constraint."""
    a, bl, c, d, r = p["crank_length"], p["coupler_length"], p["rocker_length"], p["ground_length"], p["link_radius"]
    b = ModelBuilder("four_bar", base="fixed", gravity=p["gravity"])

    def rod(length):
        # m = ρ π r² L, the solid cylinder along x from the joint (x = 0) to the link's end
        mass = shapes.cylinder_mass(p["density"], r, length)
        return dict(mass=mass, com=(0.5 * length, 0.0, 0.0), inertia=shapes.cylinder_inertia(mass, r, length, X_AXIS))

    b.add_base("ground", **rod(d))
    b.add_body("crank", parent="ground", joint_name="crank", axis=Z_AXIS, **rod(a))
    b.add_body("coupler", parent="crank", joint_name="coupler", axis=Z_AXIS, xyz=(a, 0.0, 0.0), **rod(bl))
    b.add_body("rocker", parent="coupler", joint_name="rocker", axis=Z_AXIS, xyz=(bl, 0.0, 0.0), **rod(c))
    for name, length in (("ground", d), ("crank", a), ("coupler", bl), ("rocker", c)):
        b.add_geometry(name, "cylinder", radius=r, length=length, xyz=(0.5 * length, 0.0, 0.0), rotation=ALONG_X)
    b.add_frame("rocker_tip", body="rocker", xyz=(c, 0.0, 0.0))
    b.add_frame("ground_pivot", body="ground", xyz=(d, 0.0, 0.0))
    return b.build()


def build_wheeled_snake(p: dict) -> Model:
    """N cylinders along x, head first (planar base), yaw joints; frame ``wheel_k`` on each link."""
    n, L, r, w = p["n_links"], p["link_length"], p["link_radius"], p["wheel_position"]
    if w > L:
        from locodyn.errors import ModelError

        raise ModelError(f"model 'wheeled_snake': wheel_position ({w} m) must lie on the link, ≤ link_length ({L} m)")
    # m = ρ π r² L, the cylinder spanning x ∈ [−L, 0] of its link frame
    mass = shapes.cylinder_mass(p["density"], r, L)
    rod = dict(mass=mass, com=(-0.5 * L, 0.0, 0.0), inertia=shapes.cylinder_inertia(mass, r, L, X_AXIS))
    limit = p["joint_limit"]
    b = ModelBuilder("wheeled_snake", base="planar", gravity=p["gravity"])
    b.add_base("link_0", **rod)
    for k in range(1, n):
        b.add_body(f"link_{k}", parent=f"link_{k - 1}", joint_name=f"joint_{k}", axis=Z_AXIS, xyz=(-L, 0.0, 0.0),
                   limits=(-limit, limit), **rod)
    for k in range(n):
        b.add_geometry(f"link_{k}", "cylinder", radius=r, length=L, xyz=(-0.5 * L, 0.0, 0.0), rotation=ALONG_X)
    b.add_frame("head", body="link_0")
    b.add_frame("tail", body=f"link_{n - 1}", xyz=(-L, 0.0, 0.0))
    for k in range(n):
        b.add_frame(f"wheel_{k}", body=f"link_{k}", xyz=(-w, 0.0, 0.0))
    return b.build()


def build_snakeboard(p: dict) -> Model:
    """The board (planar base), two trucks turning about z at ±axle_distance, a rotor at the centre."""
    size, ell = p["board_size"], p["axle_distance"]
    mt, rt, wt = p["truck_mass"], p["truck_radius"], p["truck_width"]
    mr, rr = p["rotor_mass"], p["rotor_radius"]
    b = ModelBuilder("snakeboard", base="planar", gravity=p["gravity"])
    # I_c = m/12 diag(b² + c², a² + c², a² + b²)
    b.add_base("board", mass=p["board_mass"], inertia=shapes.box_inertia(p["board_mass"], size))
    b.add_geometry("board", "box", size=size)
    truck = shapes.cylinder_inertia(mt, rt, wt, (0.0, 1.0, 0.0))
    for name, x in (("front", ell), ("back", -ell)):
        b.add_body(name, parent="board", joint_name=name, axis=Z_AXIS, xyz=(x, 0.0, 0.0), mass=mt, inertia=truck)
        b.add_geometry(name, "cylinder", radius=rt, length=wt, rotation=rotation_z_to((0.0, 1.0, 0.0)))
        b.add_frame(f"{name}_wheel", body=name)
    b.add_body("rotor", parent="board", joint_name="rotor", axis=Z_AXIS, mass=mr,
               inertia=shapes.disc_inertia(mr, rr, 0.0, Z_AXIS))
    b.add_geometry("rotor", "disc", radius=rr)
    return b.build()


def four_bar_configuration(model: Model, crank_angle: float, branch: int = 1) -> np.ndarray:
    """q (3,) of the closed four-bar ``model`` at the crank angle θ (rad), from Freudenstein's
    closed form: φ = 2 atan((−Q + branch √(P² + Q² − R²)) / (R − P)) with P = K1 − cos θ,
    Q = −sin θ, R = K3 − K2 cos θ (P cos φ + Q sin φ + R = 0); ``branch`` ±1 picks the assembly.

    Raises ValueError where the loop cannot close at θ (P² + Q² < R²).
    """
    a, bl, c, d = _lengths(model)
    phi = freudenstein_rocker_angle(a, bl, c, d, crank_angle, branch)
    A = a * np.array([np.cos(crank_angle), np.sin(crank_angle)])
    B = np.array([d + c * np.cos(phi), c * np.sin(phi)])
    beta = np.arctan2(*(B - A)[::-1])
    psi = phi + np.pi
    return np.array([crank_angle, beta - crank_angle, _wrap(psi - beta)])


def freudenstein_rocker_angle(a, b, c, d, theta, branch=1):
    """φ (rad), the rocker's angle from the ground line, of Freudenstein's equation
    K1 cos φ − K2 cos θ + K3 = cos(θ − φ) (K1 = d/a, K2 = d/c, K3 = (a² − b² + c² + d²)/(2ac))."""
    K1, K2, K3 = d / a, d / c, (a * a - b * b + c * c + d * d) / (2.0 * a * c)
    P, Q, R = K1 - np.cos(theta), -np.sin(theta), K3 - K2 * np.cos(theta)
    disc = P * P + Q * Q - R * R
    if np.any(disc < 0.0):
        raise ValueError(f"the four-bar ({a}, {b}, {c}, {d}) cannot close at the crank angle {theta}")
    # (R − P) t² + 2 Q t + (P + R) = 0,  t = tan(φ/2)
    return 2.0 * np.arctan((-Q + branch * np.sqrt(disc)) / (R - P))


def _wrap(x):
    return (x + np.pi) % (2.0 * np.pi) - np.pi


def _lengths(model):
    """(a, b, c, d) (m) of a four_bar model, from its joint placements and frames."""
    if model.name != "four_bar":
        raise ValueError(f"expected a four_bar model, found {model.name!r}")
    a = float(model.placement_translations[model.body_index("coupler")][0])
    b = float(model.placement_translations[model.body_index("rocker")][0])
    c = float(model.frame_translations[model.frame_index("rocker_tip")][0])
    d = float(model.frame_translations[model.frame_index("ground_pivot")][0])
    return a, b, c, d


__all__ = ["build_chaplygin_sleigh", "build_four_bar", "build_snakeboard", "build_wheeled_snake", "four_bar_configuration", "freudenstein_rocker_angle"]
