"""State-dependent distributed wrenches along a free GVS rod: ground contact with anisotropic
friction (PyElastica's ``AnisotropicFrictionalPlane`` law, named
``RodPlaneContactWithAnisotropicFriction`` in the installed PyElastica), a linear velocity
damping (PyElastica's ``ExponentialDamper``, now ``AnalyticalLinearDamper(damping_constant=…)``)
and the viscous drag of resistive force theory (also on a clamped rod: its block alone, the
ground off), each as a force density.

Each section X_k of the kinematic grid (:class:`~locodyn.cosserat.grid.GVSGrid`, quadrature
weight w_k, line density ρA(X_k)) at world pose (R, x) with world velocity v = R V and angular
velocity ω = R Ω (η = (V, Ω), section frame) receives the world force density F(X_k) (N/m),
and the generalised force is the quadrature of the virtual power,

    Q_ext = Σ_k w_k J_kᵀ f̄_k,   f̄_k = (Rᵀ F_k, 0) + f̄_damp,k     (section frame, N/m, N m/m)

(the same rule as the mass quadrature, exact for the discrete kinematics).

Ground (the plane z = 0, normal n = e_z, contact radius r): the penetration δ = r − x_z; where
δ > 0 the normal force density is N = max(0, k δ − c v_z) along +e_z (a penalty spring-damper,
k in N/m², c in N s/m²). Friction acts in the plane, PyElastica's anisotropic kinetic law: with
a = the tangent R e_x projected on the plane and normalised, the lateral direction b = a × n, the
slip components v_a = v·a, v_b = v·b and the unit slip direction u,

    F_a = −μ_a N (u·a) a,   μ_a = ½(μ_f + μ_b) + ½(μ_f − μ_b) tanh(v_a/v_tol)
    F_b = −μ_l N (u·b) b,   u = (v_a a + v_b b)/√(v_a² + v_b² + v_tol²)

"forward" is the +X tangent (the direction from X = 0 to X = L). Differences from PyElastica
(stated, deliberate):

* the regularisation near zero slip: PyElastica's u is the exact unit vector w/|w|, μ_a jumps
  from μ_b to μ_f at v_a = 0 and its "slip function" switches kinetic friction off below v_tol
  (with a linear ramp up to 2 v_tol, static friction taking over); here u and μ_a are smoothed
  over v_tol (a smooth law: Newton on the implicit step converges, where the kinks and the dead
  zone stall it at steps far above the explicit one). Both are the anisotropic Coulomb kinetic
  law for |v| ≫ v_tol (relative difference (v_tol/|v|)²/2 + 2 e^(−2|v_a|/v_tol)); the snake's
  mean speed changes by < 0.1 % from v_tol = 1e-3 to 1e-4 m/s (benchmarks/cosserat.py);
* the friction acts at the centreline, not at the contact point r below it (no rolling torque;
  the rolling slip ω × (−r n), zero for rotations about the vertical, is left out);
* static friction is not modelled (PyElastica's snake case sets its coefficients to 0);
* N is the penalty force instead of PyElastica's cancellation of the total normal force (the
  same at rest, N = ρ A g).

Damping: f̄_damp = −ν ρA (V, Ω) (N/m, N m/m, ν in 1/s) — PyElastica's ExponentialDamper
multiplies every node velocity by exp(−ν Δt) (a force −ν m v) and every element's angular
velocity by exp(−ν Δt m_e/J_e) (a torque −ν m_e Ω): per unit length −ν ρA (v, Ω) (the
rotational part is PyElastica's law as it stands, the coefficient ν ρA in N s per unit length).

Viscous drag (resistive force theory, Gray & Hancock 1955; the user's spec is
:class:`locodyn.forces.ResistiveForceTheory`, its c_t, c_n in N s/m²): a fluid at rest in the
world acts on every section with

    F = −c_t (v·t) t − c_n (v − (v·t) t)      (world, N/m),   t = R e_x,

t the unit normal of the section (its x axis: the centreline tangent when the shear strains are
zero, else tilted from it by the shear angle). In the section frame t = e_x and Rᵀ v = V, so
Rᵀ F = (−c_t V_x, −c_n V_y, −c_n V_z): no pose enters. It is linear in η, its power
P = ∫ F·v dX = −Σ_k w_k (c_t V_x² + c_n (V_y² + V_z²)) ≤ 0 (:func:`drag_power`). No torque
density (a section's spin is not resisted: local RFT of a thin filament), no added mass, no
hydrodynamic interaction between sections.

Quadratic (Morison) drag, the strip law of :class:`locodyn.cosserat.loads.QuadraticDrag` (the
imposed-strain model's load; :class:`locodyn.forces.QuadraticDrag` gives the same numbers on a
soft rod: its C_n, C_t on the section's own widths): a fluid of density ρ_f at rest acts on
every section, in the section frame (V its velocity, u_n = √(V_y² + V_z²)), with

    f_x = −c_x |V_x| V_x,  f_y = −c_y u_n V_y,  f_z = −c_z u_n V_z      (N/m)
    c_x = ½ ρ_f C_f π (a + b),  c_y = ½ ρ_f C_d 2b,  c_z = ½ ρ_f C_d 2a   (N s²/m³)

(a, b the section's semi-axes along y and z: motion along y faces the width 2b; skin friction on
the perimeter, a circle's 2πr), tabulated per node by :func:`quadratic_arrays`; its generalised
force Σ_k w_k J_kᵀ (f_k, 0) (:func:`quadratic_wrench`) and its power
P = −Σ_k w_k (c_x |V_x|³ + (c_y V_y² + c_z V_z²) u_n) ≤ 0 (:func:`quadratic_power`). No torque
density; it may act with the RFT drag's block, not instead of the ground (``drag=`` takes one
model).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from locodyn.cosserat._checks import finite_number

#: layout of the parameter vector of :func:`ground_wrench` (index names): the ground's switch
#: and law, then the drag's switch and its c_t, c_n (N s/m²)
P_ON, P_K, P_C, P_MUF, P_MUB, P_MUL, P_VTOL, P_NU, P_RFT, P_CT, P_CN = range(11)
PARAMS = 11


class AnisotropicGround:
    """The plane z = 0 under a free soft rod: penalty contact and PyElastica's kinetic friction.

    Args:
        stiffness: k (N/m², > 0): normal force per unit length per metre of penetration.
        damping: c (N s/m², ≥ 0): normal damping per unit length.
        mu_forward: kinetic friction coefficient (≥ 0) for slip along +tangent.
        mu_backward: the same for slip along −tangent.
        mu_lateral: the same for slip across the tangent.
        slip_tol: v_tol (m/s, > 0): the slip speed over which the unit slip direction is
            smoothed (see the module docstring).
        radius: contact radius r (m, > 0); the rod's circular section radius r(X) when None
            (required for a non-circular section).
        velocity_damping: ν (1/s, ≥ 0) of the linear damping −ν ρA (V, Ω) of every section
            (PyElastica's ExponentialDamper); 0 by default.
    """

    def __init__(self, stiffness, damping=0.0, *, mu_forward, mu_backward, mu_lateral,
                 slip_tol=1e-4, radius=None, velocity_damping=0.0):
        def nonneg(label, value):
            x = finite_number(f"AnisotropicGround: {label}", value)
            if x < 0.0:
                raise ValueError(f"AnisotropicGround: {label} must be ≥ 0, found {value!r}")
            return x
        self.stiffness = finite_number("AnisotropicGround: stiffness (N/m²)", stiffness, True)
        self.damping = nonneg("damping (N s/m²)", damping)
        self.mu_forward = nonneg("mu_forward", mu_forward)
        self.mu_backward = nonneg("mu_backward", mu_backward)
        self.mu_lateral = nonneg("mu_lateral", mu_lateral)
        self.slip_tol = finite_number("AnisotropicGround: slip_tol (m/s)", slip_tol, True)
        self.radius = None if radius is None else finite_number("AnisotropicGround: radius (m)",
                                                                 radius, True)
        self.velocity_damping = nonneg("velocity_damping (1/s)", velocity_damping)

    def contact_radius(self, rod, X):
        """r (m) at the arc lengths X (k,): the given radius, or the rod's circular section
        radius there."""
        from locodyn.cosserat.sections import Circular

        X = np.asarray(X, dtype=np.float64)
        if self.radius is not None:
            return np.full(X.shape, self.radius)
        if not isinstance(rod.section, Circular):
            raise ValueError(f"AnisotropicGround: radius (m) is needed for a non-circular section, "
                             f"found radius=None with {rod.section!r}")
        return np.broadcast_to(np.asarray(rod.section._r(X), dtype=np.float64), X.shape).copy()

    def params(self):
        """(PARAMS,) parameter vector of :func:`ground_wrench`."""
        out = np.zeros(PARAMS)
        out[P_ON] = 1.0
        out[P_K], out[P_C] = self.stiffness, self.damping
        out[P_MUF], out[P_MUB], out[P_MUL] = self.mu_forward, self.mu_backward, self.mu_lateral
        out[P_VTOL], out[P_NU] = self.slip_tol, self.velocity_damping
        return out

    def __repr__(self):
        return (f"AnisotropicGround(stiffness={self.stiffness!r}, damping={self.damping!r}, "
                f"mu_forward={self.mu_forward!r}, mu_backward={self.mu_backward!r}, "
                f"mu_lateral={self.mu_lateral!r}, slip_tol={self.slip_tol!r}, "
                f"radius={self.radius!r}, velocity_damping={self.velocity_damping!r})")


@njit(cache=True)
def ground_force(x, Rw, v, radius, params, out):
    """World force density F (3,) (N/m) of the ground on a section at world position x (3,),
    world rotation Rw (3, 3) (its x column the tangent) and world velocity v (3,) (m/s); out
    (3,). Returns N (N/m)."""
    out[:] = 0.0
    delta = radius - x[2]
    if delta <= 0.0:
        return 0.0
    # N = max(0, k δ − c v_z) along +e_z
    N = params[P_K] * delta - params[P_C] * v[2]
    if N <= 0.0:
        return 0.0
    out[2] = N
    # a = tangent projected on the plane, b = a × e_z
    tn = math.sqrt(Rw[0, 0] * Rw[0, 0] + Rw[1, 0] * Rw[1, 0]) + 1e-14
    ax, ay = Rw[0, 0] / tn, Rw[1, 0] / tn
    bx, by = ay, -ax
    va = v[0] * ax + v[1] * ay
    vb = v[0] * bx + v[1] * by
    # u = (v_a a + v_b b)/√(v_a² + v_b² + v_tol²)
    wn = math.sqrt(va * va + vb * vb + params[P_VTOL] * params[P_VTOL])
    # F_a = −μ_a N (u·a) a,  F_b = −μ_l N (u·b) b
    # μ_a = ½(μ_f + μ_b) + ½(μ_f − μ_b) tanh(v_a/v_tol)
    sg = math.tanh(va / params[P_VTOL])
    mu_a = 0.5 * (params[P_MUF] * (1.0 + sg) + params[P_MUB] * (1.0 - sg))
    fa = -mu_a * N * va / wn
    fb = -params[P_MUL] * N * vb / wn
    out[0] = fa * ax + fb * bx
    out[1] = fa * ay + fb * by
    return N


@njit(cache=True)
def section_load(R0, p0, Rk, pk, eta_k, line, radius, params, Rw, x, v, F, f):
    """f (6,) ← f̄ = (Rwᵀ F, 0) − ν ρA η + the RFT drag (section frame, N/m, N m/m): the density
    of the ground, the velocity damping and the viscous drag on one section (the terms of
    :func:`ground_wrench`; 0 where both are off).

    Args:
        R0, p0: (3, 3), (3,) the head's world pose (a clamped rod: I, 0).
        Rk, pk: (3, 3), (3,) the section's pose in the head frame; eta_k (6,) its twist
            (V, Ω), section frame (m/s, rad/s).
        line: ρA (kg/m); radius: r (m); params: (PARAMS,) of :func:`ground_arrays`.
        Rw, x, v, F: (3, 3), (3,), (3,), (3,) work arrays (the world pose, position, velocity
            and ground force density they are left holding when the ground is on).
        f: (6,) out.
    """
    if params[P_ON] != 0.0:
        # world pose Rw = R₀ R_k, x = p₀ + R₀ p_k; world velocity v = Rw V_k
        for i in range(3):
            x[i] = p0[i]
            for j in range(3):
                x[i] += R0[i, j] * pk[j]
                acc = 0.0
                for l in range(3):
                    acc += R0[i, l] * Rk[l, j]
                Rw[i, j] = acc
        for i in range(3):
            v[i] = Rw[i, 0] * eta_k[0] + Rw[i, 1] * eta_k[1] + Rw[i, 2] * eta_k[2]
        ground_force(x, Rw, v, radius, params, F)
        # f̄ = (Rwᵀ F, 0) − ν ρA η
        for i in range(3):
            f[i] = Rw[0, i] * F[0] + Rw[1, i] * F[1] + Rw[2, i] * F[2]
            f[i + 3] = 0.0
        for i in range(6):
            f[i] -= params[P_NU] * line * eta_k[i]
    else:
        f[:] = 0.0
    if params[P_RFT] != 0.0:
        # RFT: Rᵀ F = −c_t (V·e_x) e_x − c_n (V − (V·e_x) e_x), t = e_x in the section frame
        f[0] -= params[P_CT] * eta_k[0]
        f[1] -= params[P_CN] * eta_k[1]
        f[2] -= params[P_CN] * eta_k[2]


@njit(cache=True)
def ground_wrench(R0, p0, R, p, J, eta, w, line_density, radius, params, Q):
    """Q (n,) = Σ_k w_k J_kᵀ f̄_k: the generalised force of the ground, the velocity damping and
    the viscous drag on a free rod (its head at world pose (R0, p0)).

    Args:
        R0, p0: (3, 3), (3,) the head's world pose.
        R, p, J, eta: the filled work arrays of :func:`locodyn.cosserat.gvs.forward` (poses in
            the head frame, body Jacobians (S+1, 6, n), twists (S+1, 6) in the section frames).
        w: (S+1,) quadrature weights (m); line_density: (S+1,) ρA (kg/m); radius: (S+1,) r (m).
        params: (PARAMS,) of :func:`ground_arrays` (:meth:`AnisotropicGround.params` and the
            drag's c_t, c_n).
        Q: (n,) out.
    """
    Q[:] = 0.0
    on = params[P_ON] != 0.0
    rft = params[P_RFT] != 0.0
    if not on and not rft:
        return
    n = Q.shape[0]
    Rw = np.empty((3, 3))
    x = np.empty(3)
    v = np.empty(3)
    F = np.empty(3)
    f = np.empty(6)
    for k in range(R.shape[0]):
        if w[k] == 0.0:
            continue
        # f̄_k of the section (section_load)
        section_load(R0, p0, R[k], p[k], eta[k], line_density[k], radius[k], params, Rw, x, v,
                     F, f)
        # Q += w_k J_kᵀ f̄_k
        for c in range(n):
            acc = 0.0
            for i in range(6):
                acc += J[k, i, c] * f[i]
            Q[c] += w[k] * acc


@njit(cache=True)
def ground_force_tangent(x, Rw, v, radius, params, dF, dFz):
    """dF (3, 3) = ∂F/∂v (N s/m², world) of :func:`ground_force` at a fixed pose (x, Rw): the
    slope of the normal damping and of the smoothed anisotropic friction in the world velocity
    v (3,) (m/s), and dFz (3,) = ∂F/∂x_z (N/m², the penalty's and, through N, the friction's
    slope in the height; F depends on x through x_z only); both zero off the plane or where
    N ≤ 0 (the penalty's kink, N = 0, counts as off)."""
    dF[:, :] = 0.0
    dFz[:] = 0.0
    delta = radius - x[2]
    if delta <= 0.0:
        return
    N = params[P_K] * delta - params[P_C] * v[2]
    if N <= 0.0:
        return
    vt = params[P_VTOL]
    # ∂N/∂v = (0, 0, −c)
    dN = -params[P_C]
    dF[2, 2] = dN
    tn = math.sqrt(Rw[0, 0] * Rw[0, 0] + Rw[1, 0] * Rw[1, 0]) + 1e-14
    ax, ay = Rw[0, 0] / tn, Rw[1, 0] / tn
    bx, by = ay, -ax
    va = v[0] * ax + v[1] * ay
    vb = v[0] * bx + v[1] * by
    wn = math.sqrt(va * va + vb * vb + vt * vt)
    sg = math.tanh(va / vt)
    mu_a = 0.5 * (params[P_MUF] * (1.0 + sg) + params[P_MUB] * (1.0 - sg))
    mu_l = params[P_MUL]
    # ∂μ_a/∂v_a = ½(μ_f − μ_b)(1 − tanh²(v_a/v_tol))/v_tol; the slopes of v_·/w from
    # w = √(v_a² + v_b² + v_tol²)
    dmu = 0.5 * (params[P_MUF] - params[P_MUB]) * (1.0 - sg * sg) / vt
    w3 = wn * wn * wn
    # f_a = −μ_a N v_a/w, f_b = −μ_l N v_b/w: their slopes in v_a, v_b and N
    fa_a = -N * (dmu * va / wn + mu_a * (1.0 / wn - va * va / w3))
    fa_b = N * mu_a * va * vb / w3
    fa_N = -mu_a * va / wn
    fb_a = mu_l * N * vb * va / w3
    fb_b = -mu_l * N * (1.0 / wn - vb * vb / w3)
    fb_N = -mu_l * vb / wn
    # ∂v_a/∂v = (a_x, a_y, 0), ∂v_b/∂v = (b_x, b_y, 0), ∂N/∂v = (0, 0, −c)
    da = (fa_a * ax + fa_b * bx, fa_a * ay + fa_b * by, fa_N * dN)
    db = (fb_a * ax + fb_b * bx, fb_a * ay + fb_b * by, fb_N * dN)
    # F_x = f_a a_x + f_b b_x, F_y = f_a a_y + f_b b_y
    for j in range(3):
        dF[0, j] = da[j] * ax + db[j] * bx
        dF[1, j] = da[j] * ay + db[j] * by
    # ∂F/∂x_z = −k ∂F/∂N: (−k (f_a a + f_b b)/N, −k)
    dFz[0] = -params[P_K] * (fa_N * ax + fb_N * bx)
    dFz[1] = -params[P_K] * (fa_N * ay + fb_N * by)
    dFz[2] = -params[P_K]


@njit(cache=True)
def _section_slopes(k, R0, p0, R, p, eta, line_density, radius, params, on, rft, Rw, x, v, dF,
                    dFz, A, Ax):
    """The slopes of section k's line force f̄_k (:func:`ground_tangent`): A (6, 6) = ∂f̄/∂η
    and Ax (3, 3) = Rwᵀ (∂F/∂x) Rw (out; Rw, x, v, dF, dFz work arrays); returns whether Ax
    is nonzero (the ground on and the section on the plane)."""
    A[:, :] = 0.0
    nu = params[P_NU]
    if on:
        # world pose Rw = R₀ R_k, x = p₀ + R₀ p_k; world velocity v = Rw V_k
        for i in range(3):
            x[i] = p0[i]
            for j in range(3):
                x[i] += R0[i, j] * p[k, j]
                acc = 0.0
                for l in range(3):
                    acc += R0[i, l] * R[k, l, j]
                Rw[i, j] = acc
        for i in range(3):
            v[i] = Rw[i, 0] * eta[k, 0] + Rw[i, 1] * eta[k, 1] + Rw[i, 2] * eta[k, 2]
        ground_force_tangent(x, Rw, v, radius[k], params, dF, dFz)
        # ∂f̄/∂V = Rwᵀ (∂F/∂v) Rw;  ∂f̄/∂d = Rwᵀ (∂F/∂x_z) e_zᵀ Rw (d: section-frame shift)
        for i in range(3):
            for j in range(3):
                acc = 0.0
                for a in range(3):
                    for b in range(3):
                        acc += Rw[a, i] * dF[a, b] * Rw[b, j]
                A[i, j] = acc
                acc = 0.0
                for a in range(3):
                    acc += Rw[a, i] * dFz[a]
                Ax[i, j] = acc * Rw[2, j]
        # − ν ρA on (V, Ω)
        for i in range(6):
            A[i, i] -= nu * line_density[k]
    if rft:
        # RFT: diag(−c_t, −c_n, −c_n) on V
        A[0, 0] -= params[P_CT]
        A[1, 1] -= params[P_CN]
        A[2, 2] -= params[P_CN]
    return on and dFz[2] != 0.0


@njit(cache=True)
def ground_tangent(R0, p0, R, p, J, eta, w, line_density, radius, params, G, Gx):
    """G (n, n) = ∂Q/∂v of :func:`ground_wrench` at a fixed configuration (the head pose and
    the strains): the slope of the generalised force in the velocities v = (η₀, q̇) through the
    sections' twists η_k = J_k v,

        G = Σ_k w_k J_kᵀ (∂f̄_k/∂η_k) J_k,   ∂f̄/∂V = Rwᵀ (∂F/∂v) Rw − ν ρA,  ∂f̄/∂Ω = −ν ρA

    (F's slope :func:`ground_force_tangent`; the RFT drag's block diag(−c_t, −c_n, −c_n) on V);
    and Gx (n, n) = Σ_k w_k J_kᵀ [Rwᵀ (∂F/∂x) Rw, 0; 0, 0] J_k, the slope in the sections'
    positions when they move by the linear part of J_k δ (δ a displacement of the coordinates;
    the sections' orientations, J and η held): exact for a translation of the head,
    Gx[:, :3] = ∂Q/∂δ with p₀ ← p₀ + R₀ δ. Arguments as :func:`ground_wrench`; G, Gx (n, n)
    out."""
    G[:, :] = 0.0
    Gx[:, :] = 0.0
    on = params[P_ON] != 0.0
    rft = params[P_RFT] != 0.0
    if not on and not rft:
        return
    n = G.shape[0]
    Rw = np.empty((3, 3))
    x = np.empty(3)
    v = np.empty(3)
    dF = np.zeros((3, 3))
    dFz = np.zeros(3)
    A = np.empty((6, 6))
    Ax = np.zeros((3, 3))
    AJ = np.empty((6, n))
    for k in range(R.shape[0]):
        if w[k] == 0.0:
            continue
        height = _section_slopes(k, R0, p0, R, p, eta, line_density, radius, params, on, rft,
                                 Rw, x, v, dF, dFz, A, Ax)
        # G += w_k J_kᵀ A J_k
        for i in range(6):
            for c in range(n):
                acc = 0.0
                for j in range(6):
                    acc += A[i, j] * J[k, j, c]
                AJ[i, c] = acc
        for r_ in range(n):
            for c in range(n):
                acc = 0.0
                for i in range(6):
                    acc += J[k, i, r_] * AJ[i, c]
                G[r_, c] += w[k] * acc
        if not height:
            continue
        # Gx += w_k J_k,linᵀ Ax J_k,lin
        for i in range(3):
            for c in range(n):
                acc = 0.0
                for j in range(3):
                    acc += Ax[i, j] * J[k, j, c]
                AJ[i, c] = acc
        for r_ in range(n):
            for c in range(n):
                acc = 0.0
                for i in range(3):
                    acc += J[k, i, r_] * AJ[i, c]
                Gx[r_, c] += w[k] * acc


@njit(cache=True)
def ground_newton_matrix(R0, p0, R, p, J, eta, w, line_density, radius, params, M, cv, cx, S):
    """S (n, n) = M − c_v G − c_x Gx (G, Gx of :func:`ground_tangent`) in one pass over the
    sections: S = M − Σ_k w_k J_kᵀ B_k J_k, B_k = c_v ∂f̄_k/∂η_k + c_x [Rwᵀ (∂F/∂x) Rw, 0; 0, 0]
    (the free rod's Newton matrix part, c_v = h γ c, c_x = h² β c); M (n, n) the mass matrix,
    the other arguments as :func:`ground_tangent`; S (n, n) out (S is M where the ground and
    the drag are off)."""
    S[:, :] = M
    on = params[P_ON] != 0.0
    rft = params[P_RFT] != 0.0
    if not on and not rft:
        return
    n = S.shape[0]
    Rw = np.empty((3, 3))
    x = np.empty(3)
    v = np.empty(3)
    dF = np.zeros((3, 3))
    dFz = np.zeros(3)
    A = np.empty((6, 6))
    Ax = np.zeros((3, 3))
    AJ = np.empty((6, n))
    for k in range(R.shape[0]):
        if w[k] == 0.0:
            continue
        height = _section_slopes(k, R0, p0, R, p, eta, line_density, radius, params, on, rft,
                                 Rw, x, v, dF, dFz, A, Ax)
        # B_k = c_v A + c_x [Ax, 0; 0, 0]
        for i in range(6):
            for j in range(6):
                A[i, j] *= cv
        if height:
            for i in range(3):
                for j in range(3):
                    A[i, j] += cx * Ax[i, j]
        # S −= w_k J_kᵀ B_k J_k
        for i in range(6):
            for c in range(n):
                acc = 0.0
                for j in range(6):
                    acc += A[i, j] * J[k, j, c]
                AJ[i, c] = acc
        for r_ in range(n):
            for c in range(n):
                acc = 0.0
                for i in range(6):
                    acc += J[k, i, r_] * AJ[i, c]
                S[r_, c] -= w[k] * acc


@njit(cache=True)
def drag_power(eta, w, params):
    """P = ∫ F·v dX (W, ≤ 0) of the viscous drag at one state: eta (S+1, 6) the sections'
    twists (section frame, the work array of :func:`locodyn.cosserat.gvs.forward`), w (S+1,)
    the quadrature weights (m), params (PARAMS,) of :func:`ground_arrays`; 0 without drag."""
    if params[P_RFT] == 0.0:
        return 0.0
    ct, cn = params[P_CT], params[P_CN]
    P = 0.0
    for k in range(eta.shape[0]):
        # F·v = Rᵀ F · V = −c_t V_x² − c_n (V_y² + V_z²)
        P -= w[k] * (ct * eta[k, 0] * eta[k, 0]
                     + cn * (eta[k, 1] * eta[k, 1] + eta[k, 2] * eta[k, 2]))
    return P


@njit(cache=True)
def quadratic_force(eta_k, quad_k, f):
    """f (3,) ← the quadratic (Morison) drag's force density on one section, (−c_x |V_x| V_x,
    −c_y u_n V_y, −c_z u_n V_z) (N/m, section frame, u_n = √(V_y² + V_z²)); eta_k (6,) its
    twist (section frame), quad_k (3,) its (c_x, c_y, c_z) of :func:`quadratic_arrays`."""
    Vx, Vy, Vz = eta_k[0], eta_k[1], eta_k[2]
    un = math.sqrt(Vy * Vy + Vz * Vz)
    # f = (−c_x |V_x| V_x, −c_y u_n V_y, −c_z u_n V_z)
    f[0] = -quad_k[0] * abs(Vx) * Vx
    f[1] = -quad_k[1] * un * Vy
    f[2] = -quad_k[2] * un * Vz


@njit(cache=True)
def quadratic_wrench(J, eta, w, quad, Q):
    """Q (n,) = Σ_k w_k J_kᵀ (f_k, 0): the generalised force of the quadratic (Morison) drag,
    f_k of :func:`quadratic_force` (N/m, section frame); J (S+1, 6, n), eta (S+1, 6) the work
    arrays of :func:`locodyn.cosserat.gvs.forward`, w (S+1,) the quadrature weights (m), quad
    (S+1, 3) (c_x, c_y, c_z) of :func:`quadratic_arrays` (N s²/m³); Q zero when quad is empty
    (no quadratic drag)."""
    Q[:] = 0.0
    if quad.shape[0] == 0:
        return
    n = Q.shape[0]
    f = np.empty(3)
    for k in range(eta.shape[0]):
        if w[k] == 0.0:
            continue
        quadratic_force(eta[k], quad[k], f)
        # Q += w_k J_kᵀ (f_k, 0)
        for c in range(n):
            Q[c] += w[k] * (J[k, 0, c] * f[0] + J[k, 1, c] * f[1] + J[k, 2, c] * f[2])


@njit(cache=True)
def load_densities(R0, p0, R, p, eta, line_density, radius, params, quad, out):
    """out (S+1, 6) ← the environment's wrench density f̄ at *every* node of the grid (section
    frames, N/m, N m/m), the ends of the intervals (quadrature weight 0) included: the ground,
    the velocity damping and the RFT drag (:func:`section_load`) plus the quadratic drag
    (:func:`quadratic_force`) — the integrand of :func:`ground_wrench` and
    :func:`quadratic_wrench` before the weights, for the internal wrench's quadrature
    (:mod:`~locodyn.cosserat.wrench`). Arguments as :func:`ground_wrench` (R0, p0 the head's
    world pose, R, p, eta in the head and section frames) and quad (S+1, 3) or (0, 3) of
    :func:`quadratic_arrays`."""
    Rw = np.empty((3, 3))
    x = np.empty(3)
    v = np.empty(3)
    F = np.empty(3)
    f = np.empty(6)
    fq = np.empty(3)
    for k in range(R.shape[0]):
        section_load(R0, p0, R[k], p[k], eta[k], line_density[k], radius[k], params, Rw, x, v,
                     F, f)
        if quad.shape[0] > 0:
            # + (f_quadratic, 0)
            quadratic_force(eta[k], quad[k], fq)
            for i in range(3):
                f[i] += fq[i]
        for i in range(6):
            out[k, i] = f[i]


@njit(cache=True)
def quadratic_power(eta, w, quad):
    """P = ∫ f·V dX (W, ≤ 0) of the quadratic drag at one state (eta (S+1, 6) the sections'
    twists, section frame; w (S+1,) the weights, m; quad (S+1, 3) of :func:`quadratic_arrays`);
    0 when quad is empty."""
    if quad.shape[0] == 0:
        return 0.0
    P = 0.0
    for k in range(eta.shape[0]):
        Vx, Vy, Vz = eta[k, 0], eta[k, 1], eta[k, 2]
        un = math.sqrt(Vy * Vy + Vz * Vz)
        # f·V = −c_x |V_x|³ − (c_y V_y² + c_z V_z²) u_n
        P -= w[k] * (quad[k, 0] * abs(Vx) * Vx * Vx
                     + (quad[k, 1] * Vy * Vy + quad[k, 2] * Vz * Vz) * un)
    return P


def _is_quadratic(drag):
    from locodyn.cosserat.loads import QuadraticDrag as StripDrag
    from locodyn.forces.quadratic_drag import QuadraticDrag

    return isinstance(drag, (StripDrag, QuadraticDrag))


def quadratic_arrays(grid, drag):
    """(S+1, 3) (c_x, c_y, c_z) (N s²/m³) of a quadratic drag on the nodes of a
    :class:`~locodyn.cosserat.grid.GVSGrid`: c_x = ½ ρ_f C_f π (a + b), c_y = ½ ρ_f C_d 2b,
    c_z = ½ ρ_f C_d 2a (a, b the semi-axes along y, z: :func:`locodyn.cosserat.loads.semi_axes`);
    a (0, 3) array when ``drag`` is not a quadratic drag and holds none (the kernels then do
    nothing)."""
    from locodyn.cosserat.loads import QuadraticDrag as StripDrag
    from locodyn.cosserat.loads import semi_axes

    drag = _part(drag, _is_quadratic)
    if drag is None:
        return np.zeros((0, 3))
    if isinstance(drag, StripDrag):
        rho, cd, cf = drag.density, drag.c_d, drag.c_f
    else:
        rho, cd, cf = drag.density, drag.normal, drag.tangential
    a, b = semi_axes(grid.rod, grid.X)
    h = 0.5 * rho
    out = np.empty((grid.X.shape[0], 3))
    # c_x = ½ ρ C_f π (a + b), c_y = ½ ρ C_d 2b, c_z = ½ ρ C_d 2a
    out[:, 0] = h * cf * math.pi * (a + b)
    out[:, 1] = h * cd * 2.0 * b
    out[:, 2] = h * cd * 2.0 * a
    return out


def check_drag(drag, where="simulate_soft"):
    """``drag`` itself when it is a :class:`locodyn.forces.ResistiveForceTheory`, a quadratic
    drag (:class:`locodyn.cosserat.QuadraticDrag` or :class:`locodyn.forces.QuadraticDrag`), a
    tuple of one of each (both act: a viscous and a quadratic part of one fluid's drag) or None,
    else a ValueError naming the argument."""
    if isinstance(drag, (tuple, list)):
        rft = [d for d in drag if _is_rft(d)]
        quadratic = [d for d in drag if _is_quadratic(d)]
        if len(drag) == 0 or len(rft) > 1 or len(quadratic) > 1 or len(rft) + len(quadratic) != len(drag):
            raise ValueError(f"{where}: drag must be a locodyn.forces.ResistiveForceTheory(c_t, c_n), a "
                             f"quadratic drag (locodyn.cosserat.QuadraticDrag or locodyn.forces.QuadraticDrag), "
                             f"or a tuple of at most one of each; found the tuple {drag!r}")
        return tuple(drag)
    if drag is not None and not _is_rft(drag) and not _is_quadratic(drag):
        raise ValueError(f"{where}: drag must be a locodyn.forces.ResistiveForceTheory(c_t, c_n) "
                         f"(resistive force theory, N s/m²), a locodyn.cosserat.QuadraticDrag or "
                         f"locodyn.forces.QuadraticDrag (Morison drag), a tuple of one of each, or None, "
                         f"found {drag!r}")
    return drag


def _is_rft(drag):
    from locodyn.forces.resistive import ResistiveForceTheory

    return isinstance(drag, ResistiveForceTheory)


def _part(drag, is_kind):
    """The member of ``drag`` (a model, a tuple of models or None) that ``is_kind``, or None."""
    for d in drag if isinstance(drag, tuple) else (drag,):
        if is_kind(d):
            return d
    return None


def ground_arrays(grid, ground, drag=None):
    """(params (PARAMS,), line density ρA (S+1,) (kg/m), radius (S+1,) (m)) of a
    :class:`AnisotropicGround` and a :class:`locodyn.forces.ResistiveForceTheory` drag (alone or
    in a ``drag`` tuple) on a :class:`~locodyn.cosserat.grid.GVSGrid` (each part of params 0
    where it is None)."""
    k = grid.X.shape[0]
    if ground is None:
        params, line, radius = np.zeros(PARAMS), np.zeros(k), np.zeros(k)
    elif not isinstance(ground, AnisotropicGround):
        raise ValueError(f"ground must be an AnisotropicGround or None, found {ground!r}")
    else:
        line = grid.rod.mass_density(grid.X)[:, 0, 0].copy()
        params, radius = ground.params(), ground.contact_radius(grid.rod, grid.X)
    rft = _part(check_drag(drag, "ground_arrays"), _is_rft)
    if rft is not None:
        params[P_RFT], params[P_CT], params[P_CN] = 1.0, rft.c_t, rft.c_n
    return params, line, radius


def ground_resultant(grid, ground, head_R, head_p, q, qdot, head_twist, drag=None):
    """The world resultant of the ground, damping and drag (RFT or quadratic) force densities,
    ∫ F dX ≈ Σ_k w_k F_k (3,) (N), at one state of a free rod (q, q̇ its strain coordinates,
    head pose and twist): the term of the momentum balance dP/dt = m g + ∫ F dX."""
    from locodyn.cosserat import gvs

    params, line, radius = ground_arrays(grid, ground, drag)
    R, p, J, eta, etadot = grid.work()[:5]
    q_ext = np.r_[np.zeros(6), q]
    v_ext = np.r_[head_twist, qdot]
    gvs.forward(q_ext, v_ext, grid.h, grid.Phi_m, grid.xi0_m, R, p, J, eta, etadot, True)
    out = np.zeros(3)
    F = np.empty(3)
    for k in range(R.shape[0]):
        if grid.w[k] == 0.0:
            continue
        Rw = head_R @ R[k]
        x = head_p + head_R @ p[k]
        v = Rw @ eta[k, :3]
        if params[P_ON] != 0.0:
            ground_force(x, Rw, v, radius[k], params, F)
            out += grid.w[k] * (F - params[P_NU] * line[k] * v)
        if params[P_RFT] != 0.0:
            # F = −c_t (v·t) t − c_n (v − (v·t) t), t = Rw e_x
            t = Rw[:, 0]
            vt = (v @ t) * t
            out += grid.w[k] * (-params[P_CT] * vt - params[P_CN] * (v - vt))
    quad = quadratic_arrays(grid, drag)
    for k in range(quad.shape[0]):
        # the quadratic drag: Rw (−c_x |V_x| V_x, −c_y u_n V_y, −c_z u_n V_z)
        V = eta[k, :3]
        un = math.hypot(V[1], V[2])
        f = -quad[k] * np.array([abs(V[0]), un, un]) * V
        out += grid.w[k] * (head_R @ R[k] @ f)
    return out


__all__ = ["AnisotropicGround", "check_drag", "drag_power", "ground_arrays", "ground_force",
           "ground_force_tangent", "ground_newton_matrix", "ground_resultant", "ground_tangent",
           "ground_wrench", "load_densities", "quadratic_arrays", "quadratic_force",
           "quadratic_power", "quadratic_wrench", "section_load"]
