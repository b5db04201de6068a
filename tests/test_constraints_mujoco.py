"""The four-bar against MuJoCo: the same tree (three hinges about z, the same masses, CoMs and
inertias read from the locodyn model) closed by MuJoCo's ``connect`` equality between a site at
the rocker's tip and a site at the ground pivot, under gravity, driven by a constant crank torque
and a viscous crank damper (both continuous in time in MuJoCo as in locodyn: a speed servo
τ = 3 − 0.5 θ̇ N m). MuJoCo steps RK4 at 1e-4 s; locodyn's multiplier dynamics is integrated
by DOP853 at 1e-12.

MuJoCo's equality constraints are soft (a spring–damper of time constant solref[0] with an
impedance solimp): its loop stays closed only to ~1e-9 m here (solref 5e-4 s, solimp 0.99–0.999)
and the regularisation leaves a force deficit that shows as a velocity offset of ~3e-7 rad/s
(measured, independent of solref between 2e-4 and 2e-3 s). Hence MUJOCO_Q_TOL and MUJOCO_V_TOL.
The Chaplygin sleigh is not cross-checked: MuJoCo has no velocity-level (nonholonomic) equality,
and a knife edge made of friction contacts would be a different, soft model.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import locodyn as ld
from locodyn.constraints import builtin_constraints, constrained_dynamics, constraint_jacobian, constraint_residual
from locodyn.model.builtin.constrained import four_bar_configuration

mujoco = pytest.importorskip("mujoco")

#: joint angles after 1 s (measured 2.7e-8 rad): MuJoCo's soft loop and RK4 at 1e-4 s
MUJOCO_Q_TOL = 1e-6
#: joint rates after 1 s (measured 2.6e-7 rad/s): the regularisation's force deficit
MUJOCO_V_TOL = 2e-6
#: MuJoCo's own loop closure over the run (measured 1.5e-9 m)
MUJOCO_LOOP_TOL = 1e-7
TORQUE, DAMPING = 3.0, 0.5


def _f(x):
    """A float as MJCF text, all its digits."""
    return repr(float(x))


def _mjcf(model):
    def inertial(i):
        I, c = model.inertias[i], model.coms[i]
        return (f'<inertial pos="{_f(c[0])} {_f(c[1])} {_f(c[2])}" mass="{_f(model.masses[i])}" fullinertia="{_f(I[0, 0])} '
                f'{_f(I[1, 1])} {_f(I[2, 2])} {_f(I[0, 1])} {_f(I[0, 2])} {_f(I[1, 2])}"/>')

    a = model.placement_translations[model.body_index("coupler")][0]
    b = model.placement_translations[model.body_index("rocker")][0]
    c = model.frame_translations[model.frame_index("rocker_tip")][0]
    d = model.frame_translations[model.frame_index("ground_pivot")][0]
    g = model.gravity
    return f"""<mujoco>
  <option timestep="1e-4" integrator="RK4" gravity="{_f(g[0])} {_f(g[1])} {_f(g[2])}"><flag contact="disable"/></option>
  <worldbody>
    <site name="D" pos="{_f(d)} 0 0"/>
    <body name="crank">{inertial(1)}<joint name="crank" type="hinge" axis="0 0 1" damping="{DAMPING}"/>
      <body name="coupler" pos="{_f(a)} 0 0">{inertial(2)}<joint name="coupler" type="hinge" axis="0 0 1"/>
        <body name="rocker" pos="{_f(b)} 0 0">{inertial(3)}<joint name="rocker" type="hinge" axis="0 0 1"/>
          <site name="tip" pos="{_f(c)} 0 0"/>
        </body>
      </body>
    </body>
  </worldbody>
  <equality><connect site1="tip" site2="D" solref="0.0005 1" solimp="0.99 0.999 0.001"/></equality>
  <actuator><motor joint="crank"/></actuator>
</mujoco>"""


def test_four_bar_matches_mujoco_connect():
    model = ld.load("four_bar", gravity=(0.0, -9.81, 0.0))
    cs = builtin_constraints(model)
    q0 = four_bar_configuration(model, 0.4)
    J, _ = constraint_jacobian(model, cs, q0)
    n = np.linalg.svd(J)[2][-1]
    v0 = n * 2.0 / n[0]

    mm = mujoco.MjModel.from_xml_string(_mjcf(model))
    md = mujoco.MjData(mm)
    md.qpos[:], md.qvel[:] = q0, v0
    md.ctrl[0] = TORQUE
    loop = 0.0
    for step in range(10000):
        mujoco.mj_step(mm, md)
        if step % 100 == 99:
            loop = max(loop, np.max(np.abs(constraint_residual(model, cs, md.qpos).phi)))

    def f(t, y):
        tau = [TORQUE - DAMPING * y[3], 0.0, 0.0]
        return np.r_[y[3:], constrained_dynamics(model, cs, y[:3], y[3:], tau).vdot]

    sol = solve_ivp(f, (0.0, md.time), np.r_[q0, v0], method="DOP853", rtol=1e-12, atol=1e-12)
    dq = np.max(np.abs(sol.y[:3, -1] - md.qpos))
    dv = np.max(np.abs(sol.y[3:, -1] - md.qvel))
    assert dq < MUJOCO_Q_TOL and dv < MUJOCO_V_TOL, (dq, dv)
    assert loop < MUJOCO_LOOP_TOL, loop
    # the crank turned through most of a revolution: a real trajectory, not a rest state
    assert md.qpos[0] - q0[0] > np.pi
