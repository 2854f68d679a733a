"""1D arterial network model: data (network), numerics (solver), waveforms (CLI: cli.network)."""

from solver.oned.errors import (
    DivergedError,
    MeshError,
    NetworkError,
    NotPeriodicError,
    SolverError,
)
from solver.oned.hyperaemia import apply_hyperaemia
from solver.oned.network_file import default_network, load_network
from solver.oned.settings import OneDSettings
from solver.oned.solver import OneDSolution, solve_network

__all__ = [
    "DivergedError",
    "MeshError",
    "NetworkError",
    "NotPeriodicError",
    "OneDSettings",
    "OneDSolution",
    "SolverError",
    "apply_hyperaemia",
    "default_network",
    "load_network",
    "solve_network",
]
