"""The scenario file schema (pydantic v2): every section, key, type, range and default.

A scenario is a TOML file read by :func:`locodyn.scenarios.load_toml`; its tables map one to one
onto the classes below (``[model]`` → :class:`ModelSpec`, ``[gait]`` → one of the gait classes
chosen by its ``kind``, ``[environment]`` with ``[environment.ground]``, ``[environment.drag]``
and ``[environment.fluid]``, ``[joints]`` (passive springs and dampers), ``[initial]``,
``[integrator]``, ``[outputs]``). Every class forbids unknown keys. The field descriptions are
the reference documentation of each key (docs/scenarios.md repeats them with examples). SI units
throughout.
"""

from __future__ import annotations

from typing import Annotated, Literal, Union

from pydantic import BaseModel, ConfigDict, Discriminator, Field, Tag, model_validator

Vector3 = Annotated[list[float], Field(min_length=3, max_length=3)]
#: a scalar for every driven joint, or one value per driven joint
PerJoint = Union[float, list[float]]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, validate_default=True)


# --- model ------------------------------------------------------------------------------------


class ModelSpec(_Strict):
    name: str | None = Field(None, description="a built-in model (`locodyn.available_models()`: snake3d, "
                             "snake_ground, cat, arm7, purcell, satellite); exactly one of `name` and `urdf`")
    urdf: str | None = Field(None, description="path to a URDF file, relative to the scenario file's folder "
                             "(resolved to an absolute path when the file is read)")
    base: Literal["free", "planar", "fixed"] | None = Field(
        None, description="how a URDF's root link is attached to the world (default \"free\"); a built-in "
        "model keeps its own base")
    parameters: dict[str, Union[int, float, list[float], list[list[float]]]] = Field(
        default_factory=dict, description="a built-in model's parameters (e.g. `n_links = 10`), as "
        "`locodyn.load(name, **parameters)` takes them; gravity is `environment.gravity`, not a parameter. "
        "Default: none (the model's own defaults)")

    @model_validator(mode="after")
    def _one_source(self):
        if (self.name is None) == (self.urdf is None):
            raise ValueError("give exactly one of 'name' (a built-in model) and 'urdf' (a URDF file)")
        if self.urdf is not None and self.parameters:
            raise ValueError("'parameters' apply to built-in models, not to a URDF file")
        if self.name is not None and "gravity" in self.parameters:
            raise ValueError("gravity is set by 'environment.gravity', not by 'model.parameters'")
        return self


# --- gaits ------------------------------------------------------------------------------------

_JOINTS = ("names of the joints the gait drives, in the order of its values; default: every joint of the "
           "model in model order (for kind = \"csv\": the file's columns after the time)")
_RAMP = "duration (s) of the smooth (C², quintic) start-up ramp from rest; 0: no ramp. Default 0"


class _Gait(_Strict):
    joints: list[str] | None = Field(None, description=_JOINTS)
    ramp: float = Field(0.0, ge=0.0, description=_RAMP)


class SerpenoidGait(_Gait):
    kind: Literal["serpenoid"] = Field(description="r_i = (a0 + a1 s_i) sin(2π f t − 2π s_i/λ + φ) + c_i")
    wavelength: float = Field(gt=0.0, description="λ (m), body wavelength (required)")
    frequency: float = Field(description="f (Hz); f > 0 sends the wave from the head (s = 0) to the tail (required)")
    amplitude: float = Field(description="a0 (rad), the envelope at s = 0 (required)")
    amplitude_slope: float = Field(0.0, description="a1 (rad/m), linear change of the envelope along the body. "
                                   "Default 0")
    phase: float = Field(0.0, description="φ (rad). Default 0")
    offset: PerJoint = Field(0.0, description="c_i (rad), a constant bias (e.g. for turning). Default 0")
    positions: list[float] | None = Field(None, description="s_i (m), each driven joint's arc-length position "
                                          "along the body; default: measured along the model's tree from the "
                                          "base origin to each joint at q = neutral")


class SinusoidGait(_Gait):
    kind: Literal["sinusoid"] = Field(description="r_i = c_i + A_i sin(2π f_i t + φ_i)")
    amplitude: PerJoint = Field(description="A_i (rad or m), scalar or one per joint (required)")
    frequency: PerJoint = Field(description="f_i (Hz), scalar or one per joint (required)")
    phase: PerJoint = Field(0.0, description="φ_i (rad). Default 0")
    offset: PerJoint = Field(0.0, description="c_i (rad or m). Default 0")


class ConstantGait(_Gait):
    kind: Literal["constant"] = Field(description="r_i = value_i (the joints held)")
    value: PerJoint = Field(0.0, description="r_i (rad or m), scalar or one per joint. Default 0")


class CsvGait(_Gait):
    kind: Literal["csv"] = Field(description="joint angles sampled in time, interpolated by a C² cubic spline "
                                 "(`locodyn.gaits.from_csv`)")
    file: str = Field(description="the CSV file (header `t,<joint>,...`), relative to the scenario file's folder "
                      "(required)")
    degrees: bool = Field(False, description="the angles in the file are in degrees. Default false")
    bc: Literal["not-a-knot", "natural", "clamped", "periodic"] = Field(
        "not-a-knot", description="spline boundary condition. Default \"not-a-knot\"")


Gait = Annotated[Union[SerpenoidGait, SinusoidGait, ConstantGait, CsvGait], Field(discriminator="kind")]
GAIT_KINDS = {"serpenoid": SerpenoidGait, "sinusoid": SinusoidGait, "constant": ConstantGait, "csv": CsvGait}


# --- environment ------------------------------------------------------------------------------


class Friction(_Strict):
    forward: float = Field(ge=0.0, description="μ for slip along +x of each body (head-wards) (required)")
    backward: float = Field(ge=0.0, description="μ for slip along −x (required)")
    lateral: float = Field(ge=0.0, description="μ for slip across the body in the ground plane (required)")


class LuGreFriction(_Strict):
    static: float = Field(gt=0.0, description="μ_s, the coefficient at rest (breakaway) (required)")
    kinetic: float = Field(gt=0.0, description="μ_c ≤ μ_s, the Coulomb coefficient when sliding fast (required)")
    stiffness: float = Field(gt=0.0, description="σ0 (1/m), the bristles' stiffness per unit normal load (required)")
    damping: float = Field(0.0, ge=0.0, description="σ1 (s/m), the bristles' damping per unit normal load. Default 0")
    viscous: float = Field(0.0, ge=0.0, description="σ2 (N s/m), viscous friction per contact point. Default 0")
    stribeck_velocity: float = Field(1e-2, gt=0.0, description="v_s (m/s) of the Stribeck curve. Default 0.01")
    release_time: float = Field(1e-2, gt=0.0, description="T (s), the bristles' relaxation out of contact. "
                                "Default 0.01")


def _friction_kind(value) -> str:
    """The friction law a ``friction`` value gives: a number (Coulomb), a table with ``static`` or
    ``kinetic`` (LuGre), another table (anisotropic Coulomb)."""
    if isinstance(value, dict):
        return "lugre" if ("static" in value or "kinetic" in value) else "anisotropic"
    if isinstance(value, LuGreFriction):
        return "lugre"
    return "anisotropic" if isinstance(value, Friction) else "coulomb"


class GroundSpec(_Strict):
    stiffness: float = Field(2000.0, gt=0.0, description="k per contact point: N/m (linear law) or N/m^p "
                             "(hunt_crossley). Default 2000")
    damping: Union[float, Literal["critical"]] = Field(
        "critical", description="c per contact point ≥ 0: N s/m (linear) or s/m (hunt_crossley); \"critical\": "
        "2 sqrt(k m_c), m_c = total mass / number of contact points. Default \"critical\"")
    friction: Annotated[Union[Annotated[float, Tag("coulomb")], Annotated[Friction, Tag("anisotropic")],
                              Annotated[LuGreFriction, Tag("lugre")]], Discriminator(_friction_kind)] = Field(
        0.5, description="isotropic Coulomb μ ≥ 0, a table {forward, backward, lateral} of anisotropic "
        "coefficients (Hu et al. 2009), or a table {static, kinetic, stiffness, …} of LuGre friction (a state per "
        "contact point: stiction, Stribeck; `ld.forces.LuGre`). Default 0.5")
    height: float = Field(0.0, description="height (m) of the plane along its normal. Default 0")
    normal: Vector3 = Field([0.0, 0.0, 1.0], description="the plane's upward normal in the world. Default [0, 0, 1]")
    slip_velocity: float = Field(1e-3, gt=0.0, description="v_s (m/s), below which friction is regularised "
                                 "(its rate μ N/(m v_s) must stay below about 2.8/dt with rk4). Default 1e-3")
    law: Literal["linear", "hunt_crossley"] = Field("linear", description="normal force law. Default \"linear\"")
    exponent: float = Field(1.5, gt=0.0, description="p of hunt_crossley (3/2: Hertz). Default 1.5")

    @model_validator(mode="after")
    def _damping(self):
        if isinstance(self.damping, float) and self.damping < 0.0:
            raise ValueError(f"damping must be >= 0 or \"critical\", found {self.damping}")
        return self


class ViscousDragSpec(_Strict):
    kind: Literal["viscous"] = Field(description="linear drag on every body (`ld.forces.ViscousDrag`)")
    linear: float = Field(0.0, ge=0.0, description="c_l (N s/m) on each body's CoM velocity. Default 0")
    angular: float = Field(0.0, ge=0.0, description="c_a (N m s/rad) on each body's angular velocity. Default 0")


class QuadraticDragSpec(_Strict):
    kind: Literal["quadratic"] = Field(description="Morison drag on the collision cylinders and capsules "
                                       "(`ld.forces.QuadraticDrag`)")
    density: float = Field(1000.0, ge=0.0, description="ρ (kg/m³) of the fluid. Default 1000")
    normal: float = Field(1.1, ge=0.0, description="C_n, cross-flow drag coefficient. Default 1.1")
    tangential: float = Field(0.0, ge=0.0, description="C_t, skin-friction coefficient. Default 0")
    order: int = Field(4, ge=1, le=16, description="Gauss–Legendre nodes per segment. Default 4")


class RftSpec(_Strict):
    kind: Literal["rft"] = Field(description="resistive force theory on the slender collision geometry "
                                 "(`ld.forces.ResistiveForceTheory`)")
    c_t: float = Field(ge=0.0, description="tangential resistance (N s/m²) (required)")
    c_n: float = Field(ge=0.0, description="normal resistance (N s/m²) (required)")


Drag = Annotated[Union[ViscousDragSpec, QuadraticDragSpec, RftSpec], Field(discriminator="kind")]
DRAG_KINDS = {"viscous": ViscousDragSpec, "quadratic": QuadraticDragSpec, "rft": RftSpec}


class FluidSpec(_Strict):
    density: float = Field(1000.0, gt=0.0, description="ρ (kg/m³) of the fluid at rest around the robot (1000: "
                           "fresh water). Default 1000")
    added_mass: bool = Field(True, description="every body carries the fluid's added mass: a built-in model with "
                             "a `fluid_density` parameter (the eel) is built with it, its own strip-theory sections "
                             "(`ld.fluid.immerse_sections`); any other model gets the added mass of its collision "
                             "geometry (`ld.fluid.immerse`). Default true")
    drag_normal: float = Field(1.0, ge=0.0, description="C_n, the cross-flow coefficient of the Morison drag on the "
                               "collision cylinders and capsules (`ld.forces.QuadraticDrag`); with drag_tangential "
                               "= 0 too, no drag. Default 1.0")
    drag_tangential: float = Field(0.01, ge=0.0, description="C_t, the skin-friction coefficient of that drag. "
                                   "Default 0.01")
    drag_order: int = Field(4, ge=1, le=16, description="Gauss–Legendre nodes per segment of that drag. Default 4")
    lighthill: bool = Field(True, description="Lighthill's reactive force of the fluid slice leaving the tail "
                            "(`ld.forces.LighthillTail`, docs/lighthill.md), at the frame `tail_frame`. Default true")
    tail_frame: str = Field("tail", min_length=1, description="the model's frame at the tail tip, x forward "
                            "(towards the head), y and z the section's axes. Default \"tail\"")
    tail_semi_axes: list[float] | None = Field(
        None, min_length=2, max_length=2, description="(a1, a2) (m), the caudal section's semi-axes along the tail "
        "frame's y and z; default: a built-in model's (half_width, half_height) parameters where it has them "
        "(the eel), else a circle of the tail body's collision cylinder radius")

    @model_validator(mode="after")
    def _axes(self):
        if self.tail_semi_axes is not None and min(self.tail_semi_axes) <= 0.0:
            raise ValueError(f"tail_semi_axes: expected 2 lengths > 0 (m), found {self.tail_semi_axes}")
        return self


class EnvironmentSpec(_Strict):
    gravity: Vector3 = Field([0.0, 0.0, -9.81], description="gravity (m/s²) in the world frame. "
                             "Default [0, 0, -9.81]")
    ground: GroundSpec | None = Field(None, description="compliant ground with friction (`ld.forces.Ground`); "
                                      "default: none")
    drag: Drag | None = Field(None, description="a drag model, by `kind`: viscous, quadratic or rft; default: none")
    fluid_density: float = Field(0.0, ge=0.0, description="ρ (kg/m³) of an ideal fluid at rest around the "
                                 "bodies: > 0 gives every body the added mass of its collision geometry "
                                 "(`ld.fluid.immerse`). Default 0 (void or air: no added mass)")
    fluid: FluidSpec | None = Field(None, description="a swimmer's fluid: added mass, Morison drag and Lighthill's "
                                    "tail force in one table; default: none")

    @model_validator(mode="after")
    def _one_fluid(self):
        if self.fluid is not None and self.fluid_density > 0.0:
            raise ValueError(f"give the fluid once: environment.fluid.density = {self.fluid.density} or "
                             f"environment.fluid_density = {self.fluid_density}, not both")
        if self.fluid is not None and self.drag is not None and self.drag.kind == "quadratic":
            raise ValueError("environment.drag: the quadratic drag of the fluid is environment.fluid's "
                             "drag_normal and drag_tangential; found a second one in environment.drag")
        return self


# --- state, integration, outputs ----------------------------------------------------------------


class InitialSpec(_Strict):
    position: list[float] | None = Field(None, description="base position (m, world): [x, y, z] for a free "
                                         "base, [x, y] for a planar one. Default: the origin")
    rpy: list[float] | None = Field(None, description="base attitude: roll, pitch, yaw (rad), R = Rz Ry Rx (free "
                                    "base); [θ] for a planar one. Default: zero")
    joints: dict[str, float] = Field(default_factory=dict, description="initial value (rad or m) of passive "
                                     "joints by name (the gait sets the driven ones). Default: 0")
    joint_velocities: dict[str, float] = Field(default_factory=dict, description="initial rates of passive "
                                               "joints by name (rad/s or m/s). Default: 0")
    base_velocity: Union[list[float], Literal["zero_momentum"]] = Field(
        "zero_momentum", description="base twist η in the base frame ([V, Ω], 6 numbers for a free base, 3 for "
        "a planar one), or \"zero_momentum\": η = −𝒜(r) ṙ, the body at rest as a whole (zero linear and angular "
        "momentum; zero twist for a fixed base or a model without joints) — with [constraints], the base twist they "
        "allow instead, the least-squares solution of A η = −B ṙ. Default \"zero_momentum\"")


#: a scalar for every passive joint, or a table {joint name: value}
PerJointName = Union[float, dict[str, float]]


class JointsSpec(_Strict):
    stiffness: PerJointName = Field(0.0, description="k ≥ 0 of the passive joints' springs τ = −k (r − r₀) − c ṙ: "
                                    "N m/rad (N/m), one for all or a table {joint = k}. Default 0")
    damping: PerJointName = Field(0.0, description="c ≥ 0 of their dampers: N m s/rad (N s/m), one for all or a "
                                  "table {joint = c}. Default 0")
    rest: PerJointName = Field(0.0, description="r₀ (rad or m), the springs' rest positions, one for all or a table "
                               "{joint = r₀}. Default 0")
    torque: PerJointName = Field(0.0, description="τ₀, a constant torque (N m) or force (N) on the passive joints "
                                 "(simulate's `tau`), one for all or a table {joint = τ₀}. Default 0")

    @model_validator(mode="after")
    def _nonnegative(self):
        for key in ("stiffness", "damping"):
            value = getattr(self, key)
            for name, x in (value.items() if isinstance(value, dict) else [(None, value)]):
                if x < 0.0:
                    where = key if name is None else f"{key}.{name}"
                    raise ValueError(f"{where}: expected a number >= 0, found {x}")
        return self


class ConstraintsSpec(_Strict):
    model: bool = Field(True, description="enforce the built-in model's ideal constraints "
                        "(`locodyn.constraints.builtin_constraints`: the wheels of `wheeled_snake` and "
                        "`snakeboard`, the blade of `chaplygin_sleigh`, the loop of `four_bar`). Default true")
    stabilization: float = Field(0.0, ge=0.0, description="Baumgarte's rate α (1/s) for the drift of the holonomic "
                                 "rows (simulate's `stabilization`). Default 0: none")
    projection: bool = Field(True, description="project the state back onto the constraints after every step "
                             "(simulate's `projection`). Default true")


class IntegratorSpec(_Strict):
    method: Literal["rk4", "euler", "adaptive"] = Field(
        "rk4", description="rk4 (Runge–Kutta–Munthe-Kaas, order 4), euler, or adaptive (Dormand–Prince 5(4)). "
        "Default \"rk4\"")
    dt: float = Field(1e-3, gt=0.0, description="time step (s) of rk4/euler; the output spacing of adaptive. "
                      "Default 1e-3")
    rtol: float | None = Field(None, gt=0.0, description="relative tolerance of adaptive (default 1e-8)")
    atol: float | None = Field(None, gt=0.0, description="absolute tolerance of adaptive (default 1e-10)")

    @model_validator(mode="after")
    def _tolerances(self):
        if self.method != "adaptive" and (self.rtol is not None or self.atol is not None):
            raise ValueError(f"rtol and atol apply to method = \"adaptive\" only, not {self.method!r}")
        return self


class OutputsSpec(_Strict):
    interval: float = Field(0.01, ge=0.0, description="spacing (s) of the recorded samples (trajectory, "
                            "CSV, plots, summary), rounded to a whole number of steps dt (at least one); 0: every "
                            "step. Default 0.01")
    csv: bool = Field(False, description="also write trajectory.csv. Default false")
    plots: bool = Field(True, description="write the PNG plots. Default true")
    animation: bool = Field(True, description="write animation.gif, and animation.mp4 where ffmpeg is on PATH. "
                           "Default true")
    viewer: bool = Field(True, description="write viewer.html, the 3D browser viewer (docs/viewer.md). Default true")
    view: Literal["top", "side", "3d"] = Field("top", description="the animation's view: top (x–y plane), side "
                                               "(x–z plane) or 3d. Default \"top\"")
    frames: int = Field(60, ge=2, le=1000, description="number of frames of the animation (at most). Default 60")
    fps: int = Field(15, ge=1, le=60, description="frames per second of the animation. Default 15")


class ScenarioSpec(_Strict):
    name: str = Field("scenario", min_length=1, description="the scenario's name (the default output folder "
                      "locodyn-out/NAME). Default: the file's stem")
    description: str = Field("", description="one line saying what the scenario shows. Default empty")
    duration: float = Field(gt=0.0, description="simulated time (s) (required)")
    model: ModelSpec = Field(description="the robot (required)")
    gait: Gait | None = Field(None, description="the imposed shape motion, by `kind`; default none (every joint "
                              "passive)")
    environment: EnvironmentSpec = Field(default_factory=EnvironmentSpec, description="gravity, ground, drag, fluid")
    joints: JointsSpec = Field(default_factory=JointsSpec, description="springs and dampers on the passive joints "
                               "(those the gait does not drive)")
    constraints: ConstraintsSpec | None = Field(None, description="ideal kinematic constraints (wheels, blades, "
                                                "loops) by their multipliers; default none")
    initial: InitialSpec = Field(default_factory=InitialSpec, description="the initial state")
    integrator: IntegratorSpec = Field(default_factory=IntegratorSpec, description="the integrator")
    outputs: OutputsSpec = Field(default_factory=OutputsSpec, description="what is written")

    @model_validator(mode="after")
    def _steps(self):
        if self.integrator.dt > self.duration:
            raise ValueError(f"integrator.dt = {self.integrator.dt} s exceeds duration = {self.duration} s")
        return self


#: union fields: (class, field) → {tag: class}, for naming the allowed keys of a tagged table
TAGGED = {(ScenarioSpec, "gait"): GAIT_KINDS, (EnvironmentSpec, "drag"): DRAG_KINDS,
          (GroundSpec, "friction"): {"anisotropic": Friction, "lugre": LuGreFriction}}
