"""The ``coroflow`` command line: the composition root, above solver, app, worker and research.

Each command lives in its own module and is imported only when it is run
(:class:`cli.main.LazyGroup`), so ``coroflow --help`` loads none of numpy, scipy,
numba, matplotlib, fastapi or celery:

- :mod:`cli.main`         the root group and its lazy command map
- :mod:`cli.network`      ``network`` (1D network solver)
- :mod:`cli.axisym`       ``axisym steady | transient`` (2D lesion solver)
- :mod:`cli.axisym_grid`  ``axisym grid-study``
- :mod:`cli.estimate`     ``estimate`` (the clinical pipeline)
- :mod:`cli.study`        ``study`` (research parameter studies)
- :mod:`cli.service`      ``serve``, ``worker``, ``migrate``, ``requeue``, ``keys``
"""
