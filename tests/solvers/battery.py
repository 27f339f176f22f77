"""Known-answer LPs, QPs and SOCPs shared by the solver tests (and benchmarks)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspopt.solvers import ConicProblem, Status


@dataclass(frozen=True)
class Case:
    name: str
    problem: ConicProblem
    status: Status
    x: np.ndarray | None = None  # None: solution not unique, check objective only
    objective: float | None = None


def _cases() -> list[Case]:
    cs: list[Case] = []
    # LPs -----------------------------------------------------------------
    cs.append(Case("lp_vertex", ConicProblem.from_blocks(
        [-1.0, -1.0], ineq=([[1, 2], [3, 1], [-1, 0], [0, -1]], [4, 6, 0, 0])),
        Status.OPTIMAL, np.array([1.6, 1.2]), -2.8))
    cs.append(Case("lp_simplex_eq", ConicProblem.from_blocks(
        [1.0, 2.0, 3.0], eq=([[1, 1, 1]], [1]), ineq=(-np.eye(3), np.zeros(3))),
        Status.OPTIMAL, np.array([1.0, 0.0, 0.0]), 1.0))
    cs.append(Case("lp_degenerate", ConicProblem.from_blocks(
        [1.0, 1.0], ineq=([[-1, 0], [0, -1], [-1, -1], [-2, -1]], [0, 0, 0, 0])),
        Status.OPTIMAL, np.array([0.0, 0.0]), 0.0))
    cs.append(Case("lp_nonunique", ConicProblem.from_blocks(
        [1.0, 0.0], ineq=(np.vstack([np.eye(2), -np.eye(2)]), [1, 1, 0, 0])),
        Status.OPTIMAL, None, 0.0))
    cs.append(Case("lp_infeasible", ConicProblem.from_blocks(
        [1.0], ineq=([[1.0], [-1.0]], [-1.0, 0.0])), Status.INFEASIBLE))
    cs.append(Case("lp_unbounded", ConicProblem.from_blocks(
        [-1.0, 0.0], ineq=([[-1.0, 0.0], [0.0, -1.0], [0.0, 1.0]], [0.0, 0.0, 1.0])),
        Status.UNBOUNDED))
    # QPs -----------------------------------------------------------------
    cs.append(Case("qp_active", ConicProblem.from_blocks(
        [-1.0, -1.0], P=np.eye(2), ineq=([[1, 1]], [1])),
        Status.OPTIMAL, np.array([0.5, 0.5]), -0.75))
    cs.append(Case("qp_eq", ConicProblem.from_blocks(
        [0.0, 0.0], P=2 * np.eye(2), eq=([[1, 1]], [1])),
        Status.OPTIMAL, np.array([0.5, 0.5]), 0.5))
    cs.append(Case("qp_inactive", ConicProblem.from_blocks(
        [-1.0, 2.0], P=np.array([[2.0, 0.5], [0.5, 1.0]]), ineq=([[1, 0], [0, 1]], [10, 10])),
        Status.OPTIMAL, np.linalg.solve([[2.0, 0.5], [0.5, 1.0]], [1.0, -2.0]), None))
    cs.append(Case("qp_infeasible", ConicProblem.from_blocks(
        [0.0, 0.0], P=np.eye(2), eq=([[1, 1]], [1]), ineq=([[-1, 0], [0, -1]], [-1, -1])),
        Status.INFEASIBLE))
    cs.append(Case("qp_unbounded", ConicProblem.from_blocks(
        [0.0, -1.0], P=np.diag([1.0, 0.0]), ineq=([[0.0, -1.0]], [0.0])), Status.UNBOUNDED))
    # SOCPs ---------------------------------------------------------------
    s2 = 1 / np.sqrt(2)
    cs.append(Case("socp_disc", ConicProblem.from_blocks(
        [-1.0, -1.0], soc=[([[0, 0], [-1, 0], [0, -1]], [1, 0, 0])]),
        Status.OPTIMAL, np.array([s2, s2]), -np.sqrt(2)))
    # min t s.t. ||(x - 1, y - 2)|| <= t, x + y = 0
    cs.append(Case("socp_distance", ConicProblem.from_blocks(
        [0.0, 0.0, 1.0], eq=([[1, 1, 0]], [0]),
        soc=[([[0, 0, -1], [-1, 0, 0], [0, -1, 0]], [0, -1, -2])]),
        Status.OPTIMAL, np.array([-0.5, 0.5, 3 * s2]), 3 * s2))
    # two cones and a quadratic cost: min 1/2|x|^2 - 3 x0 s.t. |x| <= 1, |x0 - 2| <= 1.5
    cs.append(Case("socp_qp_cost", ConicProblem.from_blocks(
        [-3.0, 0.0], P=np.eye(2),
        soc=[([[0, 0], [-1, 0], [0, -1]], [1, 0, 0]), ([[0, 0], [-1, 0]], [1.5, -2.0])]),
        Status.OPTIMAL, np.array([1.0, 0.0]), -2.5))
    cs.append(Case("socp_infeasible", ConicProblem.from_blocks(
        [1.0, 0.0], ineq=([[-1.0, 0.0]], [-2.0]), soc=[([[0, 0], [-1, 0], [0, -1]], [1, 0, 0])]),
        Status.INFEASIBLE))
    return cs


CASES = _cases()
