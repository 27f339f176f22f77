"""run_pipeline with hands other than the MDH (issue 29 items 4-5): the parallel jaw and the
Barrett-like hand on the triangle and the square.

Every check is independent of graspopt's hand code: the fingertips by MuJoCo's own
``mj_forward`` on the MJCF file, the joint torques by finite differences of it, the
contacts on the boundary by shapely on the object file's vertices, the capacity by a
scipy ``linprog`` written here with friction pyramids inscribed in and circumscribed about
the Coulomb cones (so the SOCP's answer must lie between them).
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

mujoco = pytest.importorskip("mujoco")
shapely = pytest.importorskip("shapely")

import graspopt as go  # noqa: E402
from graspopt.cli.command import main  # noqa: E402
from graspopt.data import resolve  # noqa: E402
from graspopt.pipeline import GraspReport  # noqa: E402

from ..references.mjcf_fk import MjcfFK  # noqa: E402

HANDS = ("parallel_jaw", "barrett")
OBJECTS = ("triangle_345", "square")
MU = 0.5


@pytest.fixture(scope="module")
def runs() -> dict:
    """Each hand on each object once: (report, its JSON record)."""
    out = {}
    for h in HANDS:
        for o in OBJECTS:
            r = go.run_pipeline(o, hand=h, mu=MU)
            out[h, o] = (r, json.loads(r.to_json()))
    return out


def _polygon(name: str):
    with open(resolve(name, "objects")) as f:
        d = json.load(f)
    return shapely.Polygon(d["exterior"], d.get("holes") or [])


@pytest.mark.parametrize("hand", HANDS)
@pytest.mark.parametrize("obj", OBJECTS)
def test_contacts_on_boundary_and_fingertips_there(runs, hand, obj):
    r, rec = runs[hand, obj]
    assert r.success, r.message
    assert rec["hand"]["name"] == hand and rec["path"]["status"] == "skipped"
    poly = _polygon(obj)
    P = np.array(rec["grasp"]["points"])
    N = np.array(rec["grasp"]["normals"])
    assert len(P) == min(3, rec["hand"]["n_fingers"])
    for p, n in zip(P, N, strict=True):
        assert poly.exterior.distance(shapely.Point(p)) < 1e-9
        assert poly.covers(shapely.Point(p + 1e-4 * n))  # the normal points into the object
    fk = MjcfFK(rec["hand"])
    ik = rec["ik"]
    R, t = np.array(ik["rotation"]), np.array(ik["translation"])
    assert np.allclose(R.T @ R, np.eye(3), atol=1e-9) and np.linalg.det(R) > 0
    for j, f in enumerate(ik["fingers"]):
        centre = R @ fk.tip_centre(np.array(ik["q"]), f) + t
        radius = fk.tip_radius(f)
        assert np.isclose(radius, rec["hand"]["tip_radii"][f])
        # the sphere touches the contact from outside: centre = p - r n
        assert np.linalg.norm(centre - np.r_[P[j] - radius * N[j], 0.0]) < 1e-5
    lo, hi = np.array(rec["hand"]["joint_range"]).T
    assert np.all(np.array(ik["q"]) >= lo - 1e-9) and np.all(np.array(ik["q"]) <= hi + 1e-9)


def _capacity_lp(rec: dict, fk: MjcfFK, w: np.ndarray, circumscribed: bool, edges: int = 16):
    """max s with s w balanced by pyramid-edge forces, f_n >= 0.5 N, |J^T R^T f| <= limits.

    Soft fingers (the record's ``contact_model``): the inscribed bound keeps point
    contacts (inside the soft cone), the circumscribed one each edge with a torsion
    ``+-mu rho f_n`` about the normal (a prism around the cone's ball), the torsion
    loading the joints by the tip's angular velocity about the normal (finite
    differences of two points' velocities: ``omega . n = (v(p + h t) - v(p)) . z / h``)."""
    ik, g = rec["ik"], rec["grasp"]
    q, R, t = np.array(ik["q"]), np.array(ik["rotation"]), np.array(ik["translation"])
    P = np.c_[np.array(g["points"]), np.zeros(len(g["points"]))]
    N = np.c_[np.array(g["normals"]), np.zeros(len(P))]
    k, n = len(P), len(q)
    mu = MU / np.cos(np.pi / edges) if circumscribed else MU
    soft = circumscribed and rec["hand"].get("contact_model") == "soft_finger"
    signs = (1.0, -1.0) if soft else (0.0,)
    rho = rec["hand"]["torsion_radius"] if soft else 0.0
    nv = k * edges * len(signs) + 1
    Aeq = np.zeros((6, nv))
    Tau = np.zeros((n, nv))
    Fn = np.zeros((k, nv))
    zhat = np.array([0, 0, 1.0])
    for j in range(k):
        tang = np.array([-N[j, 1], N[j, 0], 0.0])
        J = fk.point_jacobian(q, ik["fingers"][j], R.T @ (P[j] - t))
        h = 1e-3
        Jh = fk.point_jacobian(q, ik["fingers"][j], R.T @ (P[j] + h * tang - t))
        spin = (Jh - J).T @ (R.T @ zhat) / h  # omega . n per joint: (n, tang, z) right-handed
        for e in range(edges):
            a = 2 * np.pi * e / edges
            f = N[j] + mu * (np.cos(a) * tang + np.sin(a) * zhat)
            for i, sg in enumerate(signs):
                c = (j * edges + e) * len(signs) + i
                Aeq[:3, c] = f
                Aeq[3:, c] = np.cross(P[j], f) + sg * MU * rho * N[j]
                Tau[:, c] = J.T @ (R.T @ f) + sg * MU * rho * spin
                Fn[j, c] = 1.0
    Aeq[:, -1] = w
    lim = np.array(rec["hand"]["torque_limits"], float)
    keep = np.isfinite(lim)
    Aub = np.vstack([Tau[keep], -Tau[keep], -Fn])
    bub = np.r_[lim[keep], lim[keep], np.full(k, -0.5)]
    c = np.zeros(nv)
    c[-1] = -1.0
    res = linprog(c, A_ub=Aub, b_ub=bub, A_eq=Aeq, b_eq=np.zeros(6),
                  bounds=[(0, None)] * (nv - 1) + [(0, 1e3)], method="highs")
    return res.x[-1] if res.status == 0 else 0.0


@pytest.mark.parametrize("hand", HANDS)
@pytest.mark.parametrize("obj", OBJECTS)
def test_torques_within_limits_and_balance_the_task(runs, hand, obj):
    r, rec = runs[hand, obj]
    fo = rec["forces"]
    fk = MjcfFK(rec["hand"])
    ik, g = rec["ik"], rec["grasp"]
    q, R, t = np.array(ik["q"]), np.array(ik["rotation"]), np.array(ik["translation"])
    P = np.c_[np.array(g["points"]), np.zeros(len(g["points"]))]
    N = np.c_[np.array(g["normals"]), np.zeros(len(P))]
    W = np.array(fo["wrenches"])
    lim = np.array(rec["hand"]["torque_limits"], float)
    s = fo["achieved_safety"]
    assert fo["torque_status"] == "achieved" and s == 2.0
    for wi, (F, tau) in enumerate(zip(fo["forces"], fo["torques_per_wrench"], strict=True)):
        F, tau = np.array(F), np.array(tau)
        # equilibrium with s times the wrench: sum f = -s f_w, sum p x f = -s m_w
        assert np.allclose(F.sum(axis=0), -s * W[wi, :3], atol=1e-5)
        # soft fingers (the jaw's condim 4 pads): their torsions m_n about the normals too
        tors = fo.get("torsion")
        M = np.cross(P, F).sum(axis=0) + (0.0 if tors is None else
                                          np.einsum("k,kc->c", np.array(tors[wi]), N))
        assert np.allclose(M, -s * W[wi, 3:], atol=1e-6)
        fn = np.einsum("kc,kc->k", F, N)
        tangential = np.linalg.norm(F - fn[:, None] * N, axis=1)
        assert np.all(fn >= 0.5 - 1e-6) and np.all(tangential <= MU * fn * (1 + 1e-5) + 1e-7)
        # tau = J^T R^T f with J by finite differences of mj_forward at the contact points
        ref = np.zeros(len(q))
        for j in range(len(P)):
            J = fk.point_jacobian(q, ik["fingers"][j], R.T @ (P[j] - t))
            ref += J.T @ (R.T @ F[j])
        assert np.allclose(tau, ref, atol=1e-4 * max(1.0, np.abs(ref).max()))
        assert np.all(np.abs(tau) <= lim * (1 + 1e-6) + 1e-9)
        # the capacity between the inscribed and the circumscribed pyramids' LPs
        lo = _capacity_lp(rec, fk, W[wi], circumscribed=False)
        hi = _capacity_lp(rec, fk, W[wi], circumscribed=True)
        cap = fo["capacity"][wi]
        assert lo * (1 - 1e-5) - 1e-6 <= cap <= hi * (1 + 1e-5) + 1e-6, (lo, cap, hi)
        assert lo >= s  # the safety factor is genuinely held


def test_json_round_trip(runs):
    for (_h, _o), (r, rec) in runs.items():
        back = GraspReport.from_dict(json.loads(json.dumps(rec)))
        assert back.to_dict() == rec == json.loads(json.dumps(r.to_dict()))
        assert back.hand["name"] == rec["hand"]["name"]
        assert len(back.ik["placements"]) >= 1 and back.ik["n_solutions"] >= 1
        assert len(back.forces["torques"]) == rec["hand"]["n_joints"]
        assert "path: skipped" in back.summary()


def test_unreachable_placements_say_why(runs):
    """Every placement not usable carries its reason (the Barrett on the triangle has some
    finger assignments that cannot reach)."""
    for (_h, _o), (_r, rec) in runs.items():
        for p in rec["ik"]["placements"]:
            assert p["usable"] == (p["why_not"] == "")
            if not p["reachable"]:
                assert "unreachable" in p["why_not"] or "self-collision" in p["why_not"]


def test_cli(runs, tmp_path, capsys):
    out = tmp_path / "r.json"
    assert main(["grasp", "square", "--hand", "parallel_jaw", "--mu", str(MU),
                 "--json", str(out)]) == 0
    assert json.loads(out.read_text())["hand"]["name"] == "parallel_jaw"
    capsys.readouterr()
    assert main(["grasp", "square", "--hand", "no_such_hand"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "barrett" in err and "parallel_jaw" in err
    assert main(["grasp", "square", "--hand", str(tmp_path / "missing.xml")]) == 2
    assert "missing.xml" in capsys.readouterr().err
    assert main(["grasp", "square", "--hand", "barrett", "--planner", "roadmap"]) == 2
    assert "--planner" in capsys.readouterr().err


def test_mdh_only_options_refused():
    with pytest.raises(go.InvalidInputError, match="start"):
        go.run_pipeline("square", hand="parallel_jaw", start=[1.0, 1.0, 1.0])


@pytest.mark.property
@settings(max_examples=3, deadline=None, phases=(Phase.explicit, Phase.generate),
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(hand=st.sampled_from(HANDS), angle=st.floats(0.0, 2 * np.pi),
       tx=st.floats(-1.0, 1.0), ty=st.floats(-1.0, 1.0))
def test_a_rigid_motion_of_the_object_moves_the_grasp_with_it(runs, hand, angle, tx, ty):
    """The triangle turned and moved in its plane: the same capacity and peak torque, the
    contacts moved with it (the default task's weight is normal to the plane). The
    triangle: a square's MIC contacts tie, and which of them the selector keeps turns with
    it (the same capacity, other contacts)."""
    obj = "triangle_345"
    _r, rec = runs[hand, obj]
    with open(resolve(obj, "objects")) as f:
        d = json.load(f)
    c, s = np.cos(angle), np.sin(angle)
    Rz = np.array([[c, -s], [s, c]])
    moved = {**d, "exterior": (np.array(d["exterior"]) @ Rz.T + [tx, ty]).tolist()}
    r2 = go.run_pipeline(moved, hand=hand, mu=MU)
    assert r2.success
    f1, f2 = rec["forces"], r2.forces
    assert f2["capacity"][0] == pytest.approx(f1["capacity"][0], rel=1e-3)
    assert f2["peak_torque"] == pytest.approx(f1["peak_torque"], rel=1e-3, abs=1e-6)
    P1 = np.array(rec["grasp"]["points"]) @ Rz.T + [tx, ty]
    P2 = np.array(r2.grasp["points"])
    assert np.allclose(np.sort(P1, axis=0), np.sort(P2, axis=0), atol=1e-7)


def test_a_users_own_mjcf_file_with_named_fingertips(runs, tmp_path):
    """The same calls with an MJCF file of one's own (here a copy of the bundled jaw, its
    fingertip geoms named), from Python and from the command line."""
    _r, rec = runs["parallel_jaw", "square"]
    src = rec["hand"]["path"]
    mine = tmp_path / "my_gripper.xml"
    mine.write_text(open(src).read())
    tips = rec["hand"]["tip_names"]
    r = go.run_pipeline("square", hand=str(mine), fingertips=tips, mu=MU)
    assert r.success and r.hand["path"] == str(mine)
    assert r.forces["capacity"] == pytest.approx(rec["forces"]["capacity"], rel=1e-6)
    out = tmp_path / "r.json"
    assert main(["grasp", "square", "--hand", str(mine), "--fingertips", ",".join(tips),
                 "--mu", str(MU), "--json", str(out)]) == 0
    assert json.loads(out.read_text())["success"]
    with pytest.raises(go.InvalidInputError):
        go.run_pipeline("square", hand=str(mine), fingertips=["no_such_geom", "x"])


def test_a_failed_run_says_why_each_placement_is_unusable():
    """Out of reach (a 0.6 m square for the Barrett-like hand): the run fails at the
    analysis, and its record keeps the last candidate's placements, each with its reason
    and a residual (mm) no smaller than the one an exact check gives."""
    big = {"name": "big_square", "exterior": [[0, 0], [0.6, 0], [0.6, 0.6], [0, 0.6]]}
    r = go.run_pipeline(big, hand="barrett", max_attempts=1, mu=MU)
    assert not r.success and r.failed_stage == "analysis"
    rec = json.loads(r.to_json())
    assert GraspReport.from_dict(rec).to_dict() == rec
    ik = rec["ik"]
    assert ik["n_solutions"] == 0 and "q" not in ik and ik["placements"]
    fk = MjcfFK(rec["hand"])
    P, N = np.array(ik["contacts"]["points"]), np.array(ik["contacts"]["normals"])
    for p in ik["placements"]:
        assert not p["usable"] and p["why_not"].startswith("unreachable")
        R, t = np.array(p["rotation"]), np.array(p["translation"])
        gap = max(np.linalg.norm(R @ fk.tip_centre(np.array(p["q"]), f) + t
                                 - np.r_[P[j] - fk.tip_radius(f) * N[j], 0.0])
                  for j, f in enumerate(p["fingers"]))
        assert gap == pytest.approx(p["residual"], rel=1e-6, abs=1e-9) and gap > 0.05
    assert "none chosen" in r.summary()
