"""Research tooling around the solver, not the production path (no web, queue or database).

- :mod:`research.seed_study`               the method paper's study (``coroflow study seed``)
- :mod:`research.seed_study_figures`       its figures (the paper's Figures 5, 8-11)
- :mod:`research.grid_studies`             its grid studies (Figures 3 and 6)
- :mod:`research.axisym_grid_study`        2D mesh-level study: observed order, GCI
- :mod:`research.axisym_validation_cases`  2D validation geometries and reference data

research may import :mod:`solver`; solver never imports research
(``tests/architecture/test_layers.py``).
"""
