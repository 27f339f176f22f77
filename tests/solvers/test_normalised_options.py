"""The solver layer checks its options and data through the one normaliser
(``graspopt._normalise``, below the solver layer): each bad value raises the solver
layer's :class:`~graspopt.errors.InvalidProblemError` with a message naming the option,
and every good value of the family is taken as before."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from graspopt._normalise import as_array, as_count, as_scalar
from graspopt.errors import InvalidInputError, InvalidProblemError
from graspopt.solvers import Cones, ConicProblem, Status, prepare

LP = ConicProblem.from_blocks([1.0, 1.0], ineq=(-np.eye(2), np.zeros(2)))


@pytest.mark.parametrize("tol", ["1e-6", True, 1.0, [1e-6], np.float64(np.nan), -np.inf])
def test_a_bad_tol_names_tol(tol):
    with pytest.raises(InvalidProblemError, match="tol"):
        prepare(LP, "clarabel", tol=tol)


@pytest.mark.parametrize("tol", [1e-12, 1e-6, np.float32(1e-3), np.array(0.5), 1 - 1e-12])
def test_a_good_tol_is_taken(tol):
    assert prepare(LP, "clarabel", tol=tol).tol == pytest.approx(float(tol))


@pytest.mark.parametrize("max_iter", [-5, 0, 2.5, "100", True, None])
def test_osqp_max_iter_that_graspopt_shares_out_is_checked(max_iter):
    with pytest.raises(InvalidProblemError, match="max_iter"):
        prepare(LP, "osqp", max_iter=max_iter)


@pytest.mark.parametrize("max_iter", [4000, 4000.0, np.int64(200000)])
def test_osqp_max_iter_is_taken_as_a_whole_number(max_iter):
    r = prepare(LP, "osqp", max_iter=max_iter).solve()
    assert r.status is Status.OPTIMAL
    np.testing.assert_allclose(r.x, [0.0, 0.0], atol=1e-6)


@pytest.mark.parametrize(("kwargs", "name"), [
    ({"zero": -1}, "Cones.zero"), ({"nonneg": True}, "Cones.nonneg"),
    ({"zero": "2"}, "Cones.zero"), ({"nonneg": np.nan}, "Cones.nonneg"),
    ({"soc": (3, 0)}, r"Cones.soc\[1\]"), ({"soc": (2.5,)}, r"Cones.soc\[0\]"),
    ({"soc": 3}, "Cones.soc"),
])
def test_a_bad_cone_size_names_its_field(kwargs, name):
    with pytest.raises(InvalidProblemError, match=name):
        Cones(**kwargs)


def test_cone_sizes_of_every_integer_type_are_ints():
    for c in (Cones(zero=np.int64(2), nonneg=np.uint8(1), soc=(np.int32(3), 4.0)),
              Cones(zero=2.0, nonneg=1, soc=[3, np.int16(4)])):
        assert (c.zero, c.nonneg, c.soc) == (2, 1, (3, 4))
        assert all(type(v) is int for v in (c.zero, c.nonneg, *c.soc))


@pytest.mark.parametrize(("field", "value"), [
    ("q", ["a", "b"]), ("q", [1j, 0.0]), ("q", [np.inf, 0.0]), ("q", [[1.0], [2.0, 3.0]]),
    ("b", ["0", "0"]), ("b", [0.0, np.nan]),
    ("A", np.array([[1.0, 0.0], [0.0, np.nan]])), ("A", sp.csc_matrix(np.eye(2) * 1j)),
    ("A", sp.csc_matrix(np.diag([1.0, np.inf]))), ("P", [[1.0, 0.0], [0.0, "x"]]),
])
def test_bad_problem_data_name_the_field(field, value):
    data = {"q": [1.0, 1.0], "A": -np.eye(2), "b": [0.0, 0.0], "cones": Cones(nonneg=2)}
    data[field] = value
    with pytest.raises(InvalidProblemError, match=field):
        ConicProblem(**data)


def test_cones_must_be_cones():
    with pytest.raises(InvalidProblemError, match="cones"):
        ConicProblem(q=[1.0], A=[[1.0]], b=[0.0], cones=(0, 1, ()))


@pytest.mark.parametrize("check", [
    lambda e: as_scalar("x", "1", error=e), lambda e: as_count("x", 2.5, error=e),
    lambda e: as_array("x", [np.nan], error=e), lambda e: as_scalar("x", 1.0, high=1.0,
                                                                     strict_high=True, error=e),
])
def test_the_normaliser_raises_the_error_asked_for(check):
    with pytest.raises(InvalidProblemError, match="x"):
        check(InvalidProblemError)
    with pytest.raises(InvalidInputError, match="x") as info:
        check(InvalidInputError)
    assert type(info.value) is InvalidInputError


@pytest.mark.parametrize(("high", "strict", "ok"), [(1.0, False, True), (1.0, True, False),
                                                    (1.5, True, True), (0.5, False, False)])
def test_strict_high_refuses_the_bound_itself(high, strict, ok):
    if ok:
        assert as_scalar("x", 1.0, high=high, strict_high=strict) == 1.0
    else:
        with pytest.raises(InvalidInputError, match="x must be <"):
            as_scalar("x", 1.0, high=high, strict_high=strict)
