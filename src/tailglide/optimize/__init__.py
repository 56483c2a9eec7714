"""Coupled optimisation of the tail's shape (and release) for range (paper's Sections 3.4, 4.3).

:mod:`~tailglide.optimize.search` holds the search methods (the paper's grid, differential
evolution), :mod:`~tailglide.optimize.problem` the evaluation of designs (eq 11 with eq 5's
constraints), :mod:`~tailglide.optimize.run` the orchestration (surrogate, Dask, resume,
re-check) and :mod:`~tailglide.optimize.figures` the figures.
"""

from tailglide.optimize.problem import DesignProblem, evaluate_designs
from tailglide.optimize.run import run_optimization
from tailglide.optimize.search import differential_evolution_search, grid_search

__all__ = ["DesignProblem", "evaluate_designs", "run_optimization", "differential_evolution_search", "grid_search"]
