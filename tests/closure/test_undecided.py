"""Closure LPs a backend may stop on without deciding: fewer generators than the wrench
space's dimension plus one (never closed), answered for every installed LP backend.

The reference is scipy's own ``linprog`` (its bundled HiGHS, no graspopt code) on the
LP written out here, and the certificate is checked by hand (``A'y = 0``, ``b'y < 0``).
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.optimize import linprog

import graspopt as go
from graspopt.closure import build_closure_lp, closure_from_wrenches, force_closure
from graspopt.solvers import available_solvers

LP_SOLVERS = available_solvers("lp")


def _reference(W: np.ndarray) -> float:
    """d* of max d s.t. W lambda = 0, 1'lambda = 1, lambda_i >= d, d <= 1 (-inf when
    infeasible), by scipy's linprog."""
    dim, g = W.shape
    A_eq = np.r_[np.c_[W, np.zeros(dim)], [np.r_[np.ones(g), 0.0]]]
    A_ub = np.r_[np.c_[-np.eye(g), np.ones(g)], [np.r_[np.zeros(g), 1.0]]]
    r = linprog(np.r_[np.zeros(g), -1.0], A_ub=A_ub, b_ub=np.r_[np.zeros(g), 1.0],
                A_eq=A_eq, b_eq=np.r_[np.zeros(dim), 1.0], bounds=(None, None),
                method="highs-ds")
    assert r.status in (0, 2), r.message
    return -np.inf if r.status == 2 else -float(r.fun)


def _family(seed: int) -> list[np.ndarray]:
    """Generators (dim, g), g <= dim: generic (the LP infeasible), with a given
    combination lambda0 (sum 1, mixed signs or positive) in W's kernel (feasible, lambda
    fixed by the equalities), and degenerate: a repeated column (a doubled contact), a
    zero column, a column's opposite twice (v, v, -v: feasible, lambda not fixed)."""
    rng = np.random.default_rng(seed)
    out = []
    for dim in (3, 6):
        for g in range(1, dim + 1):
            out.append(rng.normal(size=(dim, g)))
            if g >= 2:
                for lam in (rng.normal(size=g), rng.uniform(0.1, 1.0, size=g)):
                    lam = lam / lam.sum()
                    W = rng.normal(size=(dim, g))
                    out.append(W - np.outer(W @ lam, lam) / (lam @ lam))
                base = rng.normal(size=(dim, g - 1))
                out.append(np.c_[base, 2.0 * base[:, :1]])
                out.append(np.c_[np.zeros((dim, 1)), base])
            if g >= 3:
                v = rng.normal(size=(dim, 1))
                out.append(np.c_[v, v, -v, rng.normal(size=(dim, g - 3))])
    return out


# the two frictionless contacts hypothesis drew (tests/closure/test_exact.py): clarabel
# stopped at MaxIterations, HiGHS and the exact path said "not closed"
DRAWN = np.array([[0.7778736, -0.30138709], [0.62842076, -0.95350187],
                  [0.38836744, -0.18519335]])


def _check(W: np.ndarray, solver: str) -> None:
    ref = _reference(W)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = closure_from_wrenches(W, solver=solver)
    assert not r.closed
    assert r.rank == np.linalg.matrix_rank(W)
    if np.isinf(ref):
        assert r.margin == -np.inf
        y = r.certificate
        p = build_closure_lp(W)
        A = p.A.toarray()
        y = y / np.abs(y).max()
        # first-order backends' own rays (osqp) are good to about 1e-8 relative
        assert np.abs(A.T @ y).max() <= 1e-6 * (np.abs(A).T @ np.abs(y)).max()
        assert p.b @ y < -1e-6
        assert (y[p.rows("ineq")] >= 0).all()
    else:
        assert r.margin == pytest.approx(min(ref, 0.0), abs=1e-5, rel=1e-5)


@pytest.mark.parametrize("solver", LP_SOLVERS)
def test_the_drawn_two_contacts_are_answered(solver):
    _check(DRAWN, solver)


@pytest.mark.parametrize("solver", LP_SOLVERS)
def test_fewer_generators_than_dim_plus_one_are_answered(solver):
    for W in _family(7):
        _check(W, solver)


def test_the_drawn_grasp_through_force_closure():
    """The hypothesis example as a grasp (contacts on the normals' perpendiculars, unit
    torque scale): every LP backend says "not closed", margin -inf, the exact path too."""
    n = DRAWN[:2].T
    p = DRAWN[2][:, None] * np.c_[n[:, 1], -n[:, 0]]
    g = go.Grasp(p, n, model="frictionless", origin=[0.0, 0.0], torque_scale=1.0)
    assert np.allclose(g.primitive_wrenches(scaled=True), DRAWN, atol=1e-8)
    for solver in [None, *LP_SOLVERS]:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            r = force_closure(g, solver=solver)
        assert not r.closed and r.margin == -np.inf and r.rank == 2


def test_a_decided_lp_keeps_the_backends_answer():
    """A backend that decides is not second-guessed: its own result and certificate."""
    r = closure_from_wrenches(DRAWN, solver="highs")
    assert r.solver_result.status == "infeasible"
    assert r.certificate is r.solver_result.certificate


def test_an_inaccurate_point_that_breaks_the_lp_is_never_its_answer(monkeypatch):
    """A backend's OPTIMAL_INACCURATE whose point violates the LP (every entry 0.2 here:
    its margin would read "closed, 0.2") decides nothing: the equalities fix lambda (4
    generators in 3-D), so the answer is that lambda's margin, the reference's; with
    lambda not fixed (5 generators) it is a SolverError, never the point's margin."""
    import dataclasses

    from graspopt.closure import closure as C
    from graspopt.solvers import Status

    real = C.solve

    def inaccurate(problem, solver=None):
        r = real(problem, solver=solver)
        return dataclasses.replace(r, status=Status.OPTIMAL_INACCURATE,
                                   x=np.full_like(np.asarray(r.x, dtype=float), 0.2))

    monkeypatch.setattr(C, "solve", inaccurate)
    W = np.array([[1.0, 0.0, -1.0, 0.5], [0.0, 1.0, 0.0, -1.0], [0.3, 0.0, 0.2, 0.1]])
    got = closure_from_wrenches(W, solver="clarabel")
    lam = np.linalg.solve(np.r_[W, np.ones((1, 4))], np.r_[np.zeros(3), 1.0])
    assert not got.closed and got.margin == pytest.approx(min(lam.min(), 1.0), abs=1e-9)
    assert got.margin == pytest.approx(_reference(W), abs=1e-7)
    W5 = np.c_[W, [0.2, 0.3, -0.4]]
    with pytest.raises(go.SolverError, match="try another solver"):
        closure_from_wrenches(W5, solver="clarabel")
