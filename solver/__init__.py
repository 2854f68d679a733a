"""coroflow solver: a plain numerical library (no web, queue or database imports).

Sub-packages and modules, one idea each:

- :mod:`solver.spec`       the case specification (pydantic), shared by API, CLI and worker
- :mod:`solver.geometry`   analytical stenosis lumen profiles r(x), shared by 1D and 2D
- :mod:`solver.rheology`   generalized Newtonian viscosity models
- :mod:`solver.oned`       1D arterial network solver
- :mod:`solver.axisym`     2D axisymmetric Navier-Stokes solver of the lesion
- :mod:`solver.indices`    FFR, iFR, Pd/Pa, dPR and pressure drop from waveforms
- :mod:`solver.pipeline`   the case pipeline: 1D -> coupling -> 2D -> indices
- :mod:`solver.results`    the result objects the pipeline returns (the result contract)
- :mod:`solver.vocabulary` the names every layer shares (statuses, stages, units, ...)

SI units inside the solver; mmHg, ml/s and mm appear only at the edges (spec, results).
"""

from solver.vocabulary import SOLVER_VERSION

__version__ = SOLVER_VERSION
"""The package version (``pyproject.toml``), as the results and the API report it."""
