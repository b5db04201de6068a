"""A snake on the ground tends to the same snake on wheels as its lateral friction grows.

The issue's limit: with a very large lateral friction coefficient and none along the body, each
link's contact point cannot slip sideways, which is the wheeled snake's constraint (Hirose's
ACM; the constraints issue's kinematic solution). The test takes a planar 3-link snake with one
sphere per link (the wheeled snake's axle point), held at a fixed depth in the ground so that
each contact carries the same constant normal force, and the anisotropic Coulomb ground of
:class:`locodyn.forces.Ground` with forward = backward = 0 and lateral = μ_n. Driven by a gait
away from the singular set r₁ = r₂, the base trajectory of the dynamics converges to the forward
locomotion kinematics η = −𝒜(r) ṙ of the same snake with a :class:`locodyn.constraints.Wheel`
at each contact point, at first order in 1/μ_n (the regularised friction is a lateral drag
μ_n N / v_s: the slip it leaves is ∝ 1/μ_n).
"""

from __future__ import annotations

import numpy as np

import locodyn as ld
from locodyn.constraints import Wheel
from locodyn.forces import AnisotropicFriction, Ground

N_LINKS, LENGTH, RADIUS, MASS = 3, 0.2, 0.03, 0.28
WHEEL = 0.1  # the contact point, mid-link
SPHERE, STIFFNESS, DEPTH = 0.02, 1.0e4, 1.0e-3  # N = k δ = 10 N per link
SLIP_VELOCITY = 0.01
DURATION = 2.0
LATERAL = (16.0, 64.0, 256.0)
#: how far the measured convergence order in 1/μ_n may be from 1 (measured 0.98 and 1.01; at
#: μ_n = 4, where slips exceed v_s and the friction saturates, it is 0.83)
ORDER_TOL = 0.1
#: the base pose at μ_n = 256 against the kinematic solution (m, rad); measured 5.9e-4 for a
#: motion of about 0.1 m
LIMIT_TOL = 1e-3


def snake():
    b = ld.ModelBuilder("snake_on_spheres", base="planar")
    rod = dict(mass=MASS, com=(-0.5 * LENGTH, 0.0, 0.0), inertia=np.diag([1e-4, 1e-3, 1e-3]))
    b.add_base("link_0", **rod)
    for k in range(1, N_LINKS):
        b.add_body(f"link_{k}", parent=f"link_{k - 1}", joint_name=f"joint_{k}", axis=(0, 0, 1),
                   xyz=(-LENGTH, 0.0, 0.0), **rod)
    for k in range(N_LINKS):
        b.add_geometry(f"link_{k}", "sphere", radius=SPHERE, xyz=(-WHEEL, 0.0, 0.0))
    return b.build()


def gait():
    # r₁ ∈ [0.1, 0.6], r₂ ∈ [−0.6, −0.1]: never r₁ = r₂; the wave starts from rest (ṙ(0) = 0)
    wave = ld.gaits.sinusoid([0.25, 0.25], [0.5, 0.5], [0.0, np.pi / 2])
    return ld.gaits.sum_of(ld.gaits.constant([0.35, -0.35]), ld.gaits.ramp(wave, 0.5))


def test_large_lateral_friction_tends_to_the_wheeled_snake():
    model, g = snake(), gait()
    wheels = [Wheel(f"link_{k}", (-WHEEL, 0.0, 0.0), (0.0, 1.0, 0.0)) for k in range(N_LINKS)]
    steps = 200
    kin = ld.forward_locomotion_kinematics(model, wheels, g, DURATION, steps=steps)
    q0 = model.neutral()
    q0[3:] = [0.35, -0.35]
    errors = []
    for mu in LATERAL:
        ground = Ground(STIFFNESS, 0.0, AnisotropicFriction(0.0, 0.0, mu), height=-SPHERE + DEPTH,
                        slip_velocity=SLIP_VELOCITY)
        tr = ld.simulate(model, q0, np.zeros(model.nv), duration=DURATION, dt=DURATION / steps, gait=g,
                         forces=[ground], integrator="adaptive", rtol=1e-9, atol=1e-11)
        np.testing.assert_allclose(tr.t, kin.times, rtol=0, atol=1e-12)
        errors.append(np.max(np.abs(tr.q[:, :3] - kin.q[:, :3])))
    moved = np.hypot(*(kin.q[-1, :2] - kin.q[0, :2]))
    assert moved > 0.05, f"the wheeled snake hardly moves ({moved:.3g} m): the case tests nothing"
    orders = np.log(np.array(errors[:-1]) / np.array(errors[1:])) / np.log(4.0)
    assert np.all(np.abs(orders - 1.0) < ORDER_TOL), (errors, orders)
    assert errors[-1] < LIMIT_TOL, errors
