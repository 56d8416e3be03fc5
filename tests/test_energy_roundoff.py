"""The finite-strain stored energies (fem.elasticity) are free of round-off cancellation at tiny strain.

At the strains of a slow impact on a glass or steel plate (|H| ~ 1e-6 and below, H = F - I) the textbook forms in F,
e.g. the neo-Hookean mu/2 (tr C - 3) - mu ln J + lam/2 (ln J)^2, cancel terms of order mu |H| to leave mu |H|^2 and
lose ~1e-16/|H|^2 of W; integrated over a large plate this exceeded the impact energy (the validation set's design
29: an FEM energy defect of 48 E(0)). fem.elasticity writes W in H with every term of order |H|^2. Checked on a
one-cell mesh carrying an affine displacement (Q1 interpolates it exactly), W evaluated at the cell centre:
- at |H| ~ 1e-7 every finite-strain W is its small-strain limit lam/2 (tr eps)^2 + mu eps:eps to O(|H|);
- at moderate strain (|H| ~ 0.1, where the textbook forms lose nothing that matters) W is the textbook form
  (numpy: principal stretches for Hencky).
"""
import numpy as np
import pytest

import dolfinx_solver  # noqa: F401  (a missing FEM stack fails the run; it never skips)

from coatimpact.fem.elasticity import energy_density, lame
from coatimpact.fem.forms import compile_expression

pytestmark = pytest.mark.fem

#: A glass plate's (E, nu): the material whose tiny strains showed the cancellation.
LAM, MU = lame(72e9, 0.18)
FINITE = ("neo-hookean", "hencky", "neo-hookean-abaqus")
#: (a, b, d, e, f) of u_r = a r + e z + f, u_z = d r + b z: H = [[a, e, 0], [d, b, 0], [0, 0, a + f/r]] at (r, z) =
#: (1, 0), the cell centre. A general one (shear, rotation, hoop strain apart), and a pure dilatation.
TINY = [1e-7 * np.array([0.8, -1.3, 0.6, -0.4, 0.3]), 1e-7 * np.array([1.0, 1.0, 0.0, 0.0, 0.0])]
MODERATE = [np.array([0.08, -0.12, 0.05, -0.03, 0.02]), np.array([-0.1, 0.15, -0.06, 0.09, -0.04])]
#: W = W_lin (1 + O(|H|)): the next term of the expansion is cubic in H, measured 2e-8 to 8e-8 of W_lin at |H| = 1e-7;
#: 1e-6 = 10 |H| bounds it. The round-off of a sum of terms of order |H|^2 is ~1e-16 of W; the textbook forms in F
#: miss by up to ~1e-16/|H|^2 = 1e-2 here (measured 2e-3 to 7e-3 at TINY[0]; Hencky's 1e-7 at the dilatation only).
TINY_RTOL = 1e-6
#: The textbook forms in numpy at |H| ~ 0.1: both sides' round-off is ~1e-16/|H| = 1e-15 of W.
MODERATE_RTOL = 1e-12


@pytest.fixture(scope="module")
def cell():
    """(set(a, b, d, e, f) -> H, W) on a one-cell Q1 mesh of [0.5, 1.5] x [-0.5, 0.5]: W the vector of the FINITE
    energies and the small-strain one at the centre (one compiled expression)."""
    import ufl
    from dolfinx import fem, mesh
    from mpi4py import MPI
    msh = mesh.create_rectangle(MPI.COMM_SELF, [np.array([0.5, -0.5]), np.array([1.5, 0.5])], [1, 1],
                                mesh.CellType.quadrilateral)
    u = fem.Function(fem.functionspace(msh, ("Lagrange", 1, (2,))))
    r = ufl.SpatialCoordinate(msh)[0]
    lam, mu = fem.Constant(msh, LAM), fem.Constant(msh, MU)
    expr = compile_expression(ufl.as_vector([energy_density(u, r, lam, mu, k) for k in FINITE + ("small",)]),
                              np.array([[0.5, 0.5]]))

    def evaluate(coefficients):
        a, b, d, e, f = coefficients
        u.interpolate(lambda x: np.vstack([a * x[0] + e * x[1] + f, d * x[0] + b * x[1]]))
        H = np.array([[a, e, 0.0], [d, b, 0.0], [0.0, 0.0, a + f]])
        return H, np.asarray(expr.eval(msh, np.array([0], dtype=np.int32))).ravel()
    return evaluate


def linear_energy(H):
    """lam/2 (tr eps)^2 + mu eps:eps, eps = (H + H^T)/2 (every term a square: no cancellation)."""
    eps = 0.5 * (H + H.T)
    return 0.5 * LAM * np.trace(eps) ** 2 + MU * np.sum(eps * eps)


def textbook_energies(H):
    """The FINITE energies in F = I + H as the textbooks write them (numpy)."""
    F = np.eye(3) + H
    C, J = F.T @ F, np.linalg.det(F)
    neo = 0.5 * MU * (np.trace(C) - 3) - MU * np.log(J) + 0.5 * LAM * np.log(J) ** 2
    log_stretch = 0.5 * np.log(np.linalg.eigvalsh(C))
    hencky = MU * np.sum(log_stretch**2) + 0.5 * LAM * np.sum(log_stretch) ** 2
    abaqus = 0.5 * MU * (J ** (-2 / 3) * np.trace(C) - 3) + 0.5 * (LAM + 2 * MU / 3) * (J - 1) ** 2
    return np.array([neo, hencky, abaqus])


@pytest.mark.parametrize("coefficients", TINY)
def test_tiny_strain_energy_is_its_small_strain_limit(cell, coefficients):
    H, W = cell(coefficients)
    exact = linear_energy(H)
    assert W[-1] == pytest.approx(exact, rel=1e-14)               # the small-strain form itself
    errors = dict(zip(FINITE, np.abs(W[:-1] / exact - 1)))
    assert max(errors.values()) < TINY_RTOL, errors


@pytest.mark.parametrize("coefficients", MODERATE)
def test_moderate_strain_energy_is_the_textbook_form(cell, coefficients):
    H, W = cell(coefficients)
    errors = dict(zip(FINITE, np.abs(W[:-1] / textbook_energies(H) - 1)))
    assert max(errors.values()) < MODERATE_RTOL, errors
