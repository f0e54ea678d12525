"""A mesh that moves with the material (``FEMProblem.mesh_motion = "lagrangian"``).

The forms (``forms.py``) are written on the current configuration; on a mesh whose
nodes move with velocity w they are the arbitrary Lagrangian-Eulerian (ALE) form:
the time derivative of a dof is taken along its node's path, so the transport term
v.grad S becomes (v - w).grad S, and so do the upwind fluxes (v - w).n. Here the
nodes follow the material: with BDF weights alpha and the nodes' velocity u,

    x^{n+1} = (dt u - alpha_1 x^n - alpha_2 x^{n-1}) / alpha_0,

so the BDF derivative of the node positions is u, and u is the mesh velocity w of
the forms (linear on each straight-sided cell). Each step is a fixed point in u:
u_0 extrapolates the nodes' velocities from the last two levels, every solve on the
mesh x^{n+1}(u_k) gives v^{n+1}, and u_{k+1} = u_k + omega_k (v^{n+1} - u_k) at the
nodes, until the nodes move by less than ``tolerance`` times the step's largest motion
dt max |u| (or stall below a thousand times that: the Newton solves' round-off). The plain
iteration (omega = 1) contracts by ~ dt lambda, lambda the rate at which the velocity
answers a displacement (the wrinkle's own growth rate: 0.2-0.3 per iteration at
dt = 0.05 in a buckling layer); Aitken's dynamic relaxation (Irons & Tuck 1969, as in
partitioned fluid-structure solvers), omega_k = -omega_{k-1} r_{k-1}.(r_k - r_{k-1}) /
|r_k - r_{k-1}|^2 with r_k = v^{n+1} - u_k, removes that slow direction. Then w = v at
the nodes: a free surface is a material line, to the order of the time scheme, and
(v - w) is the P2 velocity's deviation from its P1 interpolant.

The quality of the moving cells is reported as the smallest shape measure
q = 4 sqrt(3) A / (l_1^2 + l_2^2 + l_3^2) over the cells (1 for an equilateral
triangle, 0.87 for the halves of a square, -> 0 as a cell degenerates). Nothing
remeshes: a geometry that stretches the cells anisotropically (a thickening layer)
needs cells that start as flat as they end tall (``geometry.layer_mesh``).
"""
from __future__ import annotations

import math

import numpy as np
from dolfinx import fem
from mpi4py import MPI

from viscogrow import compat
from viscogrow.fem.spaces import VELOCITY


class LagrangianMotion:
    """The node positions at the levels t_n (``old``) and t_{n-1} (``older``), the mesh
    velocity w (a P1 vector Function, for the forms) and the fixed point of a step."""

    def __init__(self, mesh, W, tolerance: float = 1e-9, max_iterations: int = 20):
        self.mesh = mesh
        self.tolerance, self.max_iterations = tolerance, max_iterations
        if mesh.geometry.cmap.degree != 1:
            raise ValueError("a Lagrangian mesh needs straight-sided cells (mesh order 1)")
        dim = mesh.geometry.dim
        velocity_space, velocity_dofs = W.sub(VELOCITY).collapse()
        velocity_dofs = np.asarray(velocity_dofs)
        vertex = compat.vertex_dofs(mesh, velocity_space)
        # the mixed-space dof of each node's velocity components
        self.node_dofs = velocity_dofs[(dim * vertex[:, None] + np.arange(dim)).ravel()
                                       ].reshape(-1, dim)
        space = compat.function_space(mesh, compat.element(mesh, "Lagrange", 1, (dim,)))
        self.velocity = fem.Function(space, name="mesh_velocity")
        self.displacement = fem.Function(space, name="displacement")
        self.space_dofs = compat.vertex_dofs(mesh, space)
        self.reference = self.positions.copy()
        self.old, self.older = self.positions.copy(), self.positions.copy()
        self.cells = np.asarray(compat.cell_nodes(mesh))[
            :mesh.topology.index_map(mesh.topology.dim).size_local]

    @property
    def positions(self) -> np.ndarray:
        return self.mesh.geometry.x[:, :self.mesh.geometry.dim]

    def node_velocity(self, array: np.ndarray) -> np.ndarray:
        """The velocity at the nodes of a mixed-space array."""
        return array[self.node_dofs]

    def place(self, node_velocity: np.ndarray, dt: float, alpha) -> float:
        """Move the nodes to x^{n+1}(u) and set w = u; returns how far they moved
        from where they were."""
        a0, a1, a2 = (float(a.value) for a in alpha)
        new = (dt * node_velocity - a1 * self.old - a2 * self.older) / a0
        moved = np.max(np.abs(new - self.positions), initial=0.0)
        self.mesh.geometry.x[:, :new.shape[1]] = new
        self._set(self.velocity, node_velocity)
        return self.mesh.comm.allreduce(moved, op=MPI.MAX)

    def _set(self, function: fem.Function, node_values: np.ndarray) -> None:
        values = function.x.array.reshape(-1, node_values.shape[1])
        values[self.space_dofs] = node_values
        function.x.scatter_forward()

    def follow(self, solve, w: fem.Function, predicted: np.ndarray, dt: float, alpha):
        """Solve on the mesh that moves with the solution's own velocity (module
        docstring), starting from the node velocities ``predicted``; returns the summed
        (Newton, Krylov) iterations."""
        velocity, total = predicted, (0, 0)
        relaxation, last_residual, last_moved = 1.0, None, math.inf
        step = dt * self.mesh.comm.allreduce(np.max(np.abs(predicted), initial=0.0), op=MPI.MAX)
        for _ in range(self.max_iterations):
            moved = self.place(velocity, dt, alpha)
            total = tuple(a + b for a, b in zip(total, solve()))
            # converged, or stalled at the solver's round-off (far below what matters)
            if moved <= self.tolerance * step or (moved > 0.5 * last_moved
                                                  and moved <= 1e3 * self.tolerance * step):
                return total
            last_moved = moved
            residual = self.node_velocity(w.x.array) - velocity
            if last_residual is not None:
                change = residual - last_residual
                relaxation *= -self._dot(last_residual, change) / self._dot(change, change)
            velocity, last_residual = velocity + relaxation * residual, residual
        raise RuntimeError(f"the mesh did not follow the material in {self.max_iterations} "
                           f"solves (last move {moved:.3g})")

    def _dot(self, a: np.ndarray, b: np.ndarray) -> float:
        # ghost nodes count on every rank that holds them: a weight, the same on all ranks
        return self.mesh.comm.allreduce(float(np.sum(a * b)), op=MPI.SUM)

    def shift(self) -> None:
        """After an accepted step: the current nodes become the level t_n."""
        self.older[:] = self.old
        self.old[:] = self.positions

    def current_displacement(self) -> fem.Function:
        """x - x(0) at the nodes, for the field output."""
        self._set(self.displacement, self.positions - self.reference)
        return self.displacement

    def quality(self) -> float:
        """The smallest shape measure q of the owned cells (module docstring)."""
        corners = self.positions[self.cells]  # (cells, 3, dim)
        edges = corners - np.roll(corners, 1, axis=1)
        area = 0.5 * np.abs(edges[:, 0, 0] * edges[:, 1, 1] - edges[:, 0, 1] * edges[:, 1, 0])
        q = 4 * math.sqrt(3) * area / np.sum(edges**2, axis=(1, 2))
        return self.mesh.comm.allreduce(np.min(q, initial=1.0), op=MPI.MIN)

    def state(self) -> dict:
        return {"old": self.old.copy(), "older": self.older.copy()}

    def restore(self, state: dict) -> None:
        self.old[:], self.older[:] = state["old"], state["older"]
