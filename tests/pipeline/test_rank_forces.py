"""The rank stage's configurations decided without a solve (:mod:`graspopt.pipeline.rank_forces`)
give the answer of solving every one, bit for bit: the chosen configuration, its forces
and its measures; with the shortcut refused at every step (the fallback) too. Families:
bundled objects with several IK configurations, turned, moved and scaled at random, under
the lift task (a load out of the grasp plane: the locally prismatic analysis)."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

import graspopt as go
from graspopt.pipeline import rank_forces as rf
from graspopt.pipeline import stages as st
from graspopt.pipeline.run import _context

from ..families import moved_objects

ROOT = Path(__file__).resolve().parents[2]
TASK = ROOT / "problems/tasks/lift_300g.json"


@pytest.fixture(scope="module")
def cases():
    """(context, state after the IK) of each object of two random families."""
    out = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for seed in (3, 11):
            for obj in moved_objects(seed):
                ctx, mu = _context(obj, TASK, None, None, None, None)
                s, why = st.SolveIK()(ctx, st.State(go.select_grasp(ctx.obj, mu=mu)))
                if not why and len(s.ik_solutions) > 1:
                    out.append((ctx, s))
    assert len(out) >= 5
    return out


def _ranked(ctx, s, monkeypatch, shortcut, solves):
    monkeypatch.setattr(st, "DECIDE_WITHOUT_SOLVE", shortcut)
    real = rf.prismatic

    def counting(*a):
        solves.append(a[3])
        return real(*a)

    monkeypatch.setattr(rf, "prismatic", counting)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out, why = st.RankByForces()(ctx, s)
    monkeypatch.setattr(rf, "prismatic", real)
    return out, why


def _same(a, b):
    assert a.ik is b.ik
    for name in ("forces", "torques", "normal", "tangential", "cone_margin", "angle",
                 "torque_margin"):
        np.testing.assert_array_equal(getattr(a.forces, name), getattr(b.forces, name))
    assert (a.forces.objective, a.forces.status, a.forces.message) == (
        b.forces.objective, b.forces.status, b.forces.message)
    np.testing.assert_array_equal(a.forces.solver_result.x, b.forces.solver_result.x)
    assert a.conditioning.rcond == b.conditioning.rcond
    assert [t.finger for t in a.touches] == [t.finger for t in b.touches]


def test_deferred_configurations_choose_as_solving_all(cases, monkeypatch):
    fewer = 0
    for ctx, s in cases:
        full, quick = [], []
        ref, why = _ranked(ctx, s, monkeypatch, False, full)
        out, why2 = _ranked(ctx, s, monkeypatch, True, quick)
        assert why == why2 == ""
        _same(out, ref)
        assert len(full) == min(len(s.ik_solutions), st.MAX_RANKED)
        fewer += len(quick) < len(full)
    assert fewer >= len(cases) // 2  # the shortcut saves solves on most of them


def test_refused_shortcut_falls_back_to_solving_all(cases, monkeypatch):
    monkeypatch.setattr(rf, "EDGE_MARGIN", 1.0)  # every deferral near the window's edge
    for ctx, s in cases[:3]:
        full, quick = [], []
        ref, _ = _ranked(ctx, s, monkeypatch, False, full)
        out, _ = _ranked(ctx, s, monkeypatch, True, quick)
        _same(out, ref)
        assert len(quick) == len(full)  # the second pass solves only the ones not solved


def test_deferral_needs_slack_torque_rows(cases):
    """A configuration is deferred only where the solved forces leave every joint the
    slack (at the default limit and at one the first configuration's forces just miss
    it), and the first configuration is always solved."""
    for ctx, s in cases[:4]:
        sols = s.ik_solutions[: st.MAX_RANKED]
        w = ctx.wrenches[0]
        items = rf.configuration_forces(ctx, s.grasp, w, sols, "qp", {}, True, rf.RankMemo())
        peak0 = items[0][2]
        f_max = go.forces.model.default_f_max(ctx.hand)  # kept: it follows tau_max
        for lim in ({}, {"tau_max": peak0 / (1 - rf.TORQUE_SLACK / 2), "f_max": f_max}):
            items = rf.configuration_forces(ctx, s.grasp, w, sols, "qp", lim, True,
                                            rf.RankMemo())
            tmax = lim.get("tau_max", ctx.hand.torque_limit)
            assert not isinstance(items[0][1], rf.Deferred)
            for _, d, peak in items:
                if isinstance(d, rf.Deferred):
                    assert peak <= (1 - rf.TORQUE_SLACK) * tmax
            if lim:  # the first one's forces miss the slack: they defer nothing
                solved = [i for i, (_, d, _) in enumerate(items)
                          if not isinstance(d, rf.Deferred)]
                assert solved[:2] == [0, 1] or len(solved) == len(items)


def test_settle_refuses_a_choice_a_deferral_may_have_changed(monkeypatch):
    """``settle`` on hand-made rankings: a deferred torque at the tie window's edge, or a
    probe whose own torque is off its deferred one, refuses (None); otherwise the chosen
    configuration's own forces (the probe's solve when it was deferred)."""
    from types import SimpleNamespace

    def solved(peak):
        return SimpleNamespace(feasible=True, torques=np.array([peak, 0.0, 0.0]))

    def row(i, peak, deferred):
        d = rf.Deferred(np.array([peak, 0.0, 0.0])) if deferred else solved(peak)
        return ((False, 0.0, peak), SimpleNamespace(i=i), d, peak, {})

    own = {}
    monkeypatch.setattr(rf, "prismatic", lambda c, g, w, s, b, lim: own[s.i])
    low = 0.5
    edge = low * (1 + rf.TIE)
    for near in (edge, edge * (1 + 0.5 * rf.EDGE_MARGIN), edge * (1 - 0.9 * rf.EDGE_MARGIN)):
        ranked = [row(0, low, False), row(1, near, True)]
        assert rf.settle(None, None, None, ranked, ranked[0], rf.RankMemo(), {}) is None
    ranked = [row(0, low, False), row(1, low, True), row(2, 0.7, True)]
    for off, ok in ((0.0, True), (0.4 * rf.EDGE_MARGIN, True), (0.6 * rf.EDGE_MARGIN, False)):
        own[1] = solved(low * (1 + off))  # the probe: the deferred one nearest the least
        got = rf.settle(None, None, None, ranked, ranked[0], rf.RankMemo(), {})
        assert (got is ranked[0][2]) if ok else got is None
        own[1] = solved(low * (1 + off))
        # the chosen one deferred
        got = rf.settle(None, None, None, ranked, ranked[1], rf.RankMemo(), {})
        assert (got is own[1]) if ok else got is None
    ranked = [row(0, low, False), row(1, 0.6, False)]
    assert rf.settle(None, None, None, ranked, ranked[1], rf.RankMemo(), {}) is ranked[1][2]
