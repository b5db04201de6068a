"""The Cosserat locomotor examples (earthworm, inchworm, continuum snake, slender eel) run with
small settings, and their outputs hold against analytic or independent results.

Oracles: the earthworm's displacement per cycle, ελ sinc(πh/λ) for the anchorage at the node
nearest the stretch minimum (→ ελ, the continuous law); the inchworm's step L (1 − J₀(a)) of the
arch's chord (scipy's Bessel J₀); the continuum snake's speed against the quasi-static resistive
force theory solution computed here independently (scipy quadrature of the closed-form planar
shape, a 3×3 force–moment balance per instant, scipy's adaptive ODE solver for the head); the
eel's head motion against chains of rigid links in the same reactive fluid (locodyn.simulate
with per-link strip added mass and locodyn.forces.LighthillTail) as the link count grows, and
its similarity law (quadratic forces and inertia: the speed scales with the frequency).
"""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import special
from scipy.integrate import cumulative_simpson, solve_ivp

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"

#: earthworm: displacement per cycle against ελ sinc(πh/λ) (N = 32 nodes on the body): the
#: anchored node is exact, the rest is the RKMK4 error of a(X_a) and the RK4 step; observed
#: 8.8e-6 relative (the continuous-law gap is −6.40e-3 against (πh/λ)²/6 = 6.43e-3)
EARTHWORM_TOL = 2e-5
#: inchworm: the step against L (1 − J₀(a)), N = 32: the RKMK4 error of the arch's chord,
#: observed 8.2e-6 relative (5.1e-7 at N = 64: ∝ h⁴)
INCHWORM_TOL = 5e-5
#: the snake's speed against the quasi-static RFT limit: 2.1e-4 from the spatial error
#: (N = 24; 1.5e-4 at N = 32, 3.1e-3 at N = 12) plus the inertia, ∝ ρ² (7.6e-5 at ρ = 400,
#: 3.3e-4 at 800, 1e-6 at 100 kg/m³); observed 2.9e-4 relative
SNAKE_TOL = 1e-3
#: the eel at twice the frequency and half the step is the same discrete motion, twice as fast:
#: observed exactly 0 (scaling by 2 is exact in binary floating point)
SIMILARITY_TOL = 1e-9
#: the eel in a reactive fluid (added mass + Lighthill) against chains of n rigid links through
#: locodyn.simulate with the same added mass per link and locodyn.forces.LighthillTail: head
#: position after 2 s, observed 3.2e-3, 7.3e-4, 1.4e-4 m for n = 8, 16, 32 (orders 2.1, 2.4)
EEL_CHAIN_ORDER_MIN = 1.8
#: … and the 32-link chain within this fraction of the displacement (observed 1.3e-3)
EEL_CHAIN_32 = 5e-3
#: geometric identities that are exact up to round-off
EXACT_TOL = 1e-12


def _load(name):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_earthworm_displacement_per_cycle():
    worm = _load("earthworm")
    strain, waves, length, N = 0.2, 2, 0.1, 32
    out = worm.main(strain=strain, cycles=1, intervals=N, substeps=2)
    lam, h = length / waves, length / N
    x = math.pi * h / lam
    nodal = strain * lam * math.sin(x) / x
    assert out["step_per_cycle"] > 0.0
    assert abs(out["step_per_cycle"] - nodal) <= EARTHWORM_TOL * nodal
    # the continuous law ελ, within the node-anchorage bias 1 − sinc ≈ (πh/λ)²/6
    assert abs(out["step_per_cycle"] - strain * lam) <= 1.1 * (x * x / 6) * strain * lam
    # a straight worm: no lateral motion; the anchor carries exactly its weight
    assert out["lateral_drift"] <= EXACT_TOL
    assert out["contact_vertical"] <= EXACT_TOL


def test_inchworm_step_is_the_arch_chord_deficit():
    inch = _load("inchworm")
    length, arch = 0.04, 1.2
    out = inch.main(length=length, arch=arch, cycles=1, intervals=32)
    expected = length * (1.0 - special.j0(arch))
    assert abs(out["predicted"] - expected) <= EXACT_TOL * length
    assert abs(out["step_per_cycle"] - expected) <= INCHWORM_TOL * expected
    # level ends: the head never lifts, the tail comes back unrotated; the arch does rise
    assert out["lift"] <= EXACT_TOL * length
    assert out["tip_rotation"] <= 1e-12
    assert out["arch_height"] > 0.2 * length


def _rft_quasi_static_speed(L, A, lam, f, c_t, c_n, n=801):
    """|mean velocity| over one period of an inertialess planar snake of curvature
    A sin(kX − ωt) under RFT, its head twist making the ground's force and moment vanish."""
    k, w = 2 * math.pi / lam, 2 * math.pi * f
    X = np.linspace(0.0, L, n)
    hq = L / (n - 1)
    wq = np.zeros(n)
    wq[0:-1:2] += hq / 3
    wq[1::2] += 4 * hq / 3
    wq[2::2] += hq / 3

    def cum(y):
        return cumulative_simpson(y, x=X, initial=0.0)

    def head_twist(t):
        # θ = ∫₀^X K = (A/k)(cos(−ωt) − cos(kX − ωt)), θ̇ its time derivative
        th = (A / k) * (np.cos(-w * t) - np.cos(k * X - w * t))
        thd = (A / k) * w * (np.sin(-w * t) - np.sin(k * X - w * t))
        tx, ty = np.cos(th), np.sin(th)
        rx, ry = cum(tx), cum(ty)
        vx, vy = cum(-thd * ty), cum(thd * tx)

        def force(vX, vY):
            vt = vX * tx + vY * ty
            fx = -c_t * vt * tx - c_n * (vX - vt * tx)
            fy = -c_t * vt * ty - c_n * (vY - vt * ty)
            return np.array([wq @ fx, wq @ fy, wq @ (rx * fy - ry * fx)])

        # F(V₀ + Ω₀ × r + ṙ) = 0, linear in (V₀x, V₀y, Ω₀)
        M = np.array([force(np.ones(n), np.zeros(n)), force(np.zeros(n), np.ones(n)),
                      force(-ry, rx)]).T
        return np.linalg.solve(M, -force(vx, vy)), rx, ry

    def rhs(t, y):
        (vx, vy, om), _, _ = head_twist(t)
        c, s = math.cos(y[2]), math.sin(y[2])
        return [c * vx - s * vy, s * vx + c * vy, om]

    T = 1.0 / f
    sol = solve_ivp(rhs, (0.0, T), [0.0, 0.0, 0.0], rtol=1e-10, atol=1e-12)

    def centroid(t, y):
        _, rx, ry = head_twist(t)
        cx, cy = (wq @ rx) / L, (wq @ ry) / L
        c, s = math.cos(y[2]), math.sin(y[2])
        return np.array([y[0] + c * cx - s * cy, y[1] + s * cx + c * cy])

    return np.linalg.norm(centroid(T, sol.y[:, -1]) - centroid(0.0, sol.y[:, 0])) / T


def test_continuum_snake_matches_quasi_static_rft():
    snake = _load("continuum_snake")
    kw = dict(length=0.5, amplitude=12.0, wavelength=0.5, frequency=1.0, c_t=5.0, c_n=50.0)
    rod, gait, tr = snake.crawl(cycles=1, **kw)
    U = snake.mean_velocity(tr, 1.0)
    expected = _rft_quasi_static_speed(kw["length"], kw["amplitude"], kw["wavelength"],
                                       kw["frequency"], kw["c_t"], kw["c_n"])
    assert abs(np.linalg.norm(U) - expected) <= SNAKE_TOL * expected
    # head-first: the centroid moves towards the head, against the wave
    axis = tr.p[-1, 0, :2] - tr.p[-1, -1, :2]
    assert U @ axis > 0.0
    assert np.max(np.abs(tr.p[:, :, 2])) == 0.0


def test_continuum_snake_crawls_on_coulomb_ground():
    snake = _load("continuum_snake")
    out = snake.main(ground="coulomb", density=1000.0, dt=4e-3, intervals=12, cycles=1)
    # head-first progression (Hu et al.'s snakes: ~0.1–0.3 body lengths per second)
    assert out["forward_speed"] > 0.05 * 0.5
    # the snake stays on the ground at its equilibrium penetration: the ground carries it
    assert out["height_range"] <= 1e-6


def test_slender_eel_swims_forward_by_its_tail_force():
    eel = _load("slender_eel")
    out = eel.main(cycles=1)
    slow = eel.main(cycles=1, lighthill=False)
    assert out["forward_speed"] > 0.1 * 0.5  # over 0.1 body length per second
    # Lighthill's tail force is the thrust: without it the drag asymmetry alone is slower
    assert out["forward_speed"] > 1.5 * slow["forward_speed"]
    # similarity: all forces quadratic in the velocities, so twice the frequency at half the
    # step is the same motion twice as fast
    fast = eel.main(cycles=1, frequency=2.0, dt=0.005)
    np.testing.assert_allclose(fast["velocity"], 2.0 * out["velocity"],
                               rtol=SIMILARITY_TOL, atol=SIMILARITY_TOL * np.abs(out["velocity"]).max())


def _eel_chain(n, length, a, b, density, water):
    """n rigid elliptic links (pitch ℓ = L/n) hinged about z at X_j = j ℓ, link 0 hinged at the
    massless head frame (the discrete-limit construction of test_cosserat_imposed), each link with
    the strip added mass of its section integrated over [0, ℓ], a tail frame at the tip."""
    import locodyn as ld

    ell = length / n
    A, Iy, Iz = math.pi * a * b, math.pi * a * b**3 / 4, math.pi * a**3 * b / 4
    m = density * A * ell
    Ic = np.diag([density * (Iy + Iz) * ell, density * Iy * ell + m * ell**2 / 12,
                  density * Iz * ell + m * ell**2 / 12])
    bld = ld.ModelBuilder(f"eel{n}", base="free", gravity=(0.0, 0.0, 0.0))
    bld.add_base("head", mass=0.0)
    parent, xyz = "head", (0.0, 0.0, 0.0)
    for j in range(n):
        bld.add_body(f"link{j}", parent=parent, joint="revolute", axis=(0, 0, 1), xyz=xyz,
                     mass=m, com=(ell / 2, 0, 0), inertia=Ic)
        parent, xyz = f"link{j}", (ell, 0.0, 0.0)
    # the discrete Lighthill tail frame points forward: −x, n₁ = −y, n₂ = z
    bld.add_frame("tail", body=f"link{n - 1}", xyz=(ell, 0, 0), rotation=np.diag([-1.0, -1.0, 1.0]))
    model = bld.build()
    # ½ ∫₀^ℓ (m_y (V_y + Ω_z x)² + m_z (V_z − Ω_y x)² + m_roll Ω_x²) dx
    my, mz = water * math.pi * b * b, water * math.pi * a * a
    mroll = water * math.pi * (a * a - b * b) ** 2 / 8
    Aa = np.zeros((6, 6))
    Aa[1, 1], Aa[1, 5], Aa[5, 5] = my * ell, my * ell**2 / 2, my * ell**3 / 3
    Aa[2, 2], Aa[2, 4], Aa[4, 4] = mz * ell, -mz * ell**2 / 2, mz * ell**3 / 3
    Aa[5, 1], Aa[4, 2], Aa[3, 3] = Aa[1, 5], Aa[2, 4], mroll * ell
    return model.with_added_inertia({f"link{j}": Aa for j in range(n)})


def test_slender_eel_matches_rigid_link_chains_in_a_reactive_fluid():
    import warnings

    import locodyn as ld
    from locodyn.forces import LighthillTail

    eel = _load("slender_eel")
    length, a, b, water = 0.5, 0.01, 0.025, eel.WATER
    rod, tr = eel.swim(length=length, a=a, b=b, cycles=1, dt=0.01, intervals=32, drag=None)
    law = eel.gait(length)
    gx, gw = np.polynomial.legendre.leggauss(8)
    errors = []
    for n in (8, 16, 32):
        model = _eel_chain(n, length, a, b, rod.density, water)
        ell = length / n
        # joint j lumps the curvature of [X_j − ℓ/2, X_j + ℓ/2] ∩ [0, L] (Gauss, 8 points)
        Xj = ell * np.arange(n)
        lo, hi = np.maximum(Xj - ell / 2, 0.0), Xj + ell / 2
        Xq = 0.5 * (lo + hi)[:, None] + 0.5 * (hi - lo)[:, None] * gx[None, :]
        wq = 0.5 * (hi - lo)[:, None] * gw[None, :]

        def joints(t, Xq=Xq, wq=wq):
            parts = law.evaluate(Xq.ravel(), t)
            return tuple((x[:, 5].reshape(Xq.shape) * wq).sum(axis=1) for x in parts)

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the massless head frame
            chain = ld.simulate(model, model.neutral(), np.zeros(model.nv), duration=tr.t[-1],
                                dt=0.01, gait=ld.gaits.from_callable(joints, n),
                                forces=[LighthillTail(water, semi_axes=(a, b))])
        errors.append(np.max(np.abs(chain.q[-1, :3] - tr.head_p[-1])))
    order = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(order >= EEL_CHAIN_ORDER_MIN), (errors, order)
    assert errors[-1] <= EEL_CHAIN_32 * np.linalg.norm(tr.head_p[-1] - tr.head_p[0])
