"""A soft Cosserat rod clamped to a body of a rigid tree: the coupled equations of motion.

The rod's X = 0 section is clamped to body b of a :class:`locodyn.Model` at a constant
placement g_bc = (R_bc, p_bc) (the clamp frame c in b's frame; the rod's reference centreline
along +x of c). The coordinates are (q_t, q) — the tree's (nq,) and the rod's GVS strain
coordinates (n,) — with velocities (v_t, q̇) (nv + n). The clamp's twist in its own frame and
its rate are those of a frame of the tree,

    η₀ = J_c(q_t) v_t,   η̇₀ = J_c v̇_t + J̇_c v_t,
    J_c = Ad_{g_bc}⁻¹ J_b,  J̇_c v_t = Ad_{g_bc}⁻¹ a_b

(J_b the body Jacobian of b, :func:`locodyn.frame_jacobian`'s "body"; a_b b's acceleration at
v̇_t = 0, Featherstone eq. 5.7, its own frame), so that the free rod's velocities (η₀, q̇) of
:mod:`~locodyn.cosserat.free` are v_f = T (v_t, q̇), T = blockdiag(J_c, I_n). The free rod's
residual r_f = M_f v̇_f + b_f + K q + D q̇ + A − Q_f (6 + n: the rod's Newton–Euler equations
about the clamp, then its strain equations; gravity turned into the clamp frame) is the
virtual power of the rod for any motion of its X = 0 section; the virtual power principle for
the whole system, δv_f = T δv, then gives (SoRoSim's composition of rigid joints and soft links
in one set of GVS equations, Mathew, Renda et al., IEEE RAM 2022)

    r = [ M_t v̇_t + h_t(q_t, v_t) − τ ; 0 ] + Tᵀ r_f(T v̇ + (J̇_c v_t, 0)) = 0,

that is M = [[M_t + J_cᵀ M₀₀ J_c, J_cᵀ M₀q], [M_q0 J_c, M_qq]] and
h = [h_t + J_cᵀ (b₀ + M₀₀ J̇_c v_t − Q₀), b_q + M_q0 J̇_c v_t + K q + D q̇ + A − Q_q]
(M_t, h_t = rnea(q_t, v_t, 0) the tree's mass matrix and bias with its gravity; M_f's blocks
M₀₀ (6, 6), M₀q, M_qq). The tree's part is the RNEA itself (rnea(q_t, v_t, v̇_t) = M_t v̇_t
+ h_t), the rod's the free-rod kernel (:func:`locodyn.cosserat.free._residual`): no term is
differentiated numerically.

The environment's loads on the rod — the ground, the drag (RFT, quadratic or both), an added
mass, buoyancy and Lighthill's tail force, :func:`~locodyn.cosserat.dynamics.simulate_soft`'s —
enter through r_f alone, as the free rod's kernel computes them at the sections' world poses
and twists (the clamp's pose and twist those of the free head): Q_env in r_f, so that Tᵀ r_f
carries their wrench about the clamp to the tree, J_cᵀ Q_env,0, and 𝓐 in M_f. The tree's
bodies get none of their own.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from locodyn.algorithms._inputs import EMPTY_FEXT
from locodyn.algorithms._spatial import motion_to_child
from locodyn.algorithms.crba import crba_kernel
from locodyn.algorithms.jacobians import jacobian_kernel
from locodyn.algorithms.kinematics import body_twists, local_transforms, world_poses
from locodyn.algorithms.rnea import rnea_kernel
from locodyn.constraints.stage import bias_accelerations_into
from locodyn.cosserat._checks import fluid_density
from locodyn.cosserat.actuation import check_tendons, tendon_arrays
from locodyn.cosserat.added_mass import added_mass_density
from locodyn.cosserat.contact import (P_ON, P_RFT, check_drag, drag_power,
                                      ground_arrays, ground_tangent, ground_wrench,
                                      quadratic_arrays, quadratic_power)
from locodyn.cosserat.free import _residual
from locodyn.cosserat.grid import GVSGrid, TipBody
from locodyn.cosserat.rod import Rod
from locodyn.cosserat.tail import check_lighthill, tail_array, tail_power
from locodyn.model.model import Model
from locodyn.model.state_table import require_constant_subspace

#: a placement rotation must be orthonormal to this (max |RᵀR − I|), with det R > 0
ROTATION_TOL = 1e-9


@njit(cache=True)
def clamp_kinematics(ints, reals, q, v, body, R_bc, p_bc, J):
    """The clamp frame c of ``body`` at (R_bc, p_bc): its world pose (R_c (3, 3), p_c (3,), m),
    J (6, nv) its body Jacobian (written), its twist η₀ = J v and J̇ v (6,) (its frame;
    m/s, rad/s, m/s², rad/s²), and the bodies' world poses W_R_B (nb, 3, 3), W_p_B (nb, 3)
    and twists ν (nb, 6) (own frames)."""
    P_R_B, P_p_B = local_transforms(ints, reals, q)
    W_R_B, W_p_B = world_poses(ints, P_R_B, P_p_B)
    nu = body_twists(ints, reals, P_R_B, P_p_B, v)
    acc = np.empty_like(nu)
    # a_i = Ad⁻¹_{g_λi} a_λ + ν_i × S_i q̇_i  (Featherstone eq. 5.7, v̇ = 0)
    bias_accelerations_into(ints, reals, P_R_B, P_p_B, nu, v, acc)
    # J_c = Ad_{g_bc}⁻¹ J_b (the frame's own Jacobian)
    jacobian_kernel(ints, reals, q, body, R_bc, p_bc, 0, J)
    # g_wc = g_wb g_bc
    R_c = W_R_B[body] @ R_bc
    p_c = W_p_B[body] + W_R_B[body] @ p_bc
    eta0 = J @ v
    # J̇_c v = Ad_{g_bc}⁻¹ a_b (g_bc constant)
    bias = np.empty(6)
    motion_to_child(R_bc, p_bc, acc[body], bias)
    return R_c, p_c, eta0, bias, W_R_B, W_p_B, nu


class AttachedRod:
    """A soft :class:`~locodyn.cosserat.rod.Rod` whose X = 0 section is clamped to a body of a
    rigid tree (:class:`locodyn.Model`): the static parts of the coupled model.

    Args:
        model: the tree (fixed, free or planar base; revolute, prismatic and spherical joints).
        rod: the rod (its strain modes give the n coordinates q).
        body: the name of the tree body that carries the rod.
        placement: (R (3, 3), p (3,)): the clamp frame in the body's frame (a rotation, m); the
            rod's reference centreline starts at p along R's x axis. Default: the body frame.
        intervals: the rod's grid (:class:`~locodyn.cosserat.grid.GVSGrid`), ≥ 1.
        tip_body: a :class:`~locodyn.cosserat.grid.TipBody` on the rod's tip, or None.
        gravity: (3,) m/s² in the world, on the tree and the rod; None: the model's.
        actuators: the rod's :class:`~locodyn.cosserat.actuation.Tendon` objects (their
            tensions are given per state to :meth:`residual`).
        tip_force: (3,) a dead force on the tip section's centre, world frame (N); 0 default.
        tip_torque: (3,) a dead couple on the tip section, world frame (N m); 0 default.
        tip_wrench: (6,) a follower wrench (F, τ) in the tip section frame (N, N m); 0 default.
        ground: an :class:`~locodyn.cosserat.contact.AnisotropicGround` under the rod, or
            None.
        drag: a :class:`locodyn.forces.ResistiveForceTheory`, a quadratic drag or a tuple of
            one of each, or None.
        added_mass: a (6, 6) or callable added mass per unit length, or None.
        buoyancy: the fluid's density ρ_f (kg/m³) for Archimedes' force, or None.
        lighthill: ρ_f or a :class:`~locodyn.cosserat.loads.LighthillTail` for Lighthill's
            tail force, or None. These five are the environment's loads on the rod, with the
            meaning, checks and messages of
            :func:`~locodyn.cosserat.dynamics.simulate_soft`'s keywords of the same names.
            They act on the rod only — the free rod's kernels compute them from its sections'
            world poses and twists, the clamp's motion included — never on the tree's bodies
            (no rigid body here has an environment: that is :func:`locodyn.simulate`'s force
            models).

    Attributes:
        nq, nv: the tree's sizes; n the rod's; the coupled velocity has nv + n entries (v_t, q̇).
        body: the body's index; R_bc, p_bc the placement; grid the rod's GVSGrid (free head,
            its weight inertia net of the buoyancy).
        tendons: the tendons; tip_world (6,) the dead tip load (F, τ) (world frame); tip_wrench
            (6,) the follower wrench (tip frame).
        drag, buoyancy, lighthill, added_mass, ground: the checked loads (None where absent);
            inertia (S+1, 6, 6) the equations' weighted inertia w_k (𝓜 + 𝓐)(X_k).
    """

    def __init__(self, model, rod, body, placement=None, *, intervals=8, tip_body=None,
                 gravity=None, actuators=(), tip_force=None, tip_torque=None, tip_wrench=None,
                 ground=None, drag=None, added_mass=None, buoyancy=None, lighthill=None,
                 _where="AttachedRod"):
        if not isinstance(model, Model):
            raise ValueError(f"AttachedRod: model must be a locodyn.Model, found {model!r}")
        # the tree's kernels here take constant motion subspaces only (no Cosserat segments)
        require_constant_subspace(model, _where)
        if not isinstance(rod, Rod):
            raise ValueError(f"AttachedRod: rod must be a locodyn.cosserat.Rod, found {rod!r}")
        if not isinstance(body, str):
            raise ValueError(f"AttachedRod: body must be the name of a body of model "
                             f"{model.name!r} (one of {list(model.body_names)}), found {body!r}")
        # locodyn.UnknownNameError listing the bodies
        self.body = model.body_index(body)
        self.body_name = body
        self.R_bc, self.p_bc = _placement(placement)
        if tip_body is not None and not isinstance(tip_body, TipBody):
            raise ValueError(f"AttachedRod: tip_body must be a TipBody or None, found "
                             f"{tip_body!r}")
        self.model, self.rod = model, rod
        # the loads, checked as simulate_soft checks them (its messages, headed by the caller:
        # this class or simulate_attached)
        where = _where
        self.drag = check_drag(drag, where)
        self.buoyancy = fluid_density(where, "buoyancy", buoyancy)
        self.lighthill = check_lighthill(lighthill, where)
        self.ground = ground
        self.grid = GVSGrid(rod, intervals, tip_body, base="free", buoyancy=self.buoyancy)
        # the equations' inertia w_k (𝓜 + 𝓐)(X_k); the rigid grid.Mw (net Mg) keeps the weight
        self.added_mass = added_mass
        self.inertia = self.grid.Mw if added_mass is None else (
            self.grid.Mw + self.grid.w[:, None, None]
            * added_mass_density(added_mass, self.grid.X, f"{where}: added_mass"))
        self.gravity = self.grid.vector("AttachedRod: gravity (m/s²)",
                                        model.gravity if gravity is None else gravity)
        self.nq, self.nv, self.n = model.nq, model.nv, rod.basis.size
        # the free rod's mass (rigid, with the tip body; net of the displaced fluid with
        # buoyancy): its weight's potential in the world
        self.rod_mass = float(self.grid.Mg[:, 0, 0].sum())
        params, line, radius = ground_arrays(self.grid, ground, self.drag)
        self._ground = (params, self.grid.w.copy(), line, radius,
                        quadratic_arrays(self.grid, self.drag))
        # the ground's part alone (the RFT drag's switch off): its power apart from the drag's
        self._ground_only = params.copy()
        self._ground_only[P_RFT] = 0.0
        self.ground_on = params[P_ON] != 0.0
        self._Q = np.empty(6 + rod.basis.size)
        self._tail = tail_array(self.grid, self.lighthill)
        self._J = np.zeros((6, self.nv))
        self._tau = np.empty(self.nv)
        self._f_act = np.zeros(6 + self.n)
        self._J_act = np.zeros((6 + self.n, 6 + self.n))
        self._zero6 = np.zeros(6)
        self.tendons = check_tendons(actuators)
        # the dead tip load (F, τ) (world) and the follower wrench (tip frame)
        self.tip_world = np.concatenate([
            self.grid.vector("AttachedRod: tip_force (N)", tip_force),
            self.grid.vector("AttachedRod: tip_torque (N m)", tip_torque)])
        self.tip_wrench = self.grid.vector("AttachedRod: tip_wrench (N, N m)", tip_wrench, 6)
        self._offsets = tendon_arrays(self.tendons)

    # --- one state ------------------------------------------------------------------------

    def residual(self, q, v, rod_q, rod_qdot, acc, tau, tensions=None, internal=None):
        """r (nv + n,) of the coupled equations (module docstring) at one state, with its
        scale (the sum of the norms of the terms that cancel in r, N and N m) and the state's
        clamp pose, twist and free-rod terms.

        Args:
            q: the tree's configuration (nq,).
            v: the tree's velocity (nv,).
            rod_q: the rod's GVS coordinates (n,).
            rod_qdot: their rates (n,).
            acc: (nv + n,) the accelerations (v̇_t, q̈).
            tau: (nv,) the tree's joint torques (N, N m; a free base's first 6: the base wrench).
            tensions: (m,) the tendons' tensions (N; None: zeros).
            internal: (6 + n,) the muscles' generalised force ∫ Φᵀ Λ_a dX (free-head layout)
                or None.

        Returns:
            (r, scale, state): state a dict with R_c, p_c (the clamp pose in the world),
            eta0, eta0dot (its twist and rate, clamp frame), V_rod (the rod's weight potential
            in the world, J), M_f (6 + n, 6 + n) the free rod's mass matrix at the state
            (a view of the grid's work array), the nodes' poses R, p relative to the clamp and
            J_c (6, nv) the clamp's Jacobian (a work array: the next evaluation overwrites it).
        """
        ints, reals = self.model.kernel_tree
        nv = self.nv
        R_c, p_c, eta0, bias, _, _, _ = clamp_kinematics(ints, reals, q, v, self.body, self.R_bc,
                                                         self.p_bc, self._J)
        J = self._J
        # η̇₀ = J_c v̇_t + J̇_c v_t
        eta0dot = J @ acc[:nv] + bias
        g = self.grid
        q_f = np.concatenate([self._zero6, rod_q])
        v_f = np.concatenate([eta0, rod_qdot])
        a_f = np.concatenate([eta0dot, acc[nv:]])
        T = np.zeros(len(self.tendons)) if tensions is None else tensions
        A_m = np.zeros(6 + self.n) if internal is None else internal
        # r_f = M_f v̇_f + b_f + K q + D q̇ + A + A_m − Q_f − Q_env (free head; gravity and the
        # dead tip load turned into the clamp frame, R_cᵀ g, R_cᵀ (F, τ); Q_env the ground, drag
        # and tail forces at the sections' world poses R_c R_k, p_c + R_c p_k; M_f with 𝓐)
        r_f, scale, V = _residual(R_c, p_c, q_f, v_f, a_f, T, A_m, g.h, g.Phi_m, g.xi0_m,
                                  self.inertia, g.Mg, g.K, g.D, self.gravity, self.tip_world,
                                  self.tip_wrench, g.xi0_q, g.Phi_q, g.PwT_q, self._offsets,
                                  self._ground, g.work(), self._f_act, self._J_act, self._tail)
        # τ_id = M_t v̇_t + h_t (RNEA, the tree's gravity)
        rnea_kernel(ints, reals, self.gravity, q, v, acc[:nv], EMPTY_FEXT, self._tau,
                    self.model.kernel_added)
        r = np.empty(nv + self.n)
        # tree rows: M_t v̇_t + h_t − τ + J_cᵀ r_f,0 ;  rod rows: r_f,q
        r[:nv] = self._tau - tau + J.T @ r_f[:6]
        r[nv:] = r_f[6:]
        scale += np.sqrt(self._tau @ self._tau) + np.sqrt(tau @ tau)
        work = g.work()
        state = {"R_c": R_c, "p_c": p_c, "eta0": eta0, "eta0dot": eta0dot, "J_c": J,
                 "V_rod": V - self.rod_mass * (self.gravity @ p_c), "M_f": work[5],
                 "R": work[0], "p": work[1]}
        return r, scale, state

    def load_powers(self, state, rod_qdot):
        """(P_drag, P_ground, P_tail) (W) of the rod's environment at the state whose residual
        evaluation ``state`` was the last one made (the grid's work arrays hold it): the drag's
        ∫ F·v dX (RFT and quadratic, :func:`~locodyn.cosserat.contact.drag_power`,
        :func:`~locodyn.cosserat.contact.quadratic_power`), the ground's Q_g·v_f (contact,
        friction and velocity damping, Q_g of :func:`~locodyn.cosserat.contact.ground_wrench`,
        v_f = (η₀, q̇)) and Lighthill's F·V (:func:`~locodyn.cosserat.tail.tail_power`); zeros
        for absent loads."""
        params, w, line, radius, quad = self._ground
        R, p, J, eta = self.grid.work()[:4]
        # P_drag = −Σ w_k (c_t V_x² + c_n |V_⊥|²) − Σ w_k (c_x |V_x|³ + (c_y V_y² + c_z V_z²) u_n)
        P_drag = drag_power(eta, w, params) + quadratic_power(eta, w, quad)
        P_ground = 0.0
        if self.ground_on:
            # P_g = Q_g · v_f = Σ w_k f̄_k · η_k (the ground alone, the RFT drag's switch off)
            ground_wrench(state["R_c"], state["p_c"], R, p, J, eta, w, line, radius,
                          self._ground_only, self._Q)
            P_ground = float(self._Q[:6] @ state["eta0"] + self._Q[6:] @ rod_qdot)
        return P_drag, P_ground, tail_power(eta, self._tail)

    def ground_slopes(self, state):
        """(G_v, G_x) ((6 + n, 6 + n) each) of the ground at the state whose residual
        evaluation ``state`` was the last one made: the slopes of its generalised force on the
        free rod in the velocities v_f and in the sections' positions
        (:func:`~locodyn.cosserat.contact.ground_tangent`, the RFT drag's block in G_v), for
        the analytic part of the Newton matrix; zeros without a ground."""
        params, w, line, radius, _ = self._ground
        nf = 6 + self.n
        Gv, Gx = np.zeros((nf, nf)), np.zeros((nf, nf))
        if self.ground_on:
            R, p, J, eta = self.grid.work()[:4]
            ground_tangent(state["R_c"], state["p_c"], R, p, J, eta, w, line, radius, params,
                           Gv, Gx)
        return Gv, Gx

    def mass_matrix(self, q, rod_q):
        """M (nv + n, nv + n) of the coupled system at (q, rod_q): [[M_t + J_cᵀ M₀₀ J_c,
        J_cᵀ M₀q], [M_q0 J_c, M_qq]] (kg, kg m, kg m²; M_t by the CRBA, M_f by the GVS
        kernels)."""
        q, _, rod_q, _ = self.check_state(q, None, rod_q, None)
        nv = self.nv
        zeros = np.zeros(nv + self.n)
        _, _, state = self.residual(q, np.zeros(nv), rod_q, np.zeros(self.n), zeros,
                                    np.zeros(nv))
        M_f = state["M_f"].copy()
        ints, reals = self.model.kernel_tree
        M_t = np.empty((nv, nv))
        crba_kernel(ints, reals, q, M_t, self.model.kernel_added)
        # T = blockdiag(J_c, I):  M = M_t ⊕ 0 + Tᵀ M_f T
        T = np.zeros((6 + self.n, nv + self.n))
        T[:6, :nv] = self._J
        T[6:, nv:] = np.eye(self.n)
        M = T.T @ M_f @ T
        M[:nv, :nv] += M_t
        return M

    def bias(self, q, v, rod_q, rod_qdot):
        """h (nv + n,) with M (v̇_t, q̈) + h = (τ, 0): Coriolis, centrifugal, gravity (tree and
        rod, net of a buoyancy), the rod's K q + D q̇ and its environment's loads (N, N m) — the
        residual at zero acceleration and torque."""
        q, v, rod_q, rod_qdot = self.check_state(q, v, rod_q, rod_qdot)
        r, _, _ = self.residual(q, v, rod_q, rod_qdot, np.zeros(self.nv + self.n),
                                np.zeros(self.nv))
        return r

    def check_state(self, q, v, rod_q, rod_qdot, names=("q", "v", "rod_q", "rod_qdot")):
        """(q (nq,), v (nv,), rod_q (n,), rod_qdot (n,)) as float arrays (zeros for None, the
        model's neutral q), or a ValueError naming the argument (``names``)."""
        m = self.model
        tree = f"the model {m.name!r}"
        q = m.neutral() if q is None else _vector(names[0], q, m.nq, f"q of {tree}")
        v = _vector(names[1], v, m.nv, f"v of {tree}")
        rod_q = _vector(names[2], rod_q, self.n, "the rod's strain modes")
        rod_qdot = _vector(names[3], rod_qdot, self.n, "the rod's strain modes")
        return q, v, rod_q, rod_qdot


def _vector(label, value, size, what):
    """A finite (size,) float array (zeros for None), or a ValueError naming ``label``."""
    if value is None:
        return np.zeros(size)
    try:
        out = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{label} must be {size} finite numbers (the size of {what}), found "
                         f"{value!r}") from None
    if out.shape != (size,) or not np.all(np.isfinite(out)):
        raise ValueError(f"{label} must be {size} finite numbers (the size of {what}), found "
                         f"shape {out.shape}")
    return out


def _placement(placement):
    """(R (3, 3), p (3,)) of a placement, or a ValueError saying what was found."""
    if placement is None:
        return np.eye(3), np.zeros(3)
    try:
        R, p = (np.array(x, dtype=np.float64) for x in placement)
    except (TypeError, ValueError):
        raise ValueError(f"placement must be (R (3, 3) a rotation, p (3,) m) of the clamp in "
                         f"the body's frame, found {placement!r}") from None
    if R.shape != (3, 3) or p.shape != (3,) or not (np.all(np.isfinite(R))
                                                    and np.all(np.isfinite(p))):
        raise ValueError(f"placement must be (R (3, 3) a rotation, p (3,) m) of the clamp in the "
                         f"body's frame, found shapes {R.shape} and {p.shape}")
    error = np.abs(R.T @ R - np.eye(3)).max()
    if error > ROTATION_TOL or np.linalg.det(R) < 0.0:
        raise ValueError(f"placement: R must be a rotation (RᵀR = I to {ROTATION_TOL:g}, det R = "
                         f"+1), found max |RᵀR − I| = {error:.3g}, det R = "
                         f"{np.linalg.det(R):.6g}")
    return np.ascontiguousarray(R), np.ascontiguousarray(p)


__all__ = ["ROTATION_TOL", "AttachedRod", "clamp_kinematics"]
