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


def compliance(ksp, size: int, dofs):
    """S = (A^-1)[dofs, dofs] (dense), by one multi-right-hand-side solve with the factorised A."""
    from mpi4py import MPI
    from petsc4py import PETSc
    B = PETSc.Mat().createDense((size, len(dofs)), comm=MPI.COMM_SELF)
    B.setUp()
    B.zeroEntries()
    for j, dof in enumerate(dofs):
        B.setValue(int(dof), j, 1.0)
    B.assemble()
    X = B.duplicate()
    ksp.matSolve(B, X)
    S = X.getDenseArray()[dofs, :].copy()
    B.destroy()
    X.destroy()
    return S
