"""The pipeline's fast paths give the general paths' answers, bit for bit.

- ``conditioning(..., model=)``: the measure from a force model the ranking already built
  (any limits) equals the one conditioning builds itself; a model of another grasp or
  configuration is not used.
- ``cached_model``: the model ``force_model`` builds, the same object for the same grasp,
  configuration and limits, another for any other.
- ``refill`` (the rank stage's torque rows written into a kept problem): covered by
  ``tests/forces/test_refill.py``.

Families: bundled objects under random rigid motions and scales, every collision-free IK
configuration, two sets of limits.
"""

from __future__ import annotations

import numpy as np
import pytest

import graspopt as go
from graspopt.forces.model import force_model
from graspopt.withstand.conditioning import conditioning

from .families import moved_objects

H = go.MDH.thesis()
LIMITS = ({}, {"f_max": 9.0, "tau_max": 0.4, "mu": 0.6})


@pytest.fixture(scope="module")
def family():
    """(grasp, IK solutions) of a few objects, each turned, moved and scaled at random."""
    out = []
    for obj in moved_objects(30):
        g = go.select_grasp(obj)
        sols = go.solve_ik(H, g, obj=obj)
        if len(sols) > 1:
            out.append((g, sols))
    assert len(out) >= 3
    return out


def _same_conditioning(a, b):
    assert a.rcond == b.rcond and a.well_conditioned == b.well_conditioned
    assert a.through_axis == b.through_axis
    np.testing.assert_array_equal(a.singular_direction, b.singular_direction)
    np.testing.assert_array_equal(a.torque_per_newton, b.torque_per_newton)


@pytest.mark.parametrize("lim", LIMITS)
def test_conditioning_from_a_given_model(family, lim):
    for g, sols in family:
        for s in sols:
            _same_conditioning(conditioning(g, H, s, model=force_model(g, H, s, **lim)),
                               conditioning(g, H, s))


def test_conditioning_ignores_another_configurations_model(family):
    (g, sols), (g2, sols2) = family[0], family[1]
    ref = conditioning(g, H, sols[0])
    for other in (force_model(g, H, sols[1]), force_model(g2, H, sols2[0]), force_model(g)):
        _same_conditioning(conditioning(g, H, sols[0], model=other), ref)
    # the reference itself: the dimensionless [G; T] built here, independently
    c = g.points.mean(0)
    scale = float(np.mean(np.linalg.norm(g.points - c, axis=1)))
    s = sols[0]
    rows = np.zeros((6, 6))
    for j in range(3):
        for col, u in enumerate((g.normals[j], g.tangents[j])):
            p = g.points[j] - c
            rows[:3, 2 * j + col] = [u[0], u[1], (p[0] * u[1] - p[1] * u[0]) / scale]
            i = list(s.labeling).index(j)  # the finger on contact j
            f_palm = np.zeros((3, 2))
            f_palm[i] = s.rotation.T @ u
            rows[3 + i, 2 * j + col] = H.joint_torques(s.theta, s.alpha, f_palm)[i] \
                / H.crank_length
    sv = np.linalg.svd(rows, compute_uv=False)
    assert ref.rcond == pytest.approx(sv[-1] / sv[0], rel=1e-9)


def test_cached_model_is_force_model(family):
    from graspopt.forces.model_memo import cached_model

    for g, sols in family:
        for s in sols[:3]:
            for lim in LIMITS:
                m, ref = cached_model(g, H, s, **lim), force_model(g, H, s, **lim)
                assert cached_model(g, H, s, **lim) is m and m.ik is s and m.grasp is g
                for name in ("G", "T", "F", "G_local", "center"):
                    np.testing.assert_array_equal(getattr(m, name), getattr(ref, name))
                assert m.limits.f_max == ref.limits.f_max and m.length == ref.length
                np.testing.assert_array_equal(m.limits.mu, ref.limits.mu)
            assert cached_model(g, H, s) is not cached_model(g, H, s, f_max=9.0)
        assert cached_model(g, H, sols[0]) is not cached_model(g, H, sols[1])
        # the same angles in another IKSolution object: the same numbers, kept by value
        import dataclasses

        twin = dataclasses.replace(sols[0])
        np.testing.assert_array_equal(cached_model(g, H, twin).T, force_model(g, H, sols[0]).T)


def test_cached_model_derived_for_another_configuration(family):
    """Another configuration of a kept grasp (derived, not built): force_model's model
    field for field, another grasp's IK solution refused as force_model refuses it, and
    the torque map against the hand's own joint torques (an independent reference)."""
    from graspopt.errors import InvalidInputError
    from graspopt.forces.model_memo import cached_model

    for lim in LIMITS:
        for g, sols in family:
            g = go.Grasp(g.points, g.normals, mu=g.mu)  # a new grasp: nothing kept for it
            cached_model(g, H, sols[0], **lim)
            for s in sols[1:]:
                m, ref = cached_model(g, H, s, **lim), force_model(g, H, s, **lim)
                assert m.ik is s and m.hand is H and m.grasp is g
                for name in ("G", "T", "F", "G_local", "center"):
                    np.testing.assert_array_equal(getattr(m, name), getattr(ref, name))
                assert (m.length, m.levers, m.T_spatial) == (ref.length, None, None)
                assert (m.limits.f_min, m.limits.f_max, m.limits.tau_max) == (
                    ref.limits.f_min, ref.limits.f_max, ref.limits.tau_max)
                np.testing.assert_array_equal(m.limits.mu, ref.limits.mu)
                for i, j in enumerate(s.labeling):  # T x: the joint torques J_i . f
                    for c, u in enumerate((g.normals[j], g.tangents[j])):
                        f_palm = np.zeros((3, 2))
                        f_palm[i] = s.rotation.T @ u
                        want = H.joint_torques(s.theta, s.alpha, f_palm)[i]
                        assert abs(abs(m.T[i, 2 * j + c]) - abs(want)) <= 1e-12 * (
                            1 + abs(want))
    (g, sols), (_, sols2) = family[0], family[1]
    cached_model(g, H, sols[0])
    with pytest.raises(InvalidInputError, match="not a solution of this grasp"):
        cached_model(g, H, sols2[0])


def _same_matrix(a, b):
    for name in ("indptr", "indices", "data"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))


@pytest.mark.parametrize("planar", [False, True])
def test_torque_problem_is_from_blocks(family, planar, monkeypatch):
    """``task_torques``' problem stacked in one step is the problem ``from_blocks`` builds
    of the same blocks: matrix (pattern and values), right-hand side, cost, cones, rows and
    the dense copy (its zeros' signs too)."""
    from graspopt.forces import torques as tq
    from graspopt.solvers import ConicProblem

    seen = {}
    real = tq.stack

    def spy(q, P, eq, ineq, soc, name, sparse=True):
        seen["blocks"] = (q, P, eq, ineq, soc, name)
        return real(q, P, eq, ineq, soc, name, sparse=sparse)

    monkeypatch.setattr(tq, "stack", spy)
    rng = np.random.default_rng(7)
    for g, sols in family[:2]:
        m = force_model(g, H, sols[0], f_min=0.5)
        W = rng.normal(size=(int(rng.integers(1, 4)), 3 if planar else 6))
        tpl = tq._template(m, 3 if planar else 6)
        for factor in (2.0, None):
            new = tq._problem(tpl, tpl["fp"].local(W), factor)
            q, P, eq, ineq, soc, name = seen["blocks"]
            old = ConicProblem.from_blocks(q, P=P, eq=eq, ineq=ineq, soc=soc, name=name)
            _same_matrix(new.A, old.A)
            np.testing.assert_array_equal(new.b, old.b)
            np.testing.assert_array_equal(new.q, old.q)
            assert new.cones == old.cones and new.blocks == old.blocks
            assert (new.P is None) == (old.P is None) and (factor is None) == (new.P is None)
            if new.P is not None:
                _same_matrix(new.P, old.P)
            assert (new.A_dense is None) == (old.A_dense is None)
            if new.A_dense is not None:
                np.testing.assert_array_equal(np.signbit(new.A_dense), np.signbit(old.A_dense))
                np.testing.assert_array_equal(new.A_dense, old.A_dense)


def test_dense_P_checks_decide_as_before():
    """``P`` checked on its dense copy: symmetric and semidefinite ones taken, the others
    refused with their messages (reference: numpy's eigenvalues, built here)."""
    from graspopt.errors import InvalidProblemError
    from graspopt.solvers import Cones, ConicProblem

    rng = np.random.default_rng(3)
    for n in (1, 4, 9):
        B = rng.normal(size=(n, n))
        for P, ok in ((B @ B.T, True), (np.diag(rng.uniform(0, 2, n)), True),
                      (np.zeros((n, n)), True), (-(B @ B.T) - np.eye(n), False),
                      (B @ B.T + np.triu(np.ones((n, n)), 1), n == 1)):
            def make(P=P, n=n):
                return ConicProblem(q=np.zeros(n), A=np.eye(n), b=np.ones(n),
                                    cones=Cones(0, n), P=P)

            if ok:
                p = make()
                assert (p.P is None) == (not np.any(P))
                if p.P is not None:
                    np.testing.assert_array_equal(p.P.toarray(), P)
            else:
                sym = np.allclose(P, P.T)
                assert not sym or np.linalg.eigvalsh(P)[0] < 0
                with pytest.raises(InvalidProblemError,
                                   match="positive semidefinite" if sym else "symmetric"):
                    make()


def test_clarabel_upper_triangle_is_scipys():
    import scipy.sparse as sp

    from graspopt.solvers.backends.clarabel_ import _upper

    rng = np.random.default_rng(11)
    for n in (1, 2, 7, 40):
        for density in (0.0, 0.2, 1.0):
            B = rng.normal(size=(n, n)) * (rng.random((n, n)) < density)
            P = sp.csc_matrix(B + B.T)
            a, b = _upper(P), sp.triu(P, format="csc")
            _same_matrix(a, b)
            assert a.indices.dtype == b.indices.dtype and a.shape == b.shape
    # not canonical (unsorted, duplicates): scipy's own triu
    P = sp.csc_matrix((np.array([1.0, 2.0, 3.0]), np.array([1, 0, 0]), np.array([0, 0, 3])),
                      shape=(2, 2))
    assert not P.has_canonical_format
    np.testing.assert_array_equal(_upper(P).toarray(), sp.triu(P).toarray())


def test_local_wrench_fast_path_is_to_local_6d(family):
    """A 6-D wrench about the contacts' centroid, moments over the length: the re-solve's
    float arithmetic gives ``ForceModel.to_local_6d``'s numbers, zeros' signs included."""
    from graspopt.forces.problem import _local

    rng = np.random.default_rng(5)
    for g, _ in family:
        m = force_model(g)
        for _ in range(40):
            w = rng.normal(size=6) * rng.choice([0.0, 1.0, 1e-3, 1e3], 6)
            if rng.random() < 0.2:
                w = -0.0 * np.abs(w)
            ref = m.to_local_6d(w)
            ref[3:] /= m.length
            got = _local(m, w, 6)
            np.testing.assert_array_equal(got, ref)
            np.testing.assert_array_equal(np.signbit(got), np.signbit(ref))


@pytest.mark.parametrize(("dim", "objective", "cone"), [
    (6, "squeeze", "soc"), (6, "margin", "soc"), (6, "squeeze", "pyramid"),
    (3, "norm", "edges"), (3, "margin", "edges"), (3, "squeeze", "soc")])
def test_small_force_problems_are_the_sparse_conversions(family, dim, objective, cone):
    """A small force problem handed over dense (its zeros made positive) is the problem of
    its matrix converted to sparse: the same CSC arrays and a dense copy equal to the
    conversion's ``toarray()``, zeros' signs included."""
    import scipy.sparse as sp

    from graspopt.forces.problem import build
    from graspopt.solvers import ConicProblem

    for g, sols in family:
        for lim in LIMITS:
            m = force_model(g, H, sols[0], **lim)
            w = np.zeros(dim)
            w[-1 if dim == 3 else 2] = -1.5
            p = build(m, w, dim=dim, objective=objective, cone=cone).problem
            ref = ConicProblem(q=p.q, A=sp.csc_matrix(p.dense_A()), b=p.b, cones=p.cones,
                               P=p.P, name=p.name, blocks=p.blocks)
            _same_matrix(p.A, ref.A)
            assert p.A_dense is not None and ref.A_dense is not None
            np.testing.assert_array_equal(np.signbit(p.A_dense), np.signbit(ref.A_dense))
            np.testing.assert_array_equal(p.A_dense, ref.A_dense)


def test_csc_of_dense_is_scipys():
    import scipy.sparse as sp

    from graspopt.solvers.problem import csc_of_dense

    rng = np.random.default_rng(13)
    for m, n in ((1, 1), (4, 1), (1, 6), (27, 9), (60, 31), (0, 3), (3, 0)):
        for density in (0.0, 0.1, 0.6, 1.0):
            M = rng.normal(size=(m, n)) * (rng.random((m, n)) < density)
            M[rng.random((m, n)) < 0.1] = -0.0  # a negative zero is a zero
            a, b = csc_of_dense(M), sp.csc_matrix(M)
            _same_matrix(a, b)
            assert a.shape == b.shape and a.indices.dtype == b.indices.dtype
            assert a.indptr.dtype == b.indptr.dtype and a.has_canonical_format


def test_csc_with_data_is_a_copy_with_new_values():
    """``csc_with_data``: scipy's ``A.copy()`` with the values replaced (pattern, dtypes,
    flags, products), its index arrays its own; a wrong shape or dtype refused."""
    import scipy.sparse as sp

    from graspopt.errors import InvalidProblemError
    from graspopt.solvers.problem import csc_with_data

    rng = np.random.default_rng(17)
    for m, n, density in ((27, 9, 0.3), (6, 40, 0.5), (1, 1, 1.0), (5, 3, 0.0)):
        A = sp.csc_matrix(rng.normal(size=(m, n)) * (rng.random((m, n)) < density))
        data = rng.normal(size=A.nnz)
        ref = A.copy()
        ref.data[:] = data
        out = csc_with_data(A, data.copy())
        _same_matrix(out, ref)
        assert type(out) is type(ref) and out.shape == ref.shape and out.nnz == ref.nnz
        assert out.has_canonical_format and out.has_sorted_indices
        np.testing.assert_array_equal(out.toarray(), ref.toarray())
        x = rng.normal(size=n)
        np.testing.assert_array_equal(out @ x, ref @ x)
        assert out.indices is not A.indices and out.indptr is not A.indptr
    with pytest.raises(InvalidProblemError, match="data must have shape"):
        csc_with_data(A, np.zeros(A.nnz + 1))


def test_rank_measures_ties_lazily_and_chooses_as_measuring_all(monkeypatch):
    """The rank stage measures the ties of the least-torque unflagged configuration in
    the tie-break's order and stops at the first unflagged one: the choice of measuring
    every configuration (the reference below, written here), over random families of
    torques (many tied within 1e-6), flags, clearances and angles; never more measures."""
    from types import SimpleNamespace

    from graspopt.pipeline import rank_forces as rf
    from graspopt.pipeline import stages as st

    rng = np.random.default_rng(7)
    ctx = SimpleNamespace(wrenches=np.array([[0.0, 0.0, -3.0, 0.0, 0.0, 0.0]]), hand=H,
                          limits=go.forces.Limits(None, None, None, None), solver=None)
    for _ in range(300):
        n = int(rng.integers(1, 9))
        base = rng.choice([0.05, 0.2, 0.2000001, 1.0], size=n)
        tau = base * (1 + rng.choice([0.0, 1e-9, -1e-9, 3e-6], size=n))
        flag = rng.random(n) < rng.choice([0.0, 0.4, 0.8])
        clear = rng.choice([0.01, 0.02, 0.0200000001], size=n)
        theta = rng.choice([0.3, 0.7], size=(n, 3)) if rng.random() < 0.3 \
            else rng.uniform(-1, 1, (n, 3))
        sols = [SimpleNamespace(i=i, clearance=clear[i], theta=theta[i], labeling=(0, 1, 2))
                for i in range(n)]
        forces = {id(s): SimpleNamespace(feasible=True, torques=np.array([tau[s.i], 0, 0]))
                  for s in sols}
        measured = []

        def measure(self, ctx_, g, s, measured=measured, flag=flag):
            measured.append(s.i)
            return {"conditioning": SimpleNamespace(well_conditioned=not flag[s.i],
                                                    message="ill")}

        monkeypatch.setattr(rf, "prismatic", lambda c, g, w, s, b, lim, f=forces: f[id(s)])
        monkeypatch.setattr(st.RankByForces, "_measure", measure)
        monkeypatch.setattr(st, "DECIDE_WITHOUT_SOLVE", False)  # fakes: every one "solved"
        out, why = st.RankByForces()(ctx, st.State(None, ik_solutions=tuple(sols)))
        assert why == ""
        # the reference: every configuration measured
        pool = [i for i in range(n) if not flag[i]] or list(range(n))
        low = min(tau[i] for i in pool)
        tied = [i for i in pool if tau[i] <= low + 1e-6 * max(low, 1e-3)]
        best = min(tied, key=lambda i: (-round(clear[i], 6), tuple(np.round(theta[i], 6)), i))
        assert out.ik.i == best
        assert len(measured) == len(set(measured)) <= n
