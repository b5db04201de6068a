"""Cosserat rods: continuous mobile multibody systems (the talk's part III).

Rigid bodies become cross-sections, joint coordinates the strain field ξ(X), inter-body wrenches
the stress field Λ(X). :class:`Rod` holds the geometry, material and strain modes;
:mod:`~locodyn.cosserat.strain` the components, the locomotion-mode table and the mode bases.
With an imposed strain (a gait of :mod:`~locodyn.cosserat.gaits`), :func:`imposed_dynamics` is
the macro-continuous algorithm at one instant and :func:`simulate_imposed` the head's motion in
time, in the environment of :mod:`~locodyn.cosserat.loads` (:class:`Gravity`, :class:`Buoyancy`,
drag, added mass, Lighthill's tail force, the ground, user loads) and with the kinematic contacts of
:mod:`~locodyn.cosserat.anchorage`. A soft rod (a stress–strain law, Geometric Variable Strain)
has its static shape from :func:`equilibrium` and its motion from :func:`simulate_soft`
(tendons: :class:`Tendon`; muscles: :class:`MuscleTorques`; a free rod on the ground:
:class:`AnisotropicGround`; a rigid body at the tip: :class:`TipBody`; the added mass of an
ideal fluid: :func:`section_added_mass`; the fluid's buoyancy and Lighthill's tail force,
clamped or free: the ``buoyancy=`` and ``lighthill=`` keywords; a viscous or quadratic
drag: ``drag=``); :func:`simulate` takes either model. A soft rod clamped to a body of a rigid
tree (:class:`locodyn.Model`: a soft link of a robot) is :class:`AttachedRod` (the coupled
equations at one state) and :func:`simulate_attached` (their motion). docs/cosserat.md describes
the models and their checks.
"""

from locodyn.cosserat.actuation import Tendon
from locodyn.cosserat.added_mass import section_added_mass
from locodyn.cosserat.attached import AttachedRod
from locodyn.cosserat.attached_sim import simulate_attached
from locodyn.cosserat.anchorage import (
    Alternating,
    Anchorage,
    ContractedSegments,
    Fixed,
    MostContracted,
)
from locodyn.cosserat.contact import AnisotropicGround
from locodyn.cosserat.dynamics import simulate_soft
from locodyn.cosserat.gaits import (
    ConstantStrain,
    Ramp,
    StandingWave,
    StrainGait,
    SumOfGaits,
    TravellingWave,
    UserStrain,
    peristaltic_wave,
)
from locodyn.cosserat.grid import GVSGrid, TipBody
from locodyn.cosserat.macro import (
    AttachedBody,
    ImposedProgram,
    ImposedResult,
    distribute_contacts,
    imposed_dynamics,
)
from locodyn.cosserat.loads import (
    AddedMass,
    Buoyancy,
    DistributedLoad,
    GroundContact,
    Gravity,
    LighthillTail,
    Load,
    QuadraticDrag,
    ResistiveDrag,
    semi_axes,
)
from locodyn.cosserat.locomotion import simulate_imposed
from locodyn.cosserat.muscles import MuscleTorques
from locodyn.cosserat.rod import STRAIGHT, Rod
from locodyn.cosserat.simulate import simulate
from locodyn.cosserat.statics import Equilibrium, equilibrium
from locodyn.cosserat.sections import Circular, Elliptic, Rectangular, Section
from locodyn.cosserat.strain import (
    COMPONENTS,
    LOCOMOTION_MODES,
    Basis,
    Functions,
    Legendre,
    PiecewiseConstant,
    PiecewiseLinear,
    StrainBasis,
    gauss_legendre,
)
from locodyn.cosserat.trajectory import RodTrajectory

__all__ = [
    "COMPONENTS", "LOCOMOTION_MODES", "STRAIGHT", "AddedMass", "Alternating", "Anchorage",
    "AnisotropicGround", "AttachedBody", "AttachedRod", "Basis", "Buoyancy", "Circular", "ConstantStrain",
    "ContractedSegments", "DistributedLoad", "Elliptic", "Equilibrium", "Fixed", "Functions",
    "GVSGrid", "Gravity", "GroundContact", "ImposedProgram", "ImposedResult", "Legendre",
    "LighthillTail", "Load", "MostContracted", "MuscleTorques", "PiecewiseConstant",
    "PiecewiseLinear", "QuadraticDrag", "Ramp", "Rectangular", "ResistiveDrag", "Rod",
    "RodTrajectory", "Section", "StandingWave", "StrainBasis", "StrainGait", "SumOfGaits",
    "Tendon", "TipBody", "TravellingWave", "UserStrain", "distribute_contacts", "equilibrium",
    "gauss_legendre", "imposed_dynamics", "peristaltic_wave", "section_added_mass", "semi_axes",
    "simulate", "simulate_attached", "simulate_imposed", "simulate_soft",
]
