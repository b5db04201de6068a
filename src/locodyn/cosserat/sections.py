"""Cross-sections of a Cosserat rod: area, second moments and torsion constant along X.

A section lies in the (y, z) plane of the section frame, whose x axis is the tangent of the
centreline (the frame the strain ξ and the stress Λ are expressed in). Each dimension is a number
(m) or a function X ↦ value (m) of the reference arc length X ∈ [0, L] (m): a tapered fish, a
worm thicker at the clitellum. Every method takes X as a float or an array (k,) and returns the
same shape.

The principal second moments are I_y = ∫ z² dA (bending about y: curvature K_y, the pitch of a
rod lying along x with z up) and I_z = ∫ y² dA (curvature K_z, the yaw); the torsion constant J
is Saint-Venant's (J = I_y + I_z only for a circle).
"""

from __future__ import annotations

import math

import numpy as np

# terms of Saint-Venant's series for a rectangle's torsion constant: the n-th term is below
# (b/a)·192/π⁵·tanh/n⁵, so 50 odd terms leave a relative error below 1e-10
RECTANGLE_TORSION_TERMS = 50


def _dimension(label, value):
    """A positive finite number, or a callable kept as is (checked where it is evaluated)."""
    if callable(value):
        return value
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{label} must be a number (m) or a function of X, found {value!r}") from None
    if not (math.isfinite(x) and x > 0.0):
        raise ValueError(f"{label} must be finite and > 0 (m), found {value!r}")
    return x


def _evaluate(label, value, X):
    """The dimension at X (float or (k,)), checked positive and finite."""
    Xa = np.asarray(X, dtype=np.float64)
    if callable(value):
        out = np.asarray(np.vectorize(value, otypes=[np.float64])(Xa), dtype=np.float64)
    else:
        out = np.full(Xa.shape, value)
    bad = ~(np.isfinite(out) & (out > 0.0))
    if np.any(bad):
        i = np.flatnonzero(bad.reshape(-1))[0]
        raise ValueError(
            f"{label}(X) must be finite and > 0 (m), found {out.reshape(-1)[i]!r} "
            f"at X = {Xa.reshape(-1)[i]!r} m"
        )
    return out if out.ndim else float(out)


class Section:
    """A cross-section: :meth:`area`, :meth:`second_moments`, :meth:`torsion_constant` at X."""

    def area(self, X):
        """A(X) (m²)."""
        raise NotImplementedError

    def second_moments(self, X):
        """(I_y(X), I_z(X)) (m⁴): ∫ z² dA and ∫ y² dA."""
        raise NotImplementedError

    def torsion_constant(self, X):
        """Saint-Venant's torsion constant J(X) (m⁴): the torsional stiffness is G J."""
        raise NotImplementedError


class Circular(Section):
    """A disc of radius r (m): A = πr², I_y = I_z = πr⁴/4, J = πr⁴/2."""

    def __init__(self, radius):
        self.radius = _dimension("Circular: radius", radius)

    def _r(self, X):
        return _evaluate("Circular: radius", self.radius, X)

    def area(self, X):
        return math.pi * self._r(X) ** 2

    def second_moments(self, X):
        r = self._r(X)
        i = math.pi * r**4 / 4.0
        return i, i

    def torsion_constant(self, X):
        return math.pi * self._r(X) ** 4 / 2.0

    def __repr__(self):
        return f"Circular(radius={self.radius!r})"


class Elliptic(Section):
    """An ellipse of semi-axes a along y and b along z (m): A = πab, I_y = πab³/4, I_z = πa³b/4,
    J = πa³b³/(a² + b²)."""

    def __init__(self, a, b):
        self.a = _dimension("Elliptic: a", a)
        self.b = _dimension("Elliptic: b", b)

    def _ab(self, X):
        return _evaluate("Elliptic: a", self.a, X), _evaluate("Elliptic: b", self.b, X)

    def area(self, X):
        a, b = self._ab(X)
        return math.pi * a * b

    def second_moments(self, X):
        a, b = self._ab(X)
        return math.pi * a * b**3 / 4.0, math.pi * a**3 * b / 4.0

    def torsion_constant(self, X):
        a, b = self._ab(X)
        return math.pi * a**3 * b**3 / (a**2 + b**2)

    def __repr__(self):
        return f"Elliptic(a={self.a!r}, b={self.b!r})"


class Rectangular(Section):
    """A rectangle of width w along y and height h along z (m): A = wh, I_y = wh³/12,
    I_z = hw³/12, J from Saint-Venant's series (long side a, short side b):
    J = (a b³ / 3) [1 − (192 / π⁵)(b / a) Σ_{n odd} tanh(nπa / 2b) / n⁵]."""

    def __init__(self, width, height):
        self.width = _dimension("Rectangular: width", width)
        self.height = _dimension("Rectangular: height", height)

    def _wh(self, X):
        return (_evaluate("Rectangular: width", self.width, X),
                _evaluate("Rectangular: height", self.height, X))

    def area(self, X):
        w, h = self._wh(X)
        return w * h

    def second_moments(self, X):
        w, h = self._wh(X)
        return w * h**3 / 12.0, h * w**3 / 12.0

    def torsion_constant(self, X):
        w, h = self._wh(X)
        a, b = np.maximum(w, h), np.minimum(w, h)
        n = np.arange(1, 2 * RECTANGLE_TORSION_TERMS, 2, dtype=np.float64)
        ratio = np.asarray(a / b)[..., None]
        series = np.sum(np.tanh(n * math.pi * ratio / 2.0) / n**5, axis=-1)
        J = a * b**3 / 3.0 * (1.0 - 192.0 / math.pi**5 * (b / a) * series)
        return J if np.ndim(J) else float(J)

    def __repr__(self):
        return f"Rectangular(width={self.width!r}, height={self.height!r})"
