"""The grasping process end to end, and the graspopt command."""

from __future__ import annotations

import functools
import json
import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

import graspopt as go
from graspopt.cli import main
from graspopt.planning import CSpace, certify_path

from .conftest import library

TASK = "problems/tasks/lift_300g.json"
H = go.MDH.thesis()


PINNED = json.loads((Path(__file__).parent / "data" / "pipeline_outcomes.json").read_text())


@functools.cache
def _report(path):
    return go.run_pipeline(path, task=TASK)


def test_every_library_object_is_pinned():
    assert sorted(PINNED["objects"]) == sorted(n for n, _, _ in library())
    assert PINNED["task"] == TASK
    # every pinned outcome carries the reason a reader can check, written by hand
    assert all(len(pin["why"]) > 40 for pin in PINNED["objects"].values())


def _same_contacts(got_mm, pinned_mm, tol_mm):
    """True when the two contact sets match point for point within ``tol_mm`` (any order:
    configurations tied by the hand's symmetry relabel the same contacts)."""
    got, pin = np.asarray(got_mm, float), np.asarray(pinned_mm, float)
    if got.shape != pin.shape:
        return False
    d = np.linalg.norm(got[:, None, :] - pin[None, :, :], axis=2)
    return all(d[i, j] <= tol_mm for i, j in zip(*linear_sum_assignment(d), strict=True))


def _incircle(data):
    """The maximal inscribed circle of a triangle or a regular polygon in closed form (the
    incentre and inradius from the vertices alone), or None for other shapes."""
    V = np.asarray(data["exterior"], float) * {"mm": 1e-3, "cm": 1e-2, "m": 1.0}[
        data.get("units", "m")]
    if len(V) == 3:
        a, b, c = (np.linalg.norm(V[(i + 1) % 3] - V[(i + 2) % 3]) for i in range(3))
        centre = (a * V[0] + b * V[1] + c * V[2]) / (a + b + c)
        (ux, uy), (vx, vy) = V[1] - V[0], V[2] - V[0]
        area = 0.5 * abs(ux * vy - uy * vx)
        return centre, 2 * area / (a + b + c)
    sides = np.linalg.norm(np.roll(V, -1, axis=0) - V, axis=1)
    centre = V.mean(axis=0)
    radii = np.linalg.norm(V - centre, axis=1)
    if np.ptp(sides) > 1e-9 * sides.max() or np.ptp(radii) > 1e-9 * radii.max():
        return None  # not regular
    return centre, radii[0] * np.cos(np.pi / len(V))


def test_the_closed_form_incircle_explains_the_pinned_mic_grasps():
    """Where the pin file says the chosen grasp is the MIC's, on triangles and regular
    polygons the pinned contacts lie on the closed-form incircle (a reference that shares
    nothing with the package: the incentre and inradius from the vertices)."""
    checked = 0
    for name, data, _ in library():
        pin, ic = PINNED["objects"][name], _incircle(data)
        if ic is None or not pin["success"] or not pin["why"].startswith("MIC grasp"):
            continue
        centre, radius = ic
        d = np.linalg.norm(1e-3 * np.asarray(pin["contacts_mm"]) - centre, axis=1)
        np.testing.assert_allclose(d, radius, atol=1e-4 * radius + 2e-5, err_msg=name)
        checked += 1
    assert checked >= 6


@pytest.mark.parametrize(("name", "data", "path"), library(), ids=[n for n, _, _ in library()])
def test_pipeline_on_the_library(name, data, path):
    r = _report(path)
    pin = PINNED["objects"][name]
    got = {"success": r.success, "failed_stage": r.failed_stage}
    want = {"success": pin["success"], "failed_stage": pin["failed_stage"]}
    assert got == want, f"{name}: the pipeline's outcome changed (pinned {want}, got {got}; " \
                        f"why pinned: {pin['why']})"
    if r.success:
        got_mm = 1e3 * np.asarray(r.grasp["points"])
        assert _same_contacts(got_mm, pin["contacts_mm"], PINNED["tolerance_mm"]), \
            f"{name}: the chosen contacts moved (pinned {pin['contacts_mm']} mm, got " \
            f"{np.round(got_mm, 2).tolist()} mm)"
    assert r.attempts and r.attempts[0].stage == "select"
    if not r.success:
        assert r.message and not r.path
        return
    g, ik, obj = r.state.grasp, r.state.ik, r.context.obj
    assert go.force_closure(g).closed
    assert np.all(obj.segments.distance(g.points) < 1e-9 * obj.size)
    sg = list(ik.labeling)
    np.testing.assert_allclose(ik.palm_to_object(H.contact_points(ik.theta, ik.alpha)),
                               g.points[sg], atol=1e-9)
    assert r.stability["stable"] and min(r.stability["margins"]) >= -1e-9
    assert np.all(np.abs(r.forces["torques"]) <= H.torque_limit + 1e-6)
    assert certify_path(CSpace(H), r.path["waypoints"], r.path["certified_margin"])


def test_report_round_trips_through_json():
    r = go.run_pipeline("problems/objects/square.json", task=TASK)
    d = json.loads(r.to_json())
    again = go.GraspReport.from_dict(d)
    assert again.to_dict() == d
    assert d["success"] and d["path"]["n_waypoints"] >= 2


def test_cli_grasp_json_and_plot(tmp_path, capsys):
    out, fig = tmp_path / "r.json", tmp_path / "r.png"
    rc = main(["grasp", "problems/objects/triangle_345.json", "--task", TASK, "--json",
               str(out), "--plot", str(fig)])
    assert rc == 0 and fig.stat().st_size > 10_000
    d = json.loads(out.read_text())
    assert d["success"] and d["object_name"] == "triangle_345"
    assert "SUCCESS" in capsys.readouterr().out


@pytest.mark.parametrize("argv", [
    ["mic", "problems/objects/L_shape.json"],
    ["mic", "problems/objects/square.json", "--method", "lp", "--solver", "highs"],
    ["closure", "problems/objects/L_shape.json"],
    ["ik", "problems/objects/triangle_345.json"],
    ["forces", "problems/objects/triangle_345.json", "--wrench", "0,-2,0.01"],
    ["withstand", "problems/objects/triangle_345.json", "--wrench", "0,-2,0"],
    ["plan", "0.5,0.5,0.5", "5.8,5.8,5.8", "--metric", "euclidean"],
    ["solvers"],
])
def test_cli_subcommands(argv):
    assert main(argv) == 0


def test_cli_json_to_stdout(capsys):
    assert main(["mic", "problems/objects/square.json", "--json", "-"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["radius"] == pytest.approx(0.03)


@pytest.mark.parametrize(("argv", "needle"), [
    (["mic", "nofile.json"], "no such object file: 'nofile.json'"),
    (["grasp", "problems/objects/square.json", "--solver", "bogus"], "unknown solver"),
    (["grasp", "problems/objects/square.json", "--task", "nofile.json"],
     "no such task file: 'nofile.json'"),
    (["mic", "BADFILE"], "self-intersection"),
    (["plan", "1,1", "2,2,2"], "joint angles"),
])
def test_cli_bad_input_exit_code_2(argv, needle, capsys, tmp_path, monkeypatch):
    if argv[-1] == "BADFILE":
        bad = tmp_path / "bow.json"
        bad.write_text(json.dumps({"exterior": [[0, 0], [1, 1], [1, 0], [0, 1]]}))
        argv = ["mic", str(bad)]
    # the CLI's contract (graspopt/cli.py): bad input exits 2 with one line on stderr; an
    # argparse usage error (an option's value refused by its type) exits through SystemExit(2)
    try:
        code = main(argv)
    except SystemExit as e:
        code = e.code
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    # "graspopt: error: ..." or, from argparse, "graspopt <command>: error: ..."
    assert len(err) == 1 and err[0].startswith("graspopt") and ": error: " in err[0]
    assert needle in err[0], err[0]


@pytest.mark.parametrize(("kw", "needle"), [
    ({"mu": "0.5"}, "mu"), ({"mu": -1.0}, "mu"), ({"start": [1.0, 2.0]}, "start"),
    ({"max_attempts": 0}, "max_attempts"), ({"opening": np.nan}, "opening"),
    ({"task": [1, 2]}, "task"), ({"task": {"mass": 0.1, "limits": {"tau_max": -3}}}, "tau_max"),
])
def test_pipeline_refuses_bad_arguments(kw, needle):
    with pytest.raises(go.InvalidInputError, match=needle):
        go.run_pipeline("problems/objects/square.json", **kw)


def test_a_mic_of_another_object_is_refused():
    square = go.as_object("problems/objects/square.json")
    other = go.maximal_inscribed_circle("problems/objects/triangle_345.json")
    with pytest.raises(go.InvalidInputError, match="not a circle of this object"):
        go.select_grasp(square, mic=other)
    with pytest.raises(go.InvalidInputError, match="InscribedCircle"):
        go.select_grasp(square, mic="x")


def test_stages_are_replaceable():
    """A caller's stage runs in place of the default: here a force stage that holds nothing,
    so every candidate fails at analysis with the caller's reason."""
    from graspopt.pipeline import CheckTask, SolveIK, Stages

    def refuse(ctx, state):
        return state, "caller's force stage says no"

    r = go.run_pipeline("problems/objects/square.json", task=TASK, max_attempts=3,
                        stages=Stages(analysis=(SolveIK(), refuse, CheckTask())))
    assert not r.success and r.failed_stage == "analysis"
    assert r.message == "caller's force stage says no"
    assert [a.stage for a in r.attempts] == ["select"] + ["analyse"] * 6


def test_candidate_generators_are_replaceable():
    from graspopt.pipeline import Candidate

    def only_the_mic(setting):
        yield Candidate(setting.selected, "the caller's only candidate")

    r = go.run_pipeline("problems/objects/square.json", task=TASK, generators=[only_the_mic])
    assert r.success and r.attempts[1].description.startswith("the caller's only candidate")


def test_report_parts_are_the_encoders_of_the_typed_results():
    from graspopt.pipeline import encode

    r = _report(Path("problems/objects/square.json").resolve())
    assert r.mic == encode(r.circle)
    assert r.stability == encode(r.state.check)
    assert {k: v for k, v in r.path.items() if k not in ("pregrasp", "start")} == \
        encode(r.state.path)
    json.dumps(encode(r.state.commanded_forces))  # plain JSON, statuses included


def test_the_callers_task_dict_is_not_changed():
    """Wave 1 popped ``limits.mu`` out of the caller's dict: a second run got mu 0.5."""
    task = {"mass": 0.3, "gravity": [0, -1, 0], "limits": {"mu": 0.4}}
    a = go.run_pipeline("problems/objects/square.json", task=task, max_attempts=3)
    b = go.run_pipeline("problems/objects/square.json", task=task, max_attempts=3)
    assert task["limits"] == {"mu": 0.4}
    assert a.grasp["mu"] == b.grasp["mu"] == 0.4


@pytest.mark.parametrize("name", ["L_shape", "C_shape", "fig3_6_parallel_arcs", "cross",
                                  "star_5"])
def test_couples_pair_is_not_decided_by_rounding(name):
    # a tie between equally antipodal pairs (the L's corner against both outer sides) must
    # not be broken by the last bits of the normals; at a reflex corner the corner is split
    import dataclasses

    from graspopt.pipeline.candidates import _couple_pair

    obj = go.as_object(f"problems/objects/{name}.json")
    m = go.maximal_inscribed_circle(obj)
    a, b = _couple_pair(obj, m)
    dots = m.normals @ m.normals.T
    assert a != b and dots[a, b] <= min(dots[i, j] for i in range(len(dots))
                                        for j in range(i + 1, len(dots))) + 1e-9
    if name in ("L_shape", "C_shape"):  # the reflex corner (0.03, 0.03) is split
        np.testing.assert_allclose(m.points[b], [0.03, 0.03], atol=1e-12)
    rng = np.random.default_rng(7)
    for _ in range(5):
        n = m.normals + 1e-13 * rng.standard_normal(m.normals.shape)
        mp = dataclasses.replace(m, contact_normals=n / np.linalg.norm(n, axis=1)[:, None])
        assert _couple_pair(obj, mp) == (a, b)


def test_report_records_conditioning_and_every_fingertip_touch():
    r = _report(Path("problems/objects/triangle_345.json").resolve())
    ph = r.to_dict()["physics"]
    assert ph["conditioning"]["well_conditioned"] and not ph["flags"]
    assert 0 < ph["conditioning"]["rcond"] <= 1
    # every finger touches at its intended contact, nowhere else
    intended = [t for t in ph["touches"] if t["intended"]]
    assert sorted(t["finger"] for t in intended) == [0, 1, 2] and ph["secondary_touches"] == 0
    g, ik = r.state.grasp, r.state.ik
    for t in intended:  # the touch is the contact the IK put that finger on
        np.testing.assert_allclose(t["point"], g.points[ik.labeling[t["finger"]]], atol=1e-6)
    # the fingertip disc is tangent there: its centre r_t from the point, along the normal
    centres = ik.palm_to_object(H.fingertip_centers(ik.theta))
    for t in intended:
        c = centres[t["finger"]]
        assert abs(np.hypot(*(c - np.array(t["point"]))) - H.tip_radius) < 1e-6
    assert json.loads(r.to_json())["physics"] == ph


#: The L selected in its own coordinates (frame="given"): there its first passing candidate
#: is flagged (in its canonical frame, the mirror choice across its diagonal, it is not)
L_GIVEN = {"frame": "given"}


def test_a_flagged_choice_warns_and_is_reported():
    with pytest.warns(go.errors.PhysicsWarning, match="mechanism|touch"):
        r = go.run_pipeline("problems/objects/L_shape.json", task=TASK, clean_search=0,
                            **L_GIVEN)
    assert r.physics["flags"] and "WARNING" in r.summary()


def test_a_flagged_first_choice_gives_way_to_the_first_clean_candidate():
    """The L's first passing candidate (in its own frame) pushes a finger through its axis;
    the search goes on and returns the first candidate that passes unflagged, saying so in
    a rank attempt."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", go.errors.PhysicsWarning)  # the choice is clean
        r = go.run_pipeline("problems/objects/L_shape.json", **L_GIVEN)
    assert r.success and not r.physics["flags"]
    rank = [a for a in r.attempts if a.stage == "rank"]
    assert len(rank) == 1 and "passed unflagged" in rank[0].description
    passed = [a for a in r.attempts if a.stage == "analyse" and a.success]
    assert len(passed) >= 2 and passed[-1].description in rank[0].description
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", go.errors.PhysicsWarning)
        first = go.run_pipeline("problems/objects/L_shape.json", clean_search=0, **L_GIVEN)
        # a budget of 0 or too few more candidates keeps the flagged first one
        short = go.run_pipeline("problems/objects/L_shape.json", clean_search=1, **L_GIVEN)
    assert first.physics["flags"] and not np.allclose(first.grasp["points"], r.grasp["points"])
    assert [a.description for a in first.attempts if a.stage == "analyse" and a.success] == \
        [passed[0].description]
    if len(passed) == 2:  # the clean one came right after the flagged one
        np.testing.assert_allclose(short.grasp["points"], r.grasp["points"])
    for bad in (-1, 1.5, True, "3"):
        with pytest.raises(go.InvalidInputError, match="clean_search"):
            go.run_pipeline("problems/objects/L_shape.json", clean_search=bad)


def test_flagged_configurations_rank_after_clean_ones():
    from graspopt.pipeline.stages import RankByForces

    class Probe(RankByForces):
        seen: list = []

        def _measure(self, ctx, g, s):
            m = super()._measure(ctx, g, s)
            Probe.seen.append((g, m))
            return m

    with pytest.warns(go.errors.PhysicsWarning):
        r = go.run_pipeline("problems/objects/L_shape.json", task=TASK, clean_search=0,
                            **L_GIVEN, stages=go.pipeline.Stages(analysis=(
                                go.pipeline.stages.SolveIK(), Probe(),
                                go.pipeline.stages.CheckTask())))
    st = r.state
    mine = [m for g, m in Probe.seen if g is st.grasp]
    assert mine
    clean = [m for m in mine if m["conditioning"].well_conditioned
             and all(t.intended for t in m["touches"])]
    if clean:  # a clean configuration of the chosen grasp exists: it must be the one chosen
        assert not st.flags


def test_robust_ranking_is_opt_in():
    r = go.run_pipeline("problems/objects/triangle_345.json", task=TASK, robust=True)
    rob = r.physics["robust"]
    assert r.success and rob and rob["quality"] > 0 and 0 < rob["retained"] <= 1 + 1e-9
    assert not _report(Path("problems/objects/triangle_345.json").resolve()).physics["robust"]
