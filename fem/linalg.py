"""Serial direct solves with MUMPS through PETSc, and the compliance of a few DOFs.

`DirectSolver` factorises a PETSc matrix once (symbolic analysis and numeric factorisation) and
refactorises it in place when its values change (same sparsity: the symbolic analysis is reused).
`DirectSolver.compliance(dofs)` is S = (A^-1)[dofs, dofs], the matrix the condensed solvers
(`fem.condensed`) need: by MUMPS's selected-inverse computation (ICNTL(30), which exploits the
sparsity of the unit right-hand sides and of the wanted entries) when the PETSc library exposes it
(`petsc_library`: libpetsc's C function through ctypes, the library found in /proc/self/maps), else by one dense
multi-right-hand-side solve (the same numbers, slower): `selected_inverse` is the fast path, `dense_compliance` the
plain one (`DirectSolver.SELECTED_INVERSE`).
"""
from __future__ import annotations

import ctypes
import glob
import os
from typing import ClassVar

import numpy as np

#: LDL^T (the matrices here are symmetric) or LU.
FACTORISATIONS = ("cholesky", "lu")


def petsc_library():
    """ctypes handle of the libpetsc that petsc4py uses, or None (then compliance() solves densely)."""
    paths = []
    try:
        with open("/proc/self/maps") as f:
            paths = sorted({parts[5] for parts in map(str.split, f)
                            if len(parts) >= 6 and os.path.basename(parts[5]).startswith("libpetsc.so")})
    except OSError:
        pass
    if not paths:
        import dolfinx_solver
        paths = glob.glob(os.path.join(os.path.dirname(dolfinx_solver.__file__), "lib", "libpetsc.so*"))
    for path in paths:
        try:
            lib = ctypes.CDLL(path)
            lib.MatMumpsGetInverseTranspose.argtypes = [ctypes.c_void_p, ctypes.c_void_p]
            return lib
        except (OSError, AttributeError):
            continue
    return None


_LIB = []


def _lib():
    if not _LIB:
        _LIB.append(petsc_library())
    return _LIB[0]


class DirectSolver:
    """MUMPS factorisation of the PETSc matrix A (serial), kept for many solves and refactorised in place.

    `selected_inverses` counts the compliances computed by the selected inverse (the others are dense)."""
    #: compliance() by MUMPS's selected inverse when libpetsc exposes it; False: always dense (the plain path)
    SELECTED_INVERSE: ClassVar[bool] = True

    def __init__(self, A, factorisation: str = "cholesky"):
        from mpi4py import MPI
        from petsc4py import PETSc
        if factorisation not in FACTORISATIONS:
            raise ValueError(f"factorisation must be one of {FACTORISATIONS}, got {factorisation!r}")
        self.A = A
        self.ksp = PETSc.KSP().create(MPI.COMM_SELF)
        self.ksp.setOperators(A)
        self.ksp.setType("preonly")
        pc = self.ksp.getPC()
        pc.setType(factorisation)
        pc.setFactorSolverType("mumps")
        self.ksp.setUp()
        self.b, self.x = A.createVecRight(), A.createVecRight()
        self.factorisations, self.solves, self.selected_inverses = 1, 0, 0

    def refactor(self) -> None:
        """Numeric refactorisation after A's values changed (same nonzero pattern)."""
        self.ksp.setOperators(self.A)
        self.ksp.setUp()
        self.factorisations += 1

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        self.b.array[:] = rhs
        self.ksp.solve(self.b, self.x)
        reason = self.ksp.getConvergedReason()
        if reason < 0:
            from .errors import ConvergenceError
            raise ConvergenceError(f"linear solve failed (KSP reason {reason})")
        self.solves += 1
        return self.x.array.copy()

    def solve_unit(self, dofs) -> np.ndarray:
        """X = A^-1 [e_d for d in dofs] (dense, size x len(dofs)), one multi-right-hand-side solve."""
        from mpi4py import MPI
        from petsc4py import PETSc
        n = self.A.getSize()[0]
        B = PETSc.Mat().createDense((n, len(dofs)), comm=MPI.COMM_SELF)
        B.setUp()
        B.zeroEntries()
        for j, dof in enumerate(dofs):
            B.setValue(int(dof), j, 1.0)
        B.assemble()
        X = B.duplicate()
        self.ksp.getPC().getFactorMatrix().matSolve(B, X)
        out = X.getDenseArray().copy()
        B.destroy()
        X.destroy()
        return out

    def compliance(self, dofs) -> np.ndarray:
        """S = (A^-1)[dofs, dofs] (dense): `selected_inverse` when SELECTED_INVERSE and libpetsc exposes it, else (or
        when MUMPS refuses it) `dense_compliance`."""
        dofs = np.asarray(dofs, dtype=np.int32)
        lib = _lib() if self.SELECTED_INVERSE else None
        S = self.selected_inverse(lib, dofs) if lib is not None else None
        return S if S is not None else self.dense_compliance(dofs)

    def dense_compliance(self, dofs: np.ndarray) -> np.ndarray:
        """(A^-1)[dofs, dofs] from the columns A^-1 e_d of one multi-right-hand-side solve (`solve_unit`)."""
        return self.solve_unit(dofs)[dofs, :]

    def selected_inverse(self, lib, dofs: np.ndarray) -> np.ndarray | None:
        """(A^-1)[dofs, dofs] by MUMPS's selected inverse (ICNTL(30)) through libpetsc's MatMumpsGetInverseTranspose
        (lib: `petsc_library()`); None when MUMPS returns an error."""
        from mpi4py import MPI
        from petsc4py import PETSc
        n, m = self.A.getSize()[0], len(dofs)
        nnz = np.zeros(n, dtype=np.int32)
        nnz[dofs] = m
        T = PETSc.Mat().createAIJ((n, n), nnz=nnz, comm=MPI.COMM_SELF)
        zeros = np.zeros(m)
        for d in dofs:
            T.setValues([int(d)], dofs, zeros)
        T.assemble()
        F = self.ksp.getPC().getFactorMatrix()
        icntl30 = F.getMumpsIcntl(30)
        err = lib.MatMumpsGetInverseTranspose(ctypes.c_void_p(F.handle), ctypes.c_void_p(T.handle))
        F.setMumpsIcntl(30, icntl30)     # PETSc leaves ICNTL(30) = 1, which a later solve refuses
        if err != 0:
            T.destroy()
            return None
        order = np.argsort(dofs)
        S = np.empty((m, m))
        for i, d in enumerate(dofs):
            cols, vals = T.getRow(int(d))       # row d of (A^-1)^T, columns in increasing DOF order
            S[order, i] = vals
        T.destroy()
        self.selected_inverses += 1
        return S

    def destroy(self) -> None:
        for obj in (self.ksp, self.b, self.x):
            obj.destroy()
