"""touch_once's batched, memoised slide gives exactly the answers of a plain trial loop.

The reference is written here, one trial at a time, from the geometry's one-point
queries (``Segments.closest``, ``Object2D.walk``/``locate``/``contains``): the shifts
of touch_once's docstring (0.1 mm steps to 3 mm, then 0.5 mm, nearest first, + before
-), each made fingertip-reachable by the fixed-point iteration of ``reachable``'s
docstring and checked by the rules of ``contact_fault``'s docstring (no cut, every
touch within the clearance one with the contact, the end margin unless smooth). It
uses nothing of graspopt.pipeline (no contact_fault, no batching): the fast path must
agree with it to the last bit, on bundled objects and rigid motions and scales of them.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import graspopt as go
from graspopt.errors import GraspOptError
from graspopt.mic import maximal_inscribed_circle
from graspopt.pipeline import _slide as slide
from graspopt.pipeline._slide import clear_candidates
from graspopt.pipeline.candidates import (
    DEFAULT_GENERATORS,
    Setting,
    reachable,
    touch_once,
)

ROOT = Path(__file__).resolve().parents[2]
H = go.MDH.thesis()
R = H.tip_radius
CLEAR, MARGIN, SEP, EPS = 2e-3, 2e-3, 1e-3, 1e-6  # the documented defaults (m)
SMOOTH = np.radians(10.0)


def ref_shifts(max_shift):
    a = np.concatenate((np.arange(1, 30) * 1e-4, np.arange(3e-3, max_shift + 1e-12, 5e-4)))
    a = a[a <= max_shift]
    out = []
    for x in a:
        out += [x, -x]
    return out


def ref_reach(obj, p, n, r):
    """The contact of the fixed point of 'centre at the tip radius from its nearest point'."""
    seg = obj.segments
    c = p - r * n
    for _ in range(50):
        d, pts, _ = seg.closest(c)
        j = int(np.argmin(d))
        p = pts[j]
        v = c - p
        dist = float(np.hypot(*v))
        if dist < 1e-12:
            v, dist = -seg.normal[j], 1.0
        out = -v / dist if bool(obj.contains(c)) else v / dist
        c_new = p + r * out
        if np.hypot(*(c_new - c)) < 1e-12 * obj.size:
            break
        c = c_new
    return p.copy(), -out


def ref_clear(obj, p, n, r, clearance=CLEAR, end_margin=MARGIN):
    """Whether a fingertip at contact ``p`` (normal ``n``) touches the object once."""
    seg = obj.segments
    c = p - r * n
    d, pts, t = seg.closest(c)
    if bool(obj.contains(c)) or d.min() < r * (1 - 1e-9):
        return False
    nxt = seg.next
    local = ((t > 0) & (t < 1)) | ((t >= 1) & (t[nxt] <= 0))
    near = [j for j in range(len(d)) if local[j] and d[j] < r + (clearance + EPS)]
    near.sort(key=lambda j: d[j])
    groups = []
    for j in near:
        if all(np.hypot(*(pts[j] - q)) > SEP for q in groups):
            groups.append(pts[j])
    if any(np.hypot(*(q - p)) > SEP for q in groups):
        return False
    dp, _, tp = seg.closest(p)
    j = int(np.argmin(dp))
    tj, L = float(tp[j]), float(np.sqrt(seg.length2[j]))
    prev = [i for i in range(len(nxt)) if nxt[i] == j][0]
    for gap, ea, eb in ((tj * L, prev, j), ((1 - tj) * L, j, int(nxt[j]))):
        if gap >= end_margin:
            continue
        da, db = seg.d[ea], seg.d[eb]
        turn = float(np.arctan2(da[0] * db[1] - da[1] * db[0], da @ db))
        longest = float(np.sqrt(max(seg.length2[ea], seg.length2[eb])))
        if not (longest < 2 * end_margin and 0.0 <= turn < SMOOTH):
            return False
    return True


def ref_touch(obj, p, n, r, clearance=CLEAR, end_margin=MARGIN, max_shift=None):
    """(contact, normal, slide) of the first clear trial; the contact itself when clear;
    None when no trial is."""
    if ref_clear(obj, p, n, r, clearance, end_margin):
        return p, n, 0.0
    j, t = obj.locate(p)
    for ds in ref_shifts(r if max_shift is None else max_shift):
        q, m = ref_reach(obj, *obj.walk(j, t, ds), r)
        if ref_clear(obj, q, m, r, clearance, end_margin):
            return q, m, ds
    return None


def as_grasp_normal(p, n):
    """``n`` as a Grasp stores it (normalised), as touch_once's result holds it."""
    return go.Grasp(np.array([p]), np.array([n]), mu=0.5).normals[0]


MOTIONS = [(0.0, (0.0, 0.0), 1.0), (0.7, (0.31, -0.17), 1.3), (-2.1, (-1.0, 2.0), 0.8)]


def arc_notch():
    """A square with a round notch a little wider than the fingertip, finely sampled: a
    fingertip in it is near many local minima of the distance, some merged into one touch."""
    th = np.linspace(np.pi, 2 * np.pi, 90)[1:-1]
    arc = np.column_stack((0.03 + 0.0135 * np.cos(th), 0.06 + 0.0135 * np.sin(th)))[::-1]
    return go.Object2D(np.vstack(([[0, 0], [0.06, 0], [0.06, 0.06], [0.0435, 0.06]], arc,
                                  [[0.0165, 0.06], [0, 0.06]])))


def _starts(obj, k=6):
    """The MIC grasp's contacts, ``k`` boundary points spread over the exterior and
    ``k // 2`` over each hole, and 0.5 mm past the first vertices of each ring (within
    the end margin)."""
    g = go.select_grasp(obj)
    seg = obj.segments
    P, N = [*g.points], [*g.normals]
    for ring in range(len(obj.holes) + 1):
        first = int(np.flatnonzero(seg.ring == ring)[0])
        per = float(np.sum(np.sqrt(seg.length2[seg.ring == ring])))
        m = k if ring == 0 else k // 2
        for i in range(m):
            p, n = obj.walk(first, 0.0, (i + 0.37) * per / m)
            P.append(p)
            N.append(n)
        for j in range(first, first + 3):
            for ds in (0.0, 5e-4):  # at the vertex: both ways may clear at one distance
                p, n = obj.walk(j, 0.0, ds)
                P.append(p)
                N.append(n)
    return np.array(P), np.array(N)


@pytest.mark.parametrize("motion", MOTIONS)
@pytest.mark.parametrize("name", ["noisy_star_100", "square_with_hole", "cross", "C_shape",
                                  "arc_notch"])
def test_touch_once_equals_the_trial_loop_to_the_last_bit(name, motion):
    _check_against_the_loop(name, motion)


@pytest.mark.parametrize("name", ["noisy_star_100", "square_with_hole", "C_shape",
                                  "noisy_star_1000"])
def test_the_boxed_queries_of_large_boundaries_change_no_bit(name, monkeypatch):
    # boundaries of PRUNE_MIN segments or more are searched through blocks' bounding
    # boxes: forced on small ones here (noisy_star_1000 takes them by itself)
    if name != "noisy_star_1000":
        monkeypatch.setattr(slide, "PRUNE_MIN", 0)
    else:
        assert len(go.as_object(ROOT / f"problems/objects/{name}.json").segments.a) >= \
            slide.PRUNE_MIN
    _check_against_the_loop(name, MOTIONS[1], 6)


def _check_against_the_loop(name, motion, k=12):
    rot, shift, scale = motion
    obj = (arc_notch() if name == "arc_notch" else
           go.as_object(ROOT / f"problems/objects/{name}.json")).transformed(rot, shift, scale)
    P, N = _starts(obj, k)
    g = go.Grasp(P, N, mu=0.5)
    rg = reachable(obj, g, R)
    outcomes = []
    for k in range(g.k):
        q, m = ref_reach(obj, g.points[k], g.normals[k], R)
        np.testing.assert_array_equal(rg.points[k], q)
        np.testing.assert_array_equal(rg.normals[k], as_grasp_normal(q, m))
        one = go.Grasp(rg.points[k:k + 1], rg.normals[k:k + 1], mu=0.5)
        ref = ref_touch(obj, rg.points[k], rg.normals[k], R)
        if ref is None:
            outcomes.append("none")
            with pytest.raises(GraspOptError, match="contact 0: .*no place within 12.7 mm"):
                touch_once(obj, one, R)
            continue
        out = touch_once(obj, one, R)
        outcomes.append("kept" if ref[2] == 0 else "slid")
        if ref[2] == 0:
            assert out is one
        else:
            assert f"contact 0 slid {ref[2] * 1e3:+.1f} mm" in out.info["construction"]
        np.testing.assert_array_equal(out.points[0], ref[0])
        np.testing.assert_array_equal(out.normals[0], as_grasp_normal(*ref[:2]))
    assert {"slid", "none"} & set(outcomes)  # some contact needed the search


def shallow_dent():
    """A rectangle whose bottom edge dips by 3 degrees either side of a reflex vertex: a
    fingertip there touches both sides 0.7 mm apart, one touch (when no end margin)."""
    h = 0.03 * np.tan(np.radians(1.5))
    return go.Object2D([[0, 0], [0.03, h], [0.06, 0], [0.06, 0.04], [0, 0.04]])


@pytest.mark.parametrize(("clearance", "end_margin", "max_shift"),
                         [(1e-3, 0.0, None), (3e-3, 4e-3, 6e-3), (2e-3, 0.0, 4e-3)])
@pytest.mark.parametrize("name", ["star_5", "shallow_dent"])
def test_other_lengths_follow_the_trial_loop(name, clearance, end_margin, max_shift):
    obj = (shallow_dent() if name == "shallow_dent" else
           go.as_object(ROOT / f"problems/objects/{name}.json")).transformed(0.3, (0.1, 0.2), 1.1)
    P, N = _starts(obj, 10)
    extra = [obj.walk(0, 0.0, x) for x in np.linspace(0.025, 0.035, 11) * 1.1]
    P = np.vstack((P, [e[0] for e in extra]))
    N = np.vstack((N, [e[1] for e in extra]))
    rg = reachable(obj, go.Grasp(P, N, mu=0.5), R)
    outcomes = []
    for k in range(rg.k):
        one = go.Grasp(rg.points[k:k + 1], rg.normals[k:k + 1], mu=0.5)
        ref = ref_touch(obj, rg.points[k], rg.normals[k], R, clearance, end_margin, max_shift)
        try:
            out = touch_once(obj, one, R, clearance, end_margin, max_shift)
        except GraspOptError:
            assert ref is None
            outcomes.append("none")
            continue
        assert ref is not None
        outcomes.append("kept" if ref[2] == 0 else "slid")
        np.testing.assert_array_equal(out.points[0], ref[0])
        np.testing.assert_array_equal(out.normals[0], as_grasp_normal(*ref[:2]))


def _candidates(s):
    rows = []
    for gen in DEFAULT_GENERATORS[:-1]:  # the fallbacks repeat the same constructions
        for c in gen(s):
            g = c.grasp
            rows.append((c.provenance, c.error, None if g is None else
                         (g.points.tobytes(), g.normals.tobytes())))
    return rows


def test_the_run_memo_does_not_leak_across_objects():
    # B is A with a bump 6 mm along the edge from A's contact 0: the same selected grasp
    # (the same contact bits) must be checked and slid on B's boundary, not A's
    a = go.Object2D([[0, 0], [0.06, 0], [0.06, 0.06], [0, 0.06]])
    b = go.Object2D([[0, 0], [0.06, 0], [0.06, 0.06], [0, 0.06], [0, 0.0375], [0.001, 0.0365],
                     [0, 0.0355]])
    ga = go.select_grasp(a)
    assert np.allclose(ga.points[0], [0, 0.03])
    ma, mb = maximal_inscribed_circle(a), maximal_inscribed_circle(b)
    fresh_b = _candidates(Setting(b, H, mb, ga, 0.5))
    sa = Setting(a, H, ma, ga, 0.5)
    first_a = _candidates(sa)
    after_a = _candidates(Setting(b, H, mb, ga, 0.5))
    assert after_a == fresh_b
    assert first_a != fresh_b  # the bump matters (so a shared memo would be caught)
    assert _candidates(sa) == first_a  # a Setting's memo answers as the first pass did


@pytest.mark.parametrize("boxed", [False, True])
@pytest.mark.parametrize(("clearance", "end_margin"), [(CLEAR, MARGIN), (1e-3, 0.0)])
@pytest.mark.parametrize("name", ["shallow_dent", "arc_notch", "noisy_star_100",
                                  "square_with_hole"])
def test_the_prefilter_never_rejects_a_clear_contact(name, clearance, end_margin, boxed,
                                                     monkeypatch):
    if boxed:
        monkeypatch.setattr(slide, "PRUNE_MIN", 0)
    # the batched search checks only the trials clear_candidates keeps: every contact the
    # reference calls clear must be kept (and, with the end margin, some faulty ones are
    # not: else it saves nothing)
    obj = {"shallow_dent": shallow_dent, "arc_notch": arc_notch}.get(
        name, lambda: go.as_object(ROOT / f"problems/objects/{name}.json"))()
    seg = obj.segments
    per = float(np.sum(np.sqrt(seg.length2[seg.ring == 0])))
    P, N = [], []
    for x in np.linspace(0.0, per, 241)[:-1]:
        p, n = ref_reach(obj, *obj.walk(0, 0.0, x), R)
        P.append(p)
        N.append(n)
    P, N = np.array(P), np.array(N)
    kept = clear_candidates(obj, P, N, R, clearance + EPS, end_margin, SEP, SMOOTH)
    clear = np.array([ref_clear(obj, p, n, R, clearance, end_margin)
                      for p, n in zip(P, N, strict=True)])
    assert clear.any()
    assert end_margin == 0 or not kept.all()
    assert not np.any(clear & ~kept), np.flatnonzero(clear & ~kept)
