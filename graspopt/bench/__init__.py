"""Batch benchmarks of solvers and formulations on object libraries."""

from .report import shifted_geomean, write_report
from .runner import read_rows, run_benchmark
from .sets import SETS, Problem, load_set
from .stages import FIELDS, STAGES, run_problem

__all__ = ["FIELDS", "SETS", "STAGES", "Problem", "load_set", "read_rows", "run_benchmark",
           "run_problem", "shifted_geomean", "write_report"]
