"""Two studies beyond the paper, run on Dask: ``python -m fsic_cosim.studies montecarlo`` (the
robustness of FSIC against the conventional DOB over a Monte Carlo sample of two-inertia
plants) and ``python -m fsic_cosim.studies tuning`` (a map of the impedance-shaping Q filter's
two tuning parameters). Each prints a table and writes CSV files and figures (PNG and SVG) to ``--out``. They need
the ``plot`` extra (matplotlib, scipy).
"""

from __future__ import annotations

from . import montecarlo, tuning
from .common import clopper_pearson

__all__ = ["clopper_pearson", "montecarlo", "tuning"]
