"""The symbolic twin of the rigid-body algorithms: CasADi SX ``Function``s of the same equations.

Each function takes a :class:`~locodyn.Model` and returns a ``casadi.Function`` with named
inputs and outputs; nothing is cached (every call builds a fresh graph from the model):

* :func:`rnea` ``(q, v, a[, fext]) → tau``, :func:`nonlinear_effects` ``(q, v) → nle``,
  :func:`generalized_gravity` ``q → g``;
* :func:`crba` ``q → M``; :func:`aba` ``(q, v, tau[, fext]) → a``;
* :func:`forward_kinematics` ``q → W_H_F`` (4, 4) of one frame; :func:`frame_jacobian`
  ``q → J`` (6, nv) of one frame;
* :func:`export` writes a model's equations (M, b, g, rnea, aba, ẋ = f(x, τ) and its
  Jacobians, frame poses and Jacobians) as ``.casadi`` files or C code, with a README
  (:mod:`locodyn.symbolic.exporter`).

The recursions are transcriptions, pass for pass, of the Numba kernels of
:mod:`locodyn.algorithms` (Numba cannot run on SX), on the same packed model data
(``model.ints``, ``model.reals``); the tests hold them equal to the numeric core to 1e-10.
A Cosserat segment joint (whose S depends on q; the kernels read its g_joint(q), S(q) and bias
Ṡ q̇ from a per-state table) enters as CasADi expressions of q and v
(:mod:`locodyn.symbolic.segment`), regular with their derivatives of every order at a straight,
untwisted segment (θ = 0); every Function here and the export take such models.
Exact derivatives come from CasADi, e.g. ``casadi.jacobian`` of ``aba`` with respect to q, v
and tau. ``fext=True`` adds an input ``fext`` (nb, 6): row i is the (force N, torque N m)
applied to body i at its origin, in its frame — the layout of the numeric ``fext``.

Conventions are those of the numeric core: SI units; free base q = [p (3), quaternion
(w, x, y, z) (4), joints], v = [V (3), Ω (3) in the base frame, joint rates]; planar base
q = [x, y, θ, joints], v = [Vx, Vy, Ω (body frame), rates]. The quaternion is normalised
inside (as the numeric core does), so derivatives with respect to its four entries are those
of the normalised map: they are orthogonal to q's quaternion.

This package imports CasADi; ``import locodyn`` alone does not (use ``import locodyn.symbolic``).
"""

try:
    import casadi as _casadi  # noqa: F401
except ImportError as err:  # pragma: no cover - casadi is a declared dependency
    raise ImportError("locodyn.symbolic needs CasADi (pip install casadi)") from err

from locodyn.symbolic.aba import aba
from locodyn.symbolic.crba import crba
from locodyn.symbolic.exporter import ExportResult, export
from locodyn.symbolic.kinematics import forward_kinematics, frame_jacobian
from locodyn.symbolic.rnea import generalized_gravity, nonlinear_effects, rnea

__all__ = [
    "ExportResult",
    "aba",
    "crba",
    "export",
    "forward_kinematics",
    "frame_jacobian",
    "generalized_gravity",
    "nonlinear_effects",
    "rnea",
]
