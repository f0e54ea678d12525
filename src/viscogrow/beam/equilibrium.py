"""Eq. ``q-balance`` with the end-to-end constraint: one PETSc SNES solve.

At each time level the angle theta(s) and the rescaled load F~ = e^{g t} F
(eq. ``Ftilde``) solve, in units L0 = 1, I(0) = 1, 1/g = 1,

    b(t) theta'' - c F~ sin(theta) + q* = 0 ,                         (q-balance)
    F~ / k - (1 - e^{t} int_0^1 cos(theta) ds) = 0 ,                  (constraint)

with b = (I(t)/I) e^{-t}. The time scheme of eq. ``q-evol`` enters only through
the load factor c >= 1 and the known part q* of q at the new level (see
``timestepping``). The second row is the SI's stiff spring
F~ = k (L0 - e^{g t} int cos theta ds); compliance 1/k = 0 is the exact
constraint with F~ its Lagrange multiplier (the bordered matrix stays regular).

The constraint couples every node. Instead of a dense rank-one term the load is
an unknown and the constraint a bordering row, so the Jacobian

    [ b L - c F~ diag(cos theta)    -c sin(theta) ]
    [ -e^{t} w^T diag(sin theta)         1/k      ]

is tridiagonal plus one row and one column: 5N nonzeros, factorised by LU in
natural ordering (the border last, no fill).

For the fictitious-time relaxation at a snap (SI, drag zeta) one implicit-Euler
pseudo-step adds -(zeta/dt~) (theta - theta_anchor) to the first rows: the same
system with a diagonal shift.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from petsc4py import PETSc

from .grid import BeamGrid


class Equilibrium:
    """The bordered nonlinear system of one time level and its SNES."""

    def __init__(self, grid: BeamGrid, compliance: float, tolerance: float, max_iterations: int = 10):
        self.grid = grid
        self.compliance = compliance
        m = grid.size
        # coefficients of the current time level, set by the time stepper
        self.bending = 1.0
        self.load_factor = 1.0
        self.q_known = np.zeros(m)
        self.stretch = 1.0
        self.shift = 0.0
        self.anchor = np.zeros(m)

        lap = grid.laplacian.tocoo()
        rows = np.concatenate([lap.row, np.arange(m), np.full(m, m), [m]])
        cols = np.concatenate([lap.col, np.full(m, m), np.arange(m), [m]])
        order = sp.coo_matrix((np.arange(len(rows), dtype=float), (rows, cols)),
                              shape=(m + 1, m + 1)).tocsr()
        self._indptr = order.indptr.astype(PETSc.IntType)
        self._indices = order.indices.astype(PETSc.IntType)
        self._to_csr = order.data.astype(int)  # triplet index of each CSR entry
        self._lap_values = lap.data
        self._lap_diagonal = np.flatnonzero(lap.row == lap.col)
        self._diagonal_rows = lap.row[self._lap_diagonal]
        self._nnz_lap = len(lap.data)
        self._triplets = np.empty(len(rows))

        self.matrix = PETSc.Mat().createAIJ(size=(m + 1, m + 1), comm=PETSc.COMM_SELF,
                                            csr=(self._indptr, self._indices,
                                                 np.zeros(len(rows))))
        self.matrix.setOption(PETSc.Mat.Option.NEW_NONZERO_ALLOCATION_ERR, True)
        self._x = self.matrix.createVecRight()
        self._r = self.matrix.createVecLeft()

        snes = PETSc.SNES().create(comm=PETSc.COMM_SELF)
        snes.setType(PETSc.SNES.Type.NEWTONLS)
        snes.setFunction(self._petsc_residual, self._r)
        snes.setJacobian(self._petsc_jacobian, self.matrix)
        snes.setTolerances(atol=tolerance, rtol=1e-13, stol=1e-14, max_it=max_iterations)
        ksp = snes.getKSP()
        ksp.setType(PETSc.KSP.Type.PREONLY)
        pc = ksp.getPC()
        pc.setType(PETSc.PC.Type.LU)
        pc.setFactorOrdering(PETSc.Mat.OrderingType.NATURAL)
        snes.setErrorIfNotConverged(False)
        # plain Newton: a failed solve must signal a fold, not be rescued by a line search
        prefix = f"viscogrow_beam_{id(self)}_"
        snes.setOptionsPrefix(prefix)
        PETSc.Options().setValue(prefix + "snes_linesearch_type", "basic")
        snes.setFromOptions()
        PETSc.Options().delValue(prefix + "snes_linesearch_type")
        self.snes = snes

    def residual(self, x: np.ndarray) -> np.ndarray:
        """Rows of eq. q-balance at the unknowns, then the constraint row."""
        theta, load = x[:-1], x[-1]
        out = np.empty_like(x)
        out[:-1] = (self.bending * (self.grid.laplacian @ theta)
                    - self.load_factor * load * np.sin(theta) + self.q_known)
        if self.shift:
            out[:-1] -= self.shift * (theta - self.anchor)
        out[-1] = load * self.compliance - 1.0 + self.stretch * (self.grid.weights @ np.cos(theta))
        return out

    def _jacobian_csr_values(self, x: np.ndarray) -> np.ndarray:
        theta, load = x[:-1], x[-1]
        m, n = self.grid.size, self._nnz_lap
        v = self._triplets
        v[:n] = self.bending * self._lap_values
        v[self._lap_diagonal] -= (self.load_factor * load * np.cos(theta[self._diagonal_rows])
                                  + self.shift)
        v[n:n + m] = -self.load_factor * np.sin(theta)
        v[n + m:n + 2 * m] = -self.stretch * self.grid.weights * np.sin(theta)
        v[-1] = self.compliance
        return v[self._to_csr]

    def _petsc_residual(self, snes, x, r):
        r.array = self.residual(x.array_r)

    def _petsc_jacobian(self, snes, x, jac, pre):
        jac.setValuesCSR(self._indptr, self._indices, self._jacobian_csr_values(x.array_r))
        jac.assemble()

    def solve(self, theta: np.ndarray, load: float):
        """Newton (SNES) from (theta, load). Returns (converged, theta, load, iterations)."""
        self._x.array[:-1] = theta
        self._x.array[-1] = load
        self.snes.solve(None, self._x)
        converged = self.snes.getConvergedReason() > 0
        x = self._x.array_r
        return converged, x[:-1].copy(), float(x[-1]), self.snes.getIterationNumber()
