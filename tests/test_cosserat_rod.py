"""The rod's description: section properties, material tensors, strain bases and quadrature.

Oracles: the section integrals ∫ dA, ∫ z² dA, ∫ y² dA computed by scipy's adaptive quadrature over
the section's domain; Saint-Venant's torsion constant of a rectangle against Timoshenko &
Goodier's table (k₁ for a/b = 1, 2, 4, 10, to 3 digits); Legendre orthogonality; exactness of
Gauss–Legendre quadrature; a tapered rod's mass in closed form.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate

import locodyn.cosserat as cs

#: section integrals against adaptive quadrature (its own error is below 1e-13 here)
SECTION_RTOL = 1e-9
#: Timoshenko & Goodier's k₁ (J = k₁ a b³) is printed to 3 decimals: half a unit of the last one
TORSION_TABLE_ATOL = 5e-4
#: exact identities of polynomial bases and Gauss quadrature in float64
EXACT_TOL = 1e-12


def _moments(inside, ymax, zmax):
    """(A, ∫ z² dA, ∫ y² dA) of the domain ``inside(y) -> zmax(y)`` by nested quadrature."""
    def integral(f):
        return integrate.dblquad(lambda z, y: f(y, z), -ymax, ymax,
                                 lambda y: -inside(y), lambda y: inside(y), epsabs=1e-16, epsrel=1e-12)[0]

    return integral(lambda y, z: 1.0), integral(lambda y, z: z * z), integral(lambda y, z: y * y)


def test_circular_section_integrals():
    r = 0.03
    A, Iy, Iz = _moments(lambda y: math.sqrt(max(r * r - y * y, 0.0)), r, r)
    section = cs.Circular(r)
    assert section.area(0.0) == pytest.approx(A, rel=SECTION_RTOL)
    assert section.second_moments(0.0)[0] == pytest.approx(Iy, rel=SECTION_RTOL)
    assert section.second_moments(0.0)[1] == pytest.approx(Iz, rel=SECTION_RTOL)
    # the polar moment of a disc is its torsion constant
    assert section.torsion_constant(0.0) == pytest.approx(Iy + Iz, rel=SECTION_RTOL)


def test_elliptic_section_integrals():
    a, b = 0.04, 0.015  # semi-axes along y and z
    A, Iy, Iz = _moments(lambda y: b * math.sqrt(max(1.0 - (y / a) ** 2, 0.0)), a, b)
    section = cs.Elliptic(a, b)
    assert section.area(0.0) == pytest.approx(A, rel=SECTION_RTOL)
    Iy_, Iz_ = section.second_moments(0.0)
    assert Iy_ == pytest.approx(Iy, rel=SECTION_RTOL)
    assert Iz_ == pytest.approx(Iz, rel=SECTION_RTOL)
    # an ellipse of equal axes is the disc
    assert cs.Elliptic(a, a).torsion_constant(0.0) == pytest.approx(
        cs.Circular(a).torsion_constant(0.0), rel=EXACT_TOL)


def test_rectangular_section_integrals_and_torsion_table():
    w, h = 0.05, 0.02
    A, Iy, Iz = _moments(lambda y: h / 2, w / 2, h / 2)
    section = cs.Rectangular(w, h)
    assert section.area(0.0) == pytest.approx(A, rel=SECTION_RTOL)
    assert section.second_moments(0.0)[0] == pytest.approx(Iy, rel=SECTION_RTOL)
    assert section.second_moments(0.0)[1] == pytest.approx(Iz, rel=SECTION_RTOL)
    # Timoshenko & Goodier, Theory of Elasticity, table of k₁ (J = k₁ a b³, a ≥ b the sides)
    for ratio, k1 in [(1.0, 0.141), (1.5, 0.196), (2.0, 0.229), (3.0, 0.263), (4.0, 0.281), (10.0, 0.312)]:
        b = 0.01
        J = cs.Rectangular(ratio * b, b).torsion_constant(0.0)
        assert J / (ratio * b * b**3) == pytest.approx(k1, abs=TORSION_TABLE_ATOL), ratio
        # the same rectangle standing on its short side
        assert cs.Rectangular(b, ratio * b).torsion_constant(0.0) == pytest.approx(J, rel=EXACT_TOL)


def _rod(**kwargs):
    base = dict(length=0.8, radius=0.01, density=1100.0, young=2e6, poisson=0.45)
    base.update(kwargs)
    return cs.Rod(**base)


def test_material_tensors():
    rod = _rod(shear_factor=0.9, viscosity=3.0)
    r, rho, E = 0.01, 1100.0, 2e6
    G = E / (2 * 1.45)
    A, I = math.pi * r**2, math.pi * r**4 / 4
    X = np.array([0.0, 0.3, 0.8])
    np.testing.assert_allclose(rod.mass_density(X)[1], np.diag([rho * A] * 3 + [2 * rho * I, rho * I, rho * I]),
                               rtol=EXACT_TOL)
    np.testing.assert_allclose(rod.hooke(X)[2], np.diag([E * A, 0.9 * G * A, 0.9 * G * A, G * 2 * I, E * I, E * I]),
                               rtol=EXACT_TOL)
    np.testing.assert_allclose(rod.viscous(X)[0], 3.0 * np.diag([3 * A, A, A, 2 * I, 3 * I, 3 * I]), rtol=EXACT_TOL)
    assert rod.hooke(X).shape == (3, 6, 6)


def test_tapered_rod_mass_closed_form():
    L, r0, r1, rho = 1.2, 0.02, 0.005, 1000.0
    rod = _rod(length=L, radius=lambda X: r0 + (r1 - r0) * X / L, density=rho)
    # ∫ ρ π r(X)² dX of a linear taper: ρ π L (r0² + r0 r1 + r1²) / 3
    assert rod.mass() == pytest.approx(rho * math.pi * L * (r0 * r0 + r0 * r1 + r1 * r1) / 3, rel=EXACT_TOL)


def test_reference_strain_forms():
    assert np.array_equal(_rod().reference_strain([0.0, 0.5]), np.tile(cs.STRAIGHT, (2, 1)))
    arc = _rod(reference_strain=[1, 0, 0, 0, 0, 2.0]).reference_strain([0.1])
    assert arc[0, 5] == 2.0
    varying = _rod(reference_strain=lambda X: [1, 0, 0, 0, 0, X]).reference_strain([0.25, 0.5])
    np.testing.assert_array_equal(varying[:, 5], [0.25, 0.5])


def test_a_section_given_by_position_is_the_section():
    """Rod(L, Elliptic(a, b), ...) is the rod of that section (it used to fail with a message about
    a radius); a section given both ways is refused, naming both."""
    section = cs.Elliptic(0.02, 0.01)
    by_position = cs.Rod(0.5, section, density=1000.0, young=1e6, poisson=0.5)
    by_name = cs.Rod(0.5, section=section, density=1000.0, young=1e6, poisson=0.5)
    assert by_position.section is section
    np.testing.assert_array_equal(by_position.hooke(0.1), by_name.hooke(0.1))
    with pytest.raises(ValueError, match="exactly one of radius"):
        cs.Rod(0.5, section, section=section, density=1000.0, young=1e6, poisson=0.5)


@pytest.mark.parametrize("kwargs, words", [
    (dict(length=-1.0), ["length", "> 0", "-1"]),
    (dict(density=0.0), ["density", "> 0"]),
    (dict(young=float("nan")), ["young", "finite"]),
    (dict(poisson=0.7), ["poisson", "0.7"]),
    (dict(poisson=None), ["shear", "poisson"]),
    (dict(shear=1e5), ["exactly one of shear"]),
    (dict(viscosity=-1.0), ["viscosity", "≥ 0"]),
    (dict(radius=None), ["radius", "section"]),
    (dict(radius=lambda X: 0.01 - X), ["radius", "X ="]),
    (dict(reference_strain=[1, 0, 0]), ["reference_strain", "6"]),
    (dict(modes={"bend": 2}), ["bend", "stretch", "bend_z"]),
    (dict(modes={"bend_z": "two"}), ["modes['bend_z']", "Basis"]),
])
def test_bad_rods_name_the_argument(kwargs, words):
    with pytest.raises(ValueError) as error:
        _rod(**kwargs)
    for word in words:
        assert word in str(error.value)


def test_legendre_basis_is_orthogonal():
    L = 0.7
    X, w = cs.gauss_legendre(4, L, points=5)
    P = cs.Legendre(4).evaluate(X, L)
    # ∫₀ᴸ P_i(2X/L − 1) P_j(2X/L − 1) dX = L/(2i + 1) δ_ij
    np.testing.assert_allclose(P.T @ (w[:, None] * P), np.diag(L / (2 * np.arange(5) + 1)), atol=EXACT_TOL)


def test_gauss_legendre_is_exact_to_degree_2p_minus_1():
    L = 1.3
    X, w = cs.gauss_legendre(3, L, points=2)
    # degree 3 on each piece: exact
    assert w @ (X**3 - 2 * X) == pytest.approx(L**4 / 4 - L**2, abs=EXACT_TOL)
    assert w.sum() == pytest.approx(L, abs=EXACT_TOL)


def test_piecewise_bases():
    L = 2.0
    X = np.linspace(0.0, L, 41)
    constant = cs.PiecewiseConstant(4).evaluate(X, L)
    np.testing.assert_array_equal(constant.sum(axis=1), 1.0)
    assert constant[0, 0] == 1.0 and constant[-1, 3] == 1.0 and constant[20, 2] == 1.0
    hats = cs.PiecewiseLinear(5).evaluate(X, L)
    np.testing.assert_allclose(hats.sum(axis=1), 1.0, atol=EXACT_TOL)
    # hats interpolate a linear strain exactly from its nodal values
    nodes = np.linspace(0.0, L, 5)
    np.testing.assert_allclose(hats @ (3.0 * nodes - 1.0), 3.0 * X - 1.0, atol=EXACT_TOL)
    user = cs.Functions(math.sin, math.cos).evaluate(X, L)
    np.testing.assert_allclose(user, np.stack([np.sin(X), np.cos(X)], axis=1), atol=EXACT_TOL)


def test_strain_basis_rows_and_names():
    basis = cs.StrainBasis({"bend_z": cs.Legendre(1), "stretch": cs.PiecewiseConstant(2)})
    assert basis.free == ("stretch", "bend_z") and basis.size == 4
    assert basis.names == ("stretch[0]", "stretch[1]", "bend_z[0]", "bend_z[1]")
    Phi = basis.evaluate([0.0, 1.0], 1.0)
    assert Phi.shape == (2, 6, 4)
    # stretch (row 0) holds the piecewise constants, bend_z (row 5) the Legendre modes
    np.testing.assert_array_equal(Phi[0, 0, :2], [1.0, 0.0])
    np.testing.assert_array_equal(Phi[1, 5, 2:], [1.0, 1.0])
    assert not Phi[:, 1:5].any()
    assert set(cs.LOCOMOTION_MODES["snake_3d"]) <= set(cs.COMPONENTS)


def test_rod_trajectory_round_trip(tmp_path):
    N, k = 3, 4
    rng = np.random.default_rng(0)
    trajectory = cs.RodTrajectory(t=np.arange(N) * 0.1, X=np.linspace(0, 1, k),
                                  R=np.tile(np.eye(3), (N, k, 1, 1)), p=rng.normal(size=(N, k, 3)),
                                  energy={"kinetic": rng.normal(size=N)}, stats={"steps": 7},
                                  method="test")
    trajectory.save(tmp_path / "rod.npz")
    back = cs.RodTrajectory.load(tmp_path / "rod.npz")
    np.testing.assert_array_equal(back.p, trajectory.p)
    np.testing.assert_array_equal(back.tip_position, trajectory.p[:, -1])
    np.testing.assert_array_equal(back.energy["kinetic"], trajectory.energy["kinetic"])
    assert back.stats == {"steps": 7} and back.method == "test" and back.q is None
