"""Direct solver helper: MUMPS LU through a PETSc KSP (serial)."""
from __future__ import annotations


def mumps_lu(A):
    """A KSP that solves with A by MUMPS LU (factorised at setUp)."""
    from mpi4py import MPI
    from petsc4py import PETSc
    ksp = PETSc.KSP().create(MPI.COMM_SELF)
    ksp.setOperators(A)
    ksp.setType("preonly")
    ksp.getPC().setType("lu")
    ksp.getPC().setFactorSolverType("mumps")
    ksp.setUp()
    return ksp
