"""``ld.cosserat.simulate``: one entry for both rod models.

With a ``gait`` (an imposed strain law of :mod:`locodyn.cosserat.gaits`) the macro-continuous
locomotion algorithm integrates the head (:func:`~locodyn.cosserat.locomotion.simulate_imposed`);
without one, the rod is soft and its GVS coordinates are integrated by the implicit
generalised-α scheme (:func:`~locodyn.cosserat.dynamics.simulate_soft`).
"""

from __future__ import annotations

from locodyn.cosserat.dynamics import simulate_soft
from locodyn.cosserat.gaits import StrainGait
from locodyn.cosserat.locomotion import simulate_imposed


def simulate(rod, duration, dt, *, gait=None, **options):
    """Simulate a Cosserat rod for ``duration`` s with step ``dt`` s; a :class:`RodTrajectory`.

    Args:
        rod: a :class:`~locodyn.cosserat.rod.Rod`.
        duration: simulated time (s), > 0. dt: time step (s), > 0.
        gait: a :class:`~locodyn.cosserat.gaits.StrainGait` (imposed strain: the options are
            those of :func:`~locodyn.cosserat.locomotion.simulate_imposed` — head_pose,
            head_twist, head_inertia, tip_inertia, head_wrench, tip_wrench, environment,
            anchorages, intervals, record_every, method), or None (a soft rod: the options of
            :func:`~locodyn.cosserat.dynamics.simulate_soft` — gravity, clamp, q0, qdot0,
            tip_force, tip_torque, tip_wrench, actuators, tip_body, intervals, rho_inf,
            output_every, head, head_twist, muscles, ground, added_mass, drag — a
            :class:`locodyn.forces.ResistiveForceTheory` or a quadratic drag — buoyancy and lighthill (the
            fluid's density; clamped and free rods)).

    Returns:
        :class:`~locodyn.cosserat.trajectory.RodTrajectory`: the sections' poses along X at each
        recorded time, with the strain, stress and energies each model computes.
    """
    if gait is None:
        return simulate_soft(rod, duration, dt, **options)
    if not isinstance(gait, StrainGait):
        raise ValueError(f"simulate: gait must be a locodyn.cosserat strain gait (TravellingWave, "
                         f"peristaltic_wave, StandingWave, ConstantStrain, Ramp, UserStrain, a sum) "
                         f"or None for a soft rod, found {gait!r}")
    return simulate_imposed(rod, gait, duration, dt, **options)


__all__ = ["simulate"]
