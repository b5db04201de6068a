"""Random URDF trees for the oracle tests: chains and branched trees with revolute, prismatic
and fixed joints, random placements, axes and inertias."""

from __future__ import annotations

import numpy as np


def _inertia(rng):
    """A random physically valid rotational inertia about the CoM (kg m²)."""
    # principal moments from a random box (satisfy the triangle inequality), then rotate
    a, b, c = rng.uniform(0.05, 0.4, 3)
    m = rng.uniform(0.3, 3.0)
    moments = m / 12.0 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    return m, Q @ np.diag(moments) @ Q.T


def _vec(v):
    return " ".join(f"{x:.17g}" for x in v)


def _shapes(rng, k: int) -> str:
    """Random <collision> (0 to 2) and <visual> (0 or 1) primitives of link k: a box, cylinder
    or sphere of random sizes (m) at a random origin; named ``link{k}_c{j}`` / ``link{k}_v{j}``."""
    out = []
    for tag, count in (("collision", int(rng.integers(0, 3))), ("visual", int(rng.integers(0, 2)))):
        for j in range(count):
            kind = ("box", "cylinder", "sphere")[int(rng.integers(0, 3))]
            a, b, c = rng.uniform(0.01, 0.3, 3)
            shape = {"box": f'<box size="{_vec((a, b, c))}"/>', "cylinder": f'<cylinder radius="{a:.17g}" length="{b:.17g}"/>',
                     "sphere": f'<sphere radius="{a:.17g}"/>'}[kind]
            xyz, rpy = rng.uniform(-0.3, 0.3, 3), rng.uniform(-np.pi, np.pi, 3)
            out.append(f'<{tag} name="link{k}_{tag[0]}{j}"><origin xyz="{_vec(xyz)}" rpy="{_vec(rpy)}"/>'
                       f'<geometry>{shape}</geometry></{tag}>')
    return "".join(out)


def random_urdf(rng, nbodies: int, branched: bool = True, fixed_fraction: float = 0.15,
                prismatic_fraction: float = 0.15, name: str = "random_tree", geometry: bool = False) -> str:
    """URDF text of a random tree of ``nbodies`` links (root included).

    Link k > 0 hangs from a random earlier link (branched) or from link k − 1 (chain); joints
    are revolute (limits ±π), prismatic or fixed, with random origins and unit axes.
    ``geometry``: give the links random collision and visual primitives (:func:`_shapes`); the
    default (False) draws nothing more from ``rng``, so its text is that of earlier versions.
    """
    parts = [f'<robot name="{name}">']
    for k in range(nbodies):
        m, I = _inertia(rng)
        com = rng.uniform(-0.2, 0.2, 3)
        rpy = rng.uniform(-np.pi, np.pi, 3)
        parts.append(
            f'<link name="link{k}"><inertial><origin xyz="{_vec(com)}" rpy="0 0 0"/>'
            f'<mass value="{m:.17g}"/><inertia ixx="{I[0, 0]:.17g}" ixy="{I[0, 1]:.17g}" '
            f'ixz="{I[0, 2]:.17g}" iyy="{I[1, 1]:.17g}" iyz="{I[1, 2]:.17g}" izz="{I[2, 2]:.17g}"/>'
            f'</inertial>{_shapes(rng, k) if geometry else ""}</link>'
        )
        del rpy
    for k in range(1, nbodies):
        parent = int(rng.integers(0, k)) if branched else k - 1
        u = rng.uniform()
        jtype = "fixed" if u < fixed_fraction else ("prismatic" if u < fixed_fraction + prismatic_fraction else "revolute")
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        xyz = rng.uniform(-0.5, 0.5, 3)
        rpy = rng.uniform(-np.pi, np.pi, 3)
        limit = '<limit lower="-3.14159" upper="3.14159" effort="10" velocity="10"/>' if jtype == "revolute" else \
            '<limit lower="-1" upper="1" effort="10" velocity="10"/>' if jtype == "prismatic" else ""
        parts.append(
            f'<joint name="joint{k}" type="{jtype}"><parent link="link{parent}"/><child link="link{k}"/>'
            f'<origin xyz="{_vec(xyz)}" rpy="{_vec(rpy)}"/><axis xyz="{_vec(axis)}"/>{limit}</joint>'
        )
    parts.append("</robot>")
    return "\n".join(parts)
