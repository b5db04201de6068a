"""A compiled rollout step allocates nothing, and the scalar group step of the integrators equals
the matrix forms of locodyn.lie (themselves checked against finite differences in test_lie.py).

Allocation is counted by Numba's runtime (NRT) statistics: a rollout of 2N steps must allocate
exactly as many arrays as one of N steps — the setup only.
"""

import numpy as np
import pytest
from numba.core.runtime import _nrt_python, rtsys

import locodyn as ld
from locodyn.forces import Ground, LuGre, ViscousDrag
from locodyn.lie import se2, se3, so3
from locodyn.model.joints import FREE, PLANAR
from locodyn.sim.integrators import base_exp, base_dexp_inverse

#: the scalar forms against the matrix forms of lie/ (rounding of differently ordered sums)
GROUP_STEP_TOL = 1e-13


def allocations(run):
    _nrt_python.memsys_enable_stats()
    try:
        before = rtsys.get_allocation_stats().alloc
        run()
        return rtsys.get_allocation_stats().alloc - before
    finally:
        _nrt_python.memsys_disable_stats()


def snake_case():
    model = ld.load("snake3d", n_links=5)
    gait = ld.gaits.serpenoid(0.1 * np.arange(1, 5), 0.4, 1.0, 0.5)
    return model, model.neutral(), dict(gait=gait, forces=[ViscousDrag(0.1, 0.01)])


def ground_case():
    model = ld.load("snake_ground", n_links=4)
    q0 = model.neutral()
    q0[2] = 0.0099
    gait = ld.gaits.serpenoid(0.05 * np.arange(1, 4), 0.4, 1.0, 0.5)
    return model, q0, dict(gait=gait, forces=[Ground(2000.0, 10.0, 0.3)])


def lugre_case():
    """Ground contact with LuGre friction: the bristle states ride in the integrated state."""
    model, q0, kw = ground_case()
    kw["forces"] = [Ground(2000.0, 10.0, LuGre(0.6, 0.4, 200.0, 2.0))]
    return model, q0, kw


def planar_case():
    b = ld.ModelBuilder("planar3", base="planar", gravity=(0.0, -9.81, 0.0))
    b.add_base("a", mass=1.0, com=(0.2, 0.0, 0.0), inertia=0.01 * np.eye(3))
    b.add_body("b", parent="a", xyz=(0.4, 0.0, 0.0), axis=(0, 0, 1), mass=0.5, inertia=0.01 * np.eye(3))
    model = b.build().with_added_inertia({"b": np.diag([0.1, 0.2, 0.0, 0.0, 0.0, 0.01])})
    return model, model.neutral(), dict(stiffness=1.0, damping=0.1)


def loop_case():
    """A four-bar closed by a Loop: the constraint stage's multipliers at every stage."""
    from locodyn.constraints import builtin_constraints
    from locodyn.model.builtin.constrained import four_bar_configuration

    model = ld.load("four_bar")
    return model, four_bar_configuration(model, 0.4), dict(constraints=builtin_constraints(model),
                                                           tau=np.array([1.0, 0.0, 0.0]), damping=0.1)


@pytest.mark.parametrize("case", [snake_case, ground_case, lugre_case, planar_case, loop_case])
@pytest.mark.parametrize("integrator", ["rk4", "adaptive"])
def test_rollout_steps_allocate_nothing(case, integrator):
    model, q0, kw = case()
    v0 = np.zeros(model.nv)

    def run(duration):
        return lambda: ld.simulate(model, q0, v0, duration=duration, dt=1e-3, integrator=integrator, **kw)

    run(0.01)()  # compile
    short, long = allocations(run(0.05)), allocations(run(0.10))
    assert long == short, f"{(long - short) / 50:g} allocations per step"


def test_scalar_group_step_equals_lie_matrices(rng):
    for scale in (1e-7, 1e-3, 0.3, 2.0, 3.0):
        for _ in range(20):
            theta, eta = scale * rng.normal(size=6), rng.normal(size=6)
            out = np.empty(6)
            base_dexp_inverse(FREE, theta, eta, out)
            ref = se3.dexp_inverse(-theta) @ eta  # grows without bound as |Θ_ω| → 2π: relative
            np.testing.assert_allclose(out, ref, rtol=0, atol=GROUP_STEP_TOL * max(1.0, np.abs(ref).max()))
            q_n = np.concatenate([rng.normal(size=3), so3.matrix_to_quat(so3.exp(rng.normal(size=3)))])
            q = np.empty(7)
            base_exp(FREE, q_n, theta, q)
            R, p = se3.exp(theta)
            R_n = so3.quat_to_matrix(q_n[3:])
            np.testing.assert_allclose(q[:3], q_n[:3] + R_n @ p, rtol=0, atol=GROUP_STEP_TOL * max(1.0, np.abs(q_n).max()))
            np.testing.assert_allclose(so3.quat_to_matrix(q[3:]), R_n @ R, rtol=0, atol=GROUP_STEP_TOL)
            assert np.linalg.norm(q[3:]) == pytest.approx(1.0, abs=1e-15)
            out3, q3 = np.empty(3), np.empty(3)
            base_dexp_inverse(PLANAR, theta[:3], eta[:3], out3)
            ref = se2.dexp_inverse(-theta[:3]) @ eta[:3]
            np.testing.assert_allclose(out3, ref, rtol=0, atol=GROUP_STEP_TOL * max(1.0, np.abs(ref).max()))
            base_exp(PLANAR, q_n[:3], theta[:3], q3)
            R2, p2 = se2.exp(theta[:3])
            np.testing.assert_allclose(q3[:2], q_n[:2] + se2.rotation(q_n[2]) @ p2, rtol=0, atol=GROUP_STEP_TOL * max(1.0, np.abs(q_n).max()))
            assert q3[2] == q_n[2] + theta[2]
