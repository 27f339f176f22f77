"""HandMeshAttempt is a MeshAttempt (the MDH mesh route's attempt type) and the hand mesh
report's record is version 2: its attempts' keys a superset of version 1's, and a
version-1 record (no ``version``, attempts without ``stage``/``quality``) reads back."""

import json

from graspopt.pipeline.hand_mesh import (
    HAND_MESH_REPORT_VERSION,
    HandMeshAttempt,
    HandMeshReport,
)
from graspopt.pipeline.mesh_report import MeshAttempt

V1_KEYS = {"plane", "description", "success", "reason", "seconds"}


def _report():
    a = (HandMeshAttempt("", "plane 0", False, "2-D: unreachable", plane=0, seconds=0.5),
         HandMeshAttempt("verify", "plane 1", False, "a link meets the mesh", plane=1,
                         seconds=1.5))
    return HandMeshReport("box", {"name": "barrett"}, False, "none", attempts=a, seconds=2.0)


def test_attempts_are_mesh_attempts_and_the_record_is_a_superset():
    r = _report()
    assert all(isinstance(a, MeshAttempt) for a in r.attempts)
    d = json.loads(json.dumps(r.to_dict()))
    assert d["version"] == HAND_MESH_REPORT_VERSION == 2
    for a in d["attempts"]:
        assert V1_KEYS <= set(a) and {"stage", "quality"} <= set(a)
    back = HandMeshReport.from_dict(d)
    assert back.attempts == r.attempts


def test_a_version_1_record_reads_back():
    d = json.loads(json.dumps(_report().to_dict()))
    d.pop("version")
    d["attempts"] = [{k: v for k, v in a.items() if k in V1_KEYS} for a in d["attempts"]]
    back = HandMeshReport.from_dict(d)
    assert [(a.plane, a.reason, a.seconds) for a in back.attempts] == \
        [(0, "2-D: unreachable", 0.5), (1, "a link meets the mesh", 1.5)]
    assert all(isinstance(a, MeshAttempt) and a.stage == "" for a in back.attempts)
