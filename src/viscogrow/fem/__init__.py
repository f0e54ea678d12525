"""Finite-element solver of the growing-Maxwell model (DOLFINx + PETSc).

    result = solve_fem(FEMProblem(mesh, facet_tags, names, material, growth_rate,
                                  {"wall_left": BoundaryCondition("frictionless"), ...},
                                  end_time=2.0, dt=0.01))
"""
import logging

from viscogrow.fem.problem import BoundaryCondition, FEMProblem, FEMResult
from viscogrow.fem.checkpoint import has_checkpoint
from viscogrow.fem.stepping import FEMDivergence, TimeStepper, solve_fem

# importing DOLFINx installs a root log handler, which prints the JIT's build steps at INFO
for _handler in logging.getLogger().handlers:
    _handler.setLevel(logging.WARNING)

__all__ = ["BoundaryCondition", "FEMDivergence", "FEMProblem", "FEMResult", "has_checkpoint",
           "TimeStepper", "solve_fem"]
