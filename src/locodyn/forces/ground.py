"""Compliant ground contact with (anisotropic) regularised Coulomb friction.

The ground is the plane n · x = h of the world (unit normal n, height h, m). Every collision
geometry of the model (``model.geometries``, role "collision") gives fixed contact candidates,
each a point of the body found afresh at every evaluation:

=============  ===================================================================================
sphere         its lowest point: x = c − r n_B (c its centre, n_B = Rᵀ n the normal in body axes)
capsule        the two end spheres (centres at z = ±L/2 of the capsule frame): two such points
cylinder       the lowest point of each end circle (centre c, axis a, radius r):
               x = c − r w / |w|, w = n_B − (n_B · a) a (the centre itself when the axis is
               within CIRCLE_FLAT_TOL of n: the face lies flat and all its rim is equally low)
disc           the lowest point of its circle (a wheel)
box            its 8 corners
mesh           the 8 corners of its bounding box (``Geometry.mesh_bounds``)
=============  ===================================================================================

Per candidate, with x_W = p + R x its world position and v = R (V + Ω × x) the velocity of the
body's material point there:

* penetration δ = h − n · x_W, rate δ̇ = −n · v; no force unless δ > 0;
* normal force (never pulling, N ≥ 0):
  ``law="linear"`` (Kelvin–Voigt) N = max(0, k δ + c δ̇), k in N/m, c in N s/m, potential ½ k δ²;
  ``law="hunt_crossley"`` (Hunt & Crossley 1975) N = max(0, k δ^p (1 + c δ̇)), k in N/m^p, c in
  s/m, p the ``exponent`` (3/2 for a Hertzian contact), potential k δ^(p+1)/(p+1). The linear
  law jumps by c δ̇ at first touch; Hunt–Crossley's force is continuous, and its coefficient of
  restitution e at impact speed v_in solves c v_in − ln(1 + c v_in) = −c e v_in − ln(1 − c e v_in)
  (gravity neglected during the impact; independent of k, p and the mass);
* slip u = v − (n · v) n, regularised direction û = u / sqrt(|u|² + v_s²) (v_s the
  ``slip_velocity``: |û| < 1 below it, smooth at u = 0; at |u| = v_s the friction is 71 % of μN);
* isotropic Coulomb friction, ``friction = μ``: f = −μ N û;
* LuGre friction, ``friction = LuGre(static, kinetic, stiffness, …)`` (:mod:`locodyn.forces.lugre`):
  a bristle deflection z per contact point, state of the contact that the integrator carries
  (3 entries per point, world axes): static friction without creep, the Stribeck effect;
* anisotropic Coulomb friction (Hu, Nirody, Scott & Shelley, PNAS 106:10081, 2009),
  ``friction = AnisotropicFriction(forward, backward, lateral)``: t̂ the carrying body's x axis
  projected on the ground plane, n̂ = n × t̂, and f = −N (μ_t (û · t̂) t̂ + μ_n (û · n̂) n̂) with
  μ_t = forward if û · t̂ > 0 else backward, μ_n = lateral (μ_n alone when the body's x axis is
  within CIRCLE_FLAT_TOL of the normal).

The contact force N n + f acts at x. Each candidate is one row of the contact table (point,
normal force, friction force, slip velocity: :data:`~locodyn.forces.base.CONTACT_WIDTH`), which
:func:`locodyn.simulate` records (``Trajectory.contacts``); the power of these forces (damping
and friction dissipate, the spring stores ½ k δ²) enters the Trajectory's energy balance.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from locodyn.forces.base import (
    C_FRICTION,
    C_NORMAL,
    C_POINT,
    C_SLIP,
    ForceModel,
    add_point_force,
    as_nonnegative,
    as_positive,
    as_vector3,
)
from locodyn.forces.lugre import LUGRE_STATE, LuGre, lugre_law

#: op code of the instruction (see :mod:`locodyn.forces.evaluate`)
GROUND = 4
#: contact laws
LAWS = {"linear": 0, "hunt_crossley": 1}
#: candidate kinds: a point at distance r below a centre (sphere, corner: r = 0), a circle's rim
POINT, CIRCLE = 0, 1
#: an axis closer than this to the plane normal (|sin| of the angle) counts as along it
CIRCLE_FLAT_TOL = 1e-9
# params = header (G_*), then per candidate (body, kind, centre (3), axis (3), radius); G_LUGRE
# 1 for LuGre friction, its parameters (LuGre.parameters(), 7) from G_LUGRE_P
G_K, G_C, G_LAW, G_EXP, G_FWD, G_BWD, G_LAT, G_ANISO, G_H, G_N, G_VS, G_COUNT = 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 12, 13
G_LUGRE, G_LUGRE_P = 14, 15
G_HEADER = 22
CAND_WIDTH = 9


class AnisotropicFriction:
    """Coulomb coefficients that depend on the slip direction in the body (Hu et al. 2009).

    Args:
        forward: μ_t for slip along +x of the body (head-wards for locodyn's snakes) (≥ 0).
        backward: μ_t for slip along −x (≥ 0).
        lateral: μ_n for slip across the body, in the ground plane (≥ 0).
    """

    def __init__(self, forward, backward, lateral):
        self.forward = as_nonnegative("AnisotropicFriction: forward", forward)
        self.backward = as_nonnegative("AnisotropicFriction: backward", backward)
        self.lateral = as_nonnegative("AnisotropicFriction: lateral", lateral)

    def __repr__(self):
        return f"AnisotropicFriction(forward={self.forward}, backward={self.backward}, lateral={self.lateral})"


@njit(cache=True)
def ground_kernel(params, o, first, W_R_B, W_p_B, B_v_B, out, contacts, energy, state, rate, s0):
    """out[i] += the contact wrenches on body i (body frame, at its origin); contact rows
    first … first + count − 1 written; energy[0] += the springs' potential (module docstring).
    With LuGre friction, candidate j's bristle deflection is state[s0 + 3 j : s0 + 3 j + 3]
    and its rate goes into the same entries of ``rate``."""
    k, c, hunt, p_exp = params[o + G_K], params[o + G_C], params[o + G_LAW] != 0.0, params[o + G_EXP]
    lugre = params[o + G_LUGRE] != 0.0
    lp = o + G_LUGRE_P
    mu_c, mu_s, sg0, sg1, sg2, v_st, t_rel = (params[lp], params[lp + 1], params[lp + 2], params[lp + 3],
                                              params[lp + 4], params[lp + 5], params[lp + 6])
    mu_f, mu_b, mu_l, aniso = params[o + G_FWD], params[o + G_BWD], params[o + G_LAT], params[o + G_ANISO] != 0.0
    h, vs = params[o + G_H], params[o + G_VS]
    n0, n1, n2 = params[o + G_N], params[o + G_N + 1], params[o + G_N + 2]
    U = 0.0
    for j in range(int(params[o + G_COUNT])):
        b = o + G_HEADER + CAND_WIDTH * j
        i = int(params[b])
        R = W_R_B[i]
        # n_B = Rᵀ n (the plane normal in body axes)
        m0 = R[0, 0] * n0 + R[1, 0] * n1 + R[2, 0] * n2
        m1 = R[0, 1] * n0 + R[1, 1] * n1 + R[2, 1] * n2
        m2 = R[0, 2] * n0 + R[1, 2] * n1 + R[2, 2] * n2
        x0, x1, x2, r = params[b + 2], params[b + 3], params[b + 4], params[b + 8]
        if params[b + 1] == CIRCLE:
            # lowest rim point x = c − r w/|w|, w = n_B − (n_B·a) a
            a0, a1, a2 = params[b + 5], params[b + 6], params[b + 7]
            d = m0 * a0 + m1 * a1 + m2 * a2
            w0, w1, w2 = m0 - d * a0, m1 - d * a1, m2 - d * a2
            wn = np.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
            if wn > CIRCLE_FLAT_TOL:
                x0, x1, x2 = x0 - r * w0 / wn, x1 - r * w1 / wn, x2 - r * w2 / wn
        else:
            # lowest point of the sphere x = c − r n_B
            x0, x1, x2 = x0 - r * m0, x1 - r * m1, x2 - r * m2
        # x_W = p + R x,  δ = h − n·x_W
        y0 = W_p_B[i, 0] + R[0, 0] * x0 + R[0, 1] * x1 + R[0, 2] * x2
        y1 = W_p_B[i, 1] + R[1, 0] * x0 + R[1, 1] * x1 + R[1, 2] * x2
        y2 = W_p_B[i, 2] + R[2, 0] * x0 + R[2, 1] * x1 + R[2, 2] * x2
        delta = h - (n0 * y0 + n1 * y1 + n2 * y2)
        # v = R (V + Ω × x): the material point's velocity, world axes
        V, Om = B_v_B[i, :3], B_v_B[i, 3:]
        b0 = V[0] + Om[1] * x2 - Om[2] * x1
        b1 = V[1] + Om[2] * x0 - Om[0] * x2
        b2 = V[2] + Om[0] * x1 - Om[1] * x0
        v0 = R[0, 0] * b0 + R[0, 1] * b1 + R[0, 2] * b2
        v1 = R[1, 0] * b0 + R[1, 1] * b1 + R[1, 2] * b2
        v2 = R[2, 0] * b0 + R[2, 1] * b1 + R[2, 2] * b2
        vn = n0 * v0 + n1 * v1 + n2 * v2
        # slip u = v − (n·v) n
        u0, u1, u2 = v0 - vn * n0, v1 - vn * n1, v2 - vn * n2
        N = N_el = 0.0
        if delta > 0.0:
            # N = max(0, k δ + c δ̇) or max(0, k δ^p (1 + c δ̇)), δ̇ = −n·v; U = ½ k δ² or k δ^(p+1)/(p+1)
            if hunt:
                N_el = k * delta ** p_exp
                N = N_el * (1.0 - c * vn)
                U += N_el * delta / (p_exp + 1.0)
            else:
                N_el = k * delta
                N = N_el - c * vn
                U += 0.5 * k * delta * delta
            N = max(N, 0.0)
        f0 = f1 = f2 = 0.0
        if lugre:
            # LuGre: f and ż from the bristle deflection z of this point (locodyn.forces.lugre)
            zs = s0 + LUGRE_STATE * j
            z0, z1, z2 = state[zs], state[zs + 1], state[zs + 2]
            f0, f1, f2, rate[zs], rate[zs + 1], rate[zs + 2] = lugre_law(N, u0, u1, u2, z0, z1, z2, n0, n1, n2,
                                                                         mu_c, mu_s, sg0, sg1, sg2, v_st, t_rel)
            # the bristle spring's ½ σ0 N_el |z|², N_el the elastic part of N (a function of the pose)
            U += 0.5 * sg0 * N_el * (z0 * z0 + z1 * z1 + z2 * z2)
        elif N > 0.0:
            # û = u / sqrt(|u|² + v_s²)
            s = 1.0 / np.sqrt(u0 * u0 + u1 * u1 + u2 * u2 + vs * vs)
            e0, e1, e2 = u0 * s, u1 * s, u2 * s
            if aniso:
                # t̂ = body x axis projected on the plane, n̂ = n × t̂
                d = n0 * R[0, 0] + n1 * R[1, 0] + n2 * R[2, 0]
                t0, t1, t2 = R[0, 0] - d * n0, R[1, 0] - d * n1, R[2, 0] - d * n2
                tn = np.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
                if tn > CIRCLE_FLAT_TOL:
                    t0, t1, t2 = t0 / tn, t1 / tn, t2 / tn
                    l0, l1, l2 = n1 * t2 - n2 * t1, n2 * t0 - n0 * t2, n0 * t1 - n1 * t0
                    # f = −N (μ_t (û·t̂) t̂ + μ_n (û·n̂) n̂)
                    ut = e0 * t0 + e1 * t1 + e2 * t2
                    ul = e0 * l0 + e1 * l1 + e2 * l2
                    mt = (mu_f if ut > 0.0 else mu_b) * ut
                    f0 = -N * (mt * t0 + mu_l * ul * l0)
                    f1 = -N * (mt * t1 + mu_l * ul * l1)
                    f2 = -N * (mt * t2 + mu_l * ul * l2)
                else:
                    f0, f1, f2 = -N * mu_l * e0, -N * mu_l * e1, -N * mu_l * e2
            else:
                # f = −μ N û
                f0, f1, f2 = -N * mu_f * e0, -N * mu_f * e1, -N * mu_f * e2
        # F_B = Rᵀ (N n + f),  τ_B = x × F_B
        F0, F1, F2 = N * n0 + f0, N * n1 + f1, N * n2 + f2
        g0 = R[0, 0] * F0 + R[1, 0] * F1 + R[2, 0] * F2
        g1 = R[0, 1] * F0 + R[1, 1] * F1 + R[2, 1] * F2
        g2 = R[0, 2] * F0 + R[1, 2] * F1 + R[2, 2] * F2
        add_point_force(out, i, x0, x1, x2, g0, g1, g2)
        row = contacts[first + j]
        row[C_POINT], row[C_POINT + 1], row[C_POINT + 2] = y0, y1, y2
        row[C_NORMAL], row[C_NORMAL + 1], row[C_NORMAL + 2] = N * n0, N * n1, N * n2
        row[C_FRICTION], row[C_FRICTION + 1], row[C_FRICTION + 2] = f0, f1, f2
        row[C_SLIP], row[C_SLIP + 1], row[C_SLIP + 2] = u0, u1, u2
    energy[0] += U


def contact_candidates(model) -> tuple[np.ndarray, list[str]]:
    """(table (nc, CAND_WIDTH), names (nc,)): the contact candidates of the model's collision
    geometries, in body coordinates (module table), and a name per candidate
    (``<geometry>`` or ``<geometry>:<k>``)."""
    rows, names = [], []
    for g in model.geometries:
        if g.role != "collision":
            continue
        R, p, size = np.asarray(g.R_BG), np.asarray(g.p_BG), np.asarray(g.size)
        z = R[:, 2]
        if g.kind == "sphere":
            points = [(POINT, p, z, size[0])]
        elif g.kind == "capsule":
            points = [(POINT, p + s * 0.5 * size[1] * z, z, size[0]) for s in (1.0, -1.0)]
        elif g.kind == "cylinder":
            points = [(CIRCLE, p + s * 0.5 * size[1] * z, z, size[0]) for s in (1.0, -1.0)]
        elif g.kind == "disc":
            points = [(CIRCLE, p, z, size[0])]
        else:
            if g.kind == "box":
                lo, hi = -0.5 * size, 0.5 * size
            elif g.mesh_bounds is not None:
                lo, hi = np.asarray(g.mesh_bounds)
            else:
                raise ValueError(f"Ground: the collision mesh {g.name!r} of link {g.link!r} has no bounding box "
                                 f"({g.mesh_note}); give that link a primitive collision shape")
            corners = [np.array([(hi if (k >> a) & 1 else lo)[a] for a in range(3)]) for k in range(8)]
            points = [(POINT, p + R @ x, z, 0.0) for x in corners]
        for k, (kind, centre, axis, radius) in enumerate(points):
            rows.append([g.body, kind, *centre, *axis, radius])
            names.append(g.name if len(points) == 1 else f"{g.name}:{k}")
    if not rows:
        raise ValueError(f"Ground: model {model.name!r} has no collision geometry to touch the ground; add shapes "
                         f"with ModelBuilder.add_geometry or <collision> elements")
    return np.array(rows, dtype=np.float64), names


class Ground(ForceModel):
    """A compliant plane with Coulomb friction touching every collision geometry of the model.

    Args:
        stiffness: k > 0: N/m (``law="linear"``) or N/m^p (``"hunt_crossley"``).
        damping: c ≥ 0: N s/m (linear) or s/m (Hunt–Crossley).
        friction: μ ≥ 0 (isotropic Coulomb), an :class:`AnisotropicFriction` or a
            :class:`~locodyn.forces.LuGre` (friction with state: stiction, Stribeck).
        height: h (m) of the plane along its normal.
        normal: (3,) the plane's upward normal in the world (normalised here).
        slip_velocity: v_s > 0 (m/s), the speed below which Coulomb friction is regularised
            (unused by LuGre friction, which has its own Stribeck velocity).
        law: "linear" or "hunt_crossley"; exponent: p > 0 of Hunt–Crossley (3/2: Hertz).

    The equations are in the module docstring. Every invalid value raises a ValueError naming
    the argument and what was found.
    """

    def __init__(self, stiffness, damping, friction, height=0.0, normal=(0.0, 0.0, 1.0), slip_velocity=1e-3,
                 law="linear", exponent=1.5):
        self.stiffness = as_positive("Ground: stiffness", stiffness)
        self.damping = as_nonnegative("Ground: damping", damping)
        if isinstance(friction, (AnisotropicFriction, LuGre)):
            self.friction = friction
        else:
            self.friction = as_nonnegative("Ground: friction", friction)
        try:
            self.height = float(height)
        except (TypeError, ValueError):
            self.height = float("nan")
        if not np.isfinite(self.height):
            raise ValueError(f"Ground: height must be a finite number (m), found {height!r}")
        n = as_vector3("Ground: normal", normal)
        norm = float(np.linalg.norm(n))
        if norm == 0.0:
            raise ValueError(f"Ground: normal must be a nonzero vector, found {normal!r}")
        self.normal = n / norm
        self.slip_velocity = as_positive("Ground: slip_velocity", slip_velocity)
        if law not in LAWS:
            raise ValueError(f"Ground: law must be one of {list(LAWS)}, found {law!r}")
        self.law = law
        self.exponent = as_positive("Ground: exponent", exponent)

    def _coefficients(self):
        f = self.friction
        if isinstance(f, AnisotropicFriction):
            return f.forward, f.backward, f.lateral, 1.0
        if isinstance(f, LuGre):
            return 0.0, 0.0, 0.0, 0.0
        return f, f, f, 0.0

    def instruction(self, model):
        table, _ = contact_candidates(model)
        head = np.zeros(G_HEADER)
        head[G_K], head[G_C], head[G_LAW], head[G_EXP] = self.stiffness, self.damping, LAWS[self.law], self.exponent
        head[G_FWD], head[G_BWD], head[G_LAT], head[G_ANISO] = self._coefficients()
        head[G_H], head[G_N:G_N + 3], head[G_VS], head[G_COUNT] = (self.height, self.normal, self.slip_velocity,
                                                                   table.shape[0])
        nstate = 0
        if isinstance(self.friction, LuGre):
            head[G_LUGRE], head[G_LUGRE_P:G_HEADER] = 1.0, self.friction.parameters()
            nstate = LUGRE_STATE * table.shape[0]
        else:
            head[G_LUGRE_P:G_HEADER] = 1.0  # unread; nonzero so that no division by zero could occur
        return GROUND, np.concatenate([head, table.reshape(-1)]), table.shape[0], nstate

    def contact_names(self, model) -> list[str]:
        """The name of each contact row (its geometry, ``:k`` for the k-th point of a shape)."""
        return contact_candidates(model)[1]

    def contacts(self, model, t, W_H_B, B_v_B, state=None) -> tuple[np.ndarray, np.ndarray, float]:
        """Python form: (wrenches (nb, 6), contact rows (nc, CONTACT_WIDTH), potential J); with
        LuGre friction at the bristle deflections ``state`` (3 nc,) (zero if None)."""
        return self._evaluate(model, W_H_B, B_v_B, state)[:3]

    def state_rate(self, model, t, W_H_B, B_v_B, state=None) -> np.ndarray:
        """Python form of the rate of the contact's own state (3 nc,) with LuGre friction (the
        bristles' ż, world axes), (0,) otherwise."""
        return self._evaluate(model, W_H_B, B_v_B, state)[3]

    def _evaluate(self, model, W_H_B, B_v_B, state):
        table, _ = contact_candidates(model)
        lugre = self.friction if isinstance(self.friction, LuGre) else None
        nz = LUGRE_STATE * table.shape[0] if lugre else 0
        z_all = np.zeros(nz) if state is None else np.asarray(state, dtype=np.float64).reshape(nz)
        rate = np.zeros(nz)
        n, h, vs = self.normal, self.height, self.slip_velocity
        mu_f, mu_b, mu_l, aniso = self._coefficients()
        out = np.zeros((model.nbodies, 6))
        rows = np.zeros((table.shape[0], 12))
        U = 0.0
        for j, (body, kind, *rest) in enumerate(table):
            i = int(body)
            R, p = W_H_B[i, :3, :3], W_H_B[i, :3, 3]
            centre, axis, r = np.array(rest[:3]), np.array(rest[3:6]), rest[6]
            nB = R.T @ n
            if kind == CIRCLE:
                w = nB - (nB @ axis) * axis
                x = centre - r * w / np.linalg.norm(w) if np.linalg.norm(w) > CIRCLE_FLAT_TOL else centre
            else:
                x = centre - r * nB
            xW = p + R @ x
            delta = h - n @ xW
            v = R @ (B_v_B[i, :3] + np.cross(B_v_B[i, 3:], x))
            u = v - (n @ v) * n
            N = N_el = 0.0
            if delta > 0.0:
                if self.law == "hunt_crossley":
                    N_el = self.stiffness * delta ** self.exponent
                    N = N_el * (1.0 - self.damping * (n @ v))
                    U += self.stiffness * delta ** (self.exponent + 1.0) / (self.exponent + 1.0)
                else:
                    N_el = self.stiffness * delta
                    N = N_el - self.damping * (n @ v)
                    U += 0.5 * self.stiffness * delta ** 2
                N = max(N, 0.0)
            f = np.zeros(3)
            if lugre is not None:
                z = z_all[LUGRE_STATE * j : LUGRE_STATE * (j + 1)]
                f, rate[LUGRE_STATE * j : LUGRE_STATE * (j + 1)] = lugre.law(N, u, z, n)
                U += 0.5 * lugre.stiffness * N_el * (z @ z)
            elif N > 0.0:
                e = u / np.sqrt(u @ u + vs ** 2)
                t_axis = R[:, 0] - (n @ R[:, 0]) * n
                if not aniso:
                    f = -mu_f * N * e
                elif np.linalg.norm(t_axis) > CIRCLE_FLAT_TOL:
                    t_axis = t_axis / np.linalg.norm(t_axis)
                    across = np.cross(n, t_axis)
                    mu_t = mu_f if e @ t_axis > 0.0 else mu_b
                    f = -N * (mu_t * (e @ t_axis) * t_axis + mu_l * (e @ across) * across)
                else:
                    f = -mu_l * N * e
            F_B = R.T @ (N * n + f)
            out[i, :3] += F_B
            out[i, 3:] += np.cross(x, F_B)
            rows[j] = np.concatenate([xW, N * n, f, u])
        return out, rows, U, rate

    def wrenches(self, model, t, W_H_B, B_v_B, state=None):
        return self.contacts(model, t, W_H_B, B_v_B, state)[0]

    def potential_energy(self, model, t, W_H_B, state=None):
        return self.contacts(model, t, W_H_B, np.zeros((model.nbodies, 6)), state)[2]

    def __repr__(self):
        return (f"Ground(stiffness={self.stiffness}, damping={self.damping}, friction={self.friction!r}, "
                f"height={self.height}, normal={tuple(self.normal.tolist())}, slip_velocity={self.slip_velocity}, "
                f"law={self.law!r})")

