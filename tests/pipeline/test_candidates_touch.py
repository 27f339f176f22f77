"""The pipeline's contact moves keep every fingertip touching the object once (issue 18.3).

The reference is a dense sampling of the boundary written here: the distance
from the fingertip's centre to boundary points 0.02 mm apart, and the runs of
consecutive samples nearer than the tip radius plus the clearance. A
fingertip touches once when there is exactly one such run and it holds its
contact. It shares no code with graspopt.hand.touch or the candidates module.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import pytest

import graspopt as go
from graspopt.errors import GraspOptError
from graspopt.pipeline.candidates import (
    CLEARANCE,
    END_MARGIN,
    FALLBACK,
    contact_fault,
    reachable,
    touch_once,
)

ROOT = Path(__file__).resolve().parents[2]
H = go.MDH.thesis()
SPACING = 2e-5


def _dense(obj) -> np.ndarray:
    """Boundary samples of every ring, ring by ring (list of (K, 2) arrays)."""
    out = []
    for ring in (np.asarray(obj.exterior), *map(np.asarray, obj.holes)):
        pts = []
        for a, b in zip(ring, np.roll(ring, -1, axis=0), strict=True):
            n = max(1, int(np.ceil(np.hypot(*(b - a)) / SPACING)))
            pts.append(a + np.arange(n)[:, None] / n * (b - a))
        out.append(np.vstack(pts))
    return out


def _runs(obj, centre: np.ndarray, reach: float) -> tuple[list[np.ndarray], float]:
    """Runs of consecutive samples within ``reach`` of ``centre``, and the least distance."""
    runs, least = [], np.inf
    for pts in _dense(obj):
        d = np.hypot(*(pts - centre).T)
        least = min(least, float(d.min()))
        near = d < reach
        if near.all():
            runs.append(pts)
            continue
        k0 = int(np.flatnonzero(~near)[0])  # start the cyclic scan outside a run
        idx = (np.arange(len(near)) + k0) % len(near)
        cur: list[int] = []
        for i in idx:
            if near[i]:
                cur.append(i)
            elif cur:
                runs.append(pts[cur])
                cur = []
        if cur:
            runs.append(pts[cur])
    return runs, least


def touches_once(obj, centre, contact, r=H.tip_radius, clearance=CLEARANCE) -> bool:
    """The disc of radius ``r`` at ``centre`` is within ``clearance`` of the boundary in
    one run only, that run holds ``contact`` and the disc does not cut into the object."""
    runs, least = _runs(obj, np.asarray(centre, float), r + clearance)
    return (least >= r - 1e-7 and len(runs) == 1
            and float(np.min(np.hypot(*(runs[0] - contact).T))) <= SPACING)


def _centres(h, ik):
    return ik.palm_to_object(h.fingertip_centers(ik.theta))


@pytest.mark.parametrize("name", ["cross", "fig3_2a_arcs", "star_5"])
def test_the_pipeline_grasp_touches_once_where_the_old_move_wedged_a_fingertip(name):
    obj = go.as_object(ROOT / f"problems/objects/{name}.json")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", go.errors.PhysicsWarning)
        r = go.run_pipeline(obj)
    assert r.success
    h, g, ik = r.context.hand, r.state.grasp, r.state.ik
    c = _centres(h, ik)
    for i in range(3):
        assert touches_once(obj, c[i], g.points[ik.labeling[i]]), (name, i)
    assert not any("touch" in f for f in r.physics["flags"])


def test_the_reference_sees_the_old_wedge():
    # the reachable move alone wedges the cross's fingertips into its reflex corners:
    # the reference must call that two touches (so the test above can fail)
    obj = go.as_object(ROOT / "problems/objects/cross.json")
    g0 = go.select_grasp(obj)
    old = reachable(obj, g0, H.tip_radius)
    wedged = [k for k in range(old.k) if not touches_once(
        obj, old.points[k] - H.tip_radius * old.normals[k], old.points[k])]
    assert wedged
    new = touch_once(obj, old, H.tip_radius)
    for k in range(new.k):
        c = new.points[k] - H.tip_radius * new.normals[k]
        assert touches_once(obj, c, new.points[k])
        # moved along its edge: the same edge line, the same normal
        np.testing.assert_allclose(new.normals[k], old.normals[k], atol=1e-12)
        assert abs((new.points[k] - old.points[k]) @ old.normals[k]) < 1e-12
        assert np.hypot(*(new.points[k] - old.points[k])) < CLEARANCE + 1e-3


def _ends(obj, p):
    """Distances (m) from ``p`` to the two ends of the boundary edge it lies on (raw rings)."""
    best = None
    for ring in (np.asarray(obj.exterior), *map(np.asarray, obj.holes)):
        for a, b in zip(ring, np.roll(ring, -1, axis=0), strict=True):
            d, L = b - a, np.hypot(*(b - a))
            t = float(np.clip((p - a) @ d / L**2, 0, 1))
            off = np.hypot(*(a + t * d - p))
            if best is None or off < best[0]:
                best = (off, np.hypot(*(p - a)), np.hypot(*(p - b)))
    return best[1], best[2]


def test_a_contact_near_a_vertex_is_moved_along_its_edge():
    sq = go.Object2D([[0, 0], [0.06, 0], [0.06, 0.06], [0, 0.06]])
    P = np.array([[0.0597, 0.0], [0.06, 0.03], [0.0, 0.03]])  # contact 0: 0.3 mm from (0.06, 0)
    N = np.array([[0, 1], [-1, 0], [1, 0]], float)
    g = go.Grasp(P, N, mu=0.5)
    assert "vertex" in contact_fault(sq, P[0], N[0], H.tip_radius)
    out = touch_once(sq, g, H.tip_radius)
    a, b = _ends(sq, out.points[0])
    assert min(a, b) >= END_MARGIN - 1e-9 and min(a, b) < END_MARGIN + 2e-4
    assert out.points[0][1] == pytest.approx(0.0, abs=1e-12)  # along the edge
    np.testing.assert_array_equal(out.points[1:], P[1:])  # the others stay


def test_the_lego_duplo_contact_no_longer_rolls_over_a_vertex():
    secs = json.loads((ROOT / "problems/ycb/sections.json").read_text())["sections"]
    cand = [s for s in secs if s["mesh"] == "073-c_lego_duplo"]
    s = min(cand, key=lambda s: abs(s["height_fraction"] - 0.5))
    obj = go.as_object({"exterior": s["exterior"], "holes": s["holes"]}, name="lego")
    r = go.run_pipeline(obj)
    assert r.success
    g = r.state.grasp
    for k in range(g.k):
        assert min(_ends(obj, g.points[k])) >= END_MARGIN - 1e-9, k


def test_short_smooth_edges_are_exempt():
    # a finely sampled circle: edges 1.5 mm long, vertices turning 1.4 degrees
    th = np.linspace(0, 2 * np.pi, 256, endpoint=False)
    circ = go.Object2D(0.06 * np.column_stack((np.cos(th), np.sin(th))))
    p = circ.exterior[3] + 0.1 * (circ.exterior[4] - circ.exterior[3])
    j, _ = circ.locate(p)
    n = circ.segments.normal[j]
    assert contact_fault(circ, p, n, H.tip_radius) == ""


def test_a_contact_no_place_frees_is_dropped_with_the_reason():
    obj = go.as_object(ROOT / "problems/objects/cross.json")
    old = reachable(obj, go.select_grasp(obj), H.tip_radius)
    with pytest.raises(GraspOptError, match="contact .*touch"):
        touch_once(obj, old, H.tip_radius, max_shift=5e-4)


def test_an_unavoidable_second_touch_is_still_flagged():
    # noisy_star_100's fingertips rest on spike tips: no touch-once place exists, so the
    # pipeline falls back to the reachable grasp and flags (and models) the second touch
    with pytest.warns(go.errors.PhysicsWarning, match="touch"):
        r = go.run_pipeline(ROOT / "problems/objects/noisy_star_100.json", clean_search=0)
    assert r.success and FALLBACK in r.attempts[-2].description


@pytest.mark.parametrize(("kw", "name"), [({"tip_radius": 0.0}, "tip_radius"),
                                          ({"clearance": -1e-3}, "clearance"),
                                          ({"end_margin": float("nan")}, "end_margin"),
                                          ({"max_shift": "far"}, "max_shift")])
def test_bad_settings_are_refused_by_name(kw, name):
    sq = go.Object2D([[0, 0], [0.06, 0], [0.06, 0.06], [0, 0.06]])
    g = go.Grasp(np.array([[0.03, 0.0], [0.06, 0.03], [0.0, 0.03]]),
                 np.array([[0, 1], [-1, 0], [1, 0]], float), mu=0.5)
    args = {"tip_radius": H.tip_radius, **kw}
    with pytest.raises(go.InvalidInputError, match=name):
        touch_once(sq, g, **args)
