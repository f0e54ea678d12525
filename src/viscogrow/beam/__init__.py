"""Growing viscoelastic beam, ``model: full``: theta(s, t) by PETSc SNES (SI ``sec:beam-numerics``)."""
from .parameters import BeamParameters
from .result import BeamResult
from .solver import BeamSolverError, solve_beam
from .sweep import solve_beam_sweep

__all__ = ["BeamParameters", "BeamResult", "BeamSolverError", "solve_beam", "solve_beam_sweep"]
