"""Statuses compare equal to their strings (earlier versions reported strings)."""

import numpy as np

import graspopt as go
from graspopt.solvers import Status


def test_status_members_equal_their_values():
    for s in Status:
        assert s == s.value and Status(s.value) is s
    assert Status.OPTIMAL != "infeasible"


def test_force_status_compares_with_strings():
    obj = go.as_object(np.array([[0.0, 0.0], [0.08, 0.0], [0.0, 0.06]]))
    g = go.select_grasp(obj, mu=0.5)
    d = go.distribute_forces(g, [0.0, -1.0, 0.0], method="qp")
    assert d.feasible and d.status == "optimal" and d.status is Status.OPTIMAL
