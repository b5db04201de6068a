"""Models with Cosserat segment joints and the Euler–Lagrange oracle of their dynamics: shared by
the numeric kernels' tests (test_cosserat_segment.py, test_segment_algorithms.py) and the symbolic
twin's (test_symbolic_segment.py).

The oracle is independent of both: each body's world pose as a function of the coordinates,
written from the formulas (Rodrigues' exp for SO(3) and its SE(3) translation for a segment's
exp(ℓ ξ^) — or, for states where a segment is straight and untwisted (θ = |ℓ ω| = 0, where those
closed forms are 0/0), the Taylor series of the 4 × 4 matrix exponential —, a truncated series
for the free base's chart g₀ exp(ζ^)), the body twists (Rᵀ ṗ, vee(Rᵀ Ṙ)) by ``jtimes``,
T = ½ Σ νᵀ I ν, V of gravity; M = ∂²T/∂ẋ², h = ∂²T/∂ẋ∂x ẋ − ∂T/∂x + ∂V/∂x by AD (at ζ = 0 the
chart's rates are the base twist and its accelerations η̇, so M and h are those of (η, ṙ)).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

import locodyn as ld

GRAVITY = (0.4, -0.3, -9.81)
#: terms of the matrix-exponential series of a segment's pose (|ℓ ξ| < 1 at the states used:
#: truncation below 1/30! ≈ 4e-33, in value and in the two derivatives the oracle takes)
EXP_SERIES_TERMS = 30


def inertia(**kw):
    """A body's mass (kg), CoM (m) and inertia about it (kg m²), off every axis."""
    return dict(mass=kw.get("mass", 0.7), com=kw.get("com", (0.12, 0.03, -0.02)),
                inertia=np.diag(kw.get("moments", (0.011, 0.017, 0.023))))


def fixed_tree(gravity=GRAVITY):
    """Fixed base: a revolute joint, then a bend (k = 2) segment, then a full-strain (k = 6) segment
    with a non-trivial reference strain; a branch with a torsion-stretch (k = 2, B a matrix) segment."""
    b = ld.ModelBuilder("segments_fixed", base="fixed", gravity=gravity)
    b.add_base("ground", mass=0.0)
    b.add_body("arm", parent="ground", joint="revolute", axis=(0.0, 0.6, 0.8), xyz=(0.1, 0.0, 0.2),
               rpy=(0.2, -0.1, 0.3), **inertia())
    b.add_body("bend", parent="arm", joint="cosserat_segment", length=0.4, strains=("bend_y", "bend_z"),
               xyz=(0.3, 0.0, 0.0), rpy=(0.1, 0.2, -0.2), **inertia(mass=0.5))
    b.add_body("full", parent="bend", joint="cosserat_segment", length=0.25, strains=np.eye(6),
               reference_strain=(1.1, 0.05, -0.1, 0.3, -0.4, 0.6), **inertia(mass=0.3))
    B = np.zeros((6, 2))
    B[0, 0], B[3, 0], B[3, 1], B[5, 1] = 1.0, 0.5, 1.0, -0.3
    b.add_body("twist", parent="arm", joint="cosserat_segment", length=0.3, strains=B,
               reference_strain=(1.0, 0.0, 0.0, 0.2, 0.0, 0.5), xyz=(0.0, 0.1, 0.0),
               **inertia(mass=0.4))
    return b.build()


def free_tree(gravity=GRAVITY):
    """Free base: a bend-z (k = 1) segment from the base, a revolute joint, a (k = 2) segment with a
    non-trivial reference strain; a branch with a k = 6 segment."""
    b = ld.ModelBuilder("segments_free", base="free", gravity=gravity)
    b.add_base("hub", mass=2.0, com=(0.05, 0.0, 0.02), inertia=np.diag([0.1, 0.2, 0.25]))
    b.add_body("s1", parent="hub", joint="cosserat_segment", length=0.5, strains=("bend_z",),
               xyz=(0.2, 0.0, 0.0), **inertia())
    b.add_body("elbow", parent="s1", joint="revolute", axis=(0.0, 1.0, 0.0), rpy=(0.3, 0.0, 0.1),
               **inertia(mass=0.6))
    b.add_body("s2", parent="elbow", joint="cosserat_segment", length=0.3, strains=("shear_y", "torsion"),
               reference_strain=(0.9, 0.1, 0.0, 0.0, 0.7, -0.2), xyz=(0.1, 0.0, 0.0),
               **inertia(mass=0.4))
    b.add_body("s3", parent="hub", joint="cosserat_segment", length=0.2, strains=np.eye(6),
               reference_strain=(1.0, 0.0, 0.1, -0.2, 0.3, 0.0), xyz=(-0.1, 0.1, 0.0), rpy=(0.0, 0.4, 0.0),
               **inertia(mass=0.3))
    return b.build()


def one_segment(strains, xi0, length=0.6, gravity=(0.0, 0.0, 0.0)):
    """A fixed base and one segment (``strains``, reference strain ``xi0``) carrying a body."""
    b = ld.ModelBuilder("one", base="fixed", gravity=gravity)
    b.add_base("start", mass=0.0)
    b.add_body("tip", parent="start", joint="cosserat_segment", length=length, strains=strains,
               reference_strain=xi0, mass=1.0, com=(0.1, 0.0, 0.0), inertia=np.eye(3) * 0.01)
    return b.build()


# --- the Euler–Lagrange oracle ---------------------------------------------------------------


def _hat(w):
    return ca.vertcat(ca.horzcat(0, -w[2], w[1]), ca.horzcat(w[2], 0, -w[0]), ca.horzcat(-w[1], w[0], 0))


def _rodrigues(w):
    """exp(ω^) = 1 + sin θ/θ ω^ + (1 − cos θ)/θ² ω^² (θ = |ω| ≠ 0 at the states drawn)."""
    th = ca.sqrt(ca.dot(w, w))
    W = _hat(w)
    return ca.DM.eye(3) + ca.sin(th) / th * W + (1 - ca.cos(th)) / th**2 * (W @ W)


def _segment_pose(X):
    """exp_SE(3)(X^) for X = (v, ω): (exp ω^, (1 + (1 − cos θ)/θ² ω^ + (θ − sin θ)/θ³ ω^²) v)."""
    v, w = X[:3], X[3:]
    th = ca.sqrt(ca.dot(w, w))
    W = _hat(w)
    V = ca.DM.eye(3) + (1 - ca.cos(th)) / th**2 * W + (th - ca.sin(th)) / th**3 * (W @ W)
    return _rodrigues(w), V @ v


def _series_exp(X, terms):
    """Σ_{n<terms} (X^)ⁿ / n! of the 4 × 4 matrix X^ = [[ω^, v], [0, 0]]: (R, p)."""
    Z = ca.SX.zeros(4, 4)
    Z[:3, :3] = _hat(X[3:])
    Z[:3, 3] = X[:3]
    E, term = ca.SX.eye(4), ca.SX.eye(4)
    for n in range(1, terms):
        term = term @ Z / n
        E = E + term
    return E[:3, :3], E[:3, 3]


def _chart_pose(zeta):
    """g₀ exp(ζ^) to fourth order in ζ (4 × 4 series): exact to the second derivative at ζ = 0."""
    return _series_exp(zeta, 5)


def _spatial_inertia(m, c, Ic):
    C = np.array([[0, -c[2], c[1]], [c[2], 0, -c[0]], [-c[1], c[0], 0]])
    return np.block([[m * np.eye(3), -m * C], [m * C, Ic - m * C @ C]])


def _pose_map(model, q, x, series=False):
    """The world poses (R_i, p_i) (CasADi) of every body at q shifted by the coordinates x (nv,)
    (x = 0 is the state q; a free base's x is its chart ζ); ``series`` as for
    :func:`euler_lagrange`."""
    free = model.base == "free"
    nb = model.nbodies
    qs, vs = model.arrays["joint_q_start"], model.arrays["joint_v_start"]
    segs = {s.body: s for s in model.segments}
    R, p = [None] * nb, [None] * nb
    for i in range(nb):
        if i == 0:
            if free:
                quat = q[3:7] / np.linalg.norm(q[3:7])
                w_, x_, y_, z_ = quat
                R0 = np.array([[1 - 2 * (y_**2 + z_**2), 2 * (x_ * y_ - w_ * z_), 2 * (x_ * z_ + w_ * y_)],
                               [2 * (x_ * y_ + w_ * z_), 1 - 2 * (x_**2 + z_**2), 2 * (y_ * z_ - w_ * x_)],
                               [2 * (x_ * z_ - w_ * y_), 2 * (y_ * z_ + w_ * x_), 1 - 2 * (x_**2 + y_**2)]])
                Rc, pc = _chart_pose(x[:6])
                R[0], p[0] = ca.DM(R0) @ Rc, ca.DM(q[:3]) + ca.DM(R0) @ pc
            else:
                R[0], p[0] = ca.DM.eye(3), ca.DM.zeros(3)
            continue
        # the joint's coordinates: q's values shifted by x (x = 0 at the state)
        iv = vs[i]
        nvi = model.arrays["joint_nv"][i]
        r = ca.DM(q[qs[i]:qs[i] + nvi]) + x[iv:iv + nvi]
        if i in segs:
            s = segs[i]
            X = s.length * (ca.DM(s.reference_strain) + ca.DM(s.basis) @ r)
            Rj, pj = _series_exp(X, EXP_SERIES_TERMS) if series else _segment_pose(X)
        elif model.joint_types[i] == ld.model.joints.REVOLUTE:
            Rj, pj = _rodrigues(ca.DM(model.axes[i]) * r[0]), ca.DM.zeros(3)
        else:
            raise AssertionError("kind not in these trees")
        par = int(model.parents[i])
        Rp, pp = ca.DM(model.placement_rotations[i]), ca.DM(model.placement_translations[i])
        R[i] = R[par] @ Rp @ Rj
        p[i] = p[par] + R[par] @ (pp + Rp @ pj)
    return R, p


def _twists(R, p, x, xd):
    """Each body's twist (Rᵀ ṗ, vee(Rᵀ Ṙ)) (6,) in its own frame along ẋ = xd (CasADi)."""
    out = []
    for Ri, pi in zip(R, p):
        Om = Ri.T @ ca.jtimes(Ri, x, xd)
        out.append(ca.vertcat(Ri.T @ ca.jtimes(pi, x, xd), ca.vertcat(Om[2, 1], Om[0, 2], Om[1, 0])))
    return out


def euler_lagrange(model, q, series=False):
    """(M (nv, nv), h(v) as a function of v (nv,) → (nv,)) at q by Lagrange's equations on the pose
    map; ``series``: each segment's pose by the matrix-exponential series (regular at θ = 0)
    rather than the closed forms."""
    nvb = model.nv_base
    x = ca.SX.sym("x", model.nv)
    xd = ca.SX.sym("xd", model.nv)
    R, p = _pose_map(model, q, x, series)
    T, V = 0, 0
    g = ca.DM(model.gravity)
    for i, nu in enumerate(_twists(R, p, x, xd)):
        Ii = ca.DM(_spatial_inertia(model.masses[i], model.coms[i], model.inertias[i]))
        T = T + 0.5 * ca.dot(nu, Ii @ nu)
        V = V - model.masses[i] * ca.dot(g, p[i] + R[i] @ ca.DM(model.coms[i]))
    dT = ca.gradient(T, xd)
    M = ca.jacobian(dT, xd)
    h = ca.jacobian(dT, x) @ xd - ca.gradient(T, x) + ca.gradient(V, x)
    at0 = {"x": np.zeros(model.nv)}
    Mf = ca.Function("M", [x, xd], [M])
    hf = ca.Function("h", [x, xd], [h])
    assert nvb in (0, 6)
    return np.array(Mf(at0["x"], np.zeros(model.nv))), lambda v: np.array(hf(at0["x"], v)).ravel()


def body_jacobians_and_poses(model, q):
    """(J (nb, 6, nv), H (nb, 4, 4)) at q from the pose map: ν_i = J_i v is body i's twist in its
    own frame ((linear, angular); for a free base, v's first six entries the base twist), H_i its
    world pose."""
    x = ca.SX.sym("x", model.nv)
    xd = ca.SX.sym("xd", model.nv)
    R, p = _pose_map(model, q, x)
    zero = np.zeros(model.nv)
    J = np.array([np.array(ca.Function("J", [x, xd], [ca.jacobian(nu, xd)])(zero, zero))
                  for nu in _twists(R, p, x, xd)])
    H = np.zeros((model.nbodies, 4, 4))
    for i in range(model.nbodies):
        H[i, :3, :3] = np.array(ca.Function("R", [x], [R[i]])(zero))
        H[i, :3, 3] = np.array(ca.Function("p", [x], [p[i]])(zero)).ravel()
        H[i, 3, 3] = 1.0
    return J, H
