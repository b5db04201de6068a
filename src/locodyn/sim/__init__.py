"""Simulation: Lie-group integrators (Runge–Kutta–Munthe-Kaas), compiled rollouts, Trajectory.

``simulate(model, q0, v0, duration=…, dt=…, gait=…, forces=…, integrator="rk4")`` integrates
the hybrid dynamics (imposed joints follow the gait, passive joints get their torques, the base
moves on SE(3) or SE(2) by the exponential map) and returns a :class:`Trajectory`.
"""

from locodyn.sim.simulate import simulate
from locodyn.sim.trajectory import Trajectory

__all__ = ["Trajectory", "simulate"]
