"""Campaign 1: rigid motions and unit scales of every public call's input.

A planar placement is ``p -> lam R p + t``: a rotation by ``theta``, a translation of
``10**u`` m (up to 1e12 m without a hand, 1e7 m with it) and a scale ``lam`` (1 with a
hand). The untouched answer, moved the same way by this script's own arithmetic (points
rotate, scale and translate; forces rotate; a moment about the object's centroid scales
with ``lam``, and about the frame origin gains ``c x f``), is compared with the moved
input's answer: scalars relative to their size, positions relative to the object's size
``L``, within ``1e-6 + 64 eps |t| / L`` (the precision of a coordinate at ``|t|``). A
different answer is a ``silent wrong``; a refusal of the moved input a ``refused
valid``. 3-D: meshes turned by random rotations, moved and given in mm.
"""

from __future__ import annotations

import functools
from collections.abc import Iterator

import numpy as np
from campaign_common import Outcome, attempt

import graspopt as go

EPS = np.finfo(float).eps
#: no symmetric ties (a regular hexagon's MIC touches six edges: which three
#: select_grasp takes is a tie that rounding decides)
OBJECTS = ("triangle_345", "L_shape", "noisy_star_10")


def rel_tol(offset: float, size: float) -> float:
    """Tolerance relative to an answer's size for an object of ``size`` (m) at
    ``offset`` (m)."""
    return 1e-6 + 64 * EPS * offset / size


def _rot(th: float) -> np.ndarray:
    c, s = np.cos(th), np.sin(th)
    return np.array([[c, -s], [s, c]])


def _cross(p: np.ndarray, f: np.ndarray) -> np.ndarray:
    return p[..., 0] * f[..., 1] - p[..., 1] * f[..., 0]


class Place:
    """A placement ``p -> lam R p + t`` of points, normals and wrenches."""

    def __init__(self, th: float, t: np.ndarray, lam: float):
        self.R, self.t, self.lam = _rot(th), np.asarray(t, float), float(lam)

    def p(self, x: np.ndarray) -> np.ndarray:
        return self.lam * np.asarray(x) @ self.R.T + self.t

    def n(self, x: np.ndarray) -> np.ndarray:
        return np.asarray(x) @ self.R.T

    def wrench(self, w_c: np.ndarray, c: np.ndarray) -> np.ndarray:
        """A wrench about the object's point ``c`` (unplaced) -> about the origin of the
        placed frame."""
        f = w_c[..., :2] @ self.R.T
        m = self.lam * w_c[..., 2] + _cross(self.p(c), f)
        return np.concatenate([f, m[..., None]], axis=-1)


def _close(a, b, tol: float, scale: float | None = None) -> str:
    a, b = np.asarray(a, float), np.asarray(b, float)
    if a.shape != b.shape:
        return f"shape {a.shape} against {b.shape}"
    if a.dtype == bool or b.dtype == bool:
        return "" if np.array_equal(a, b) else f"{a.tolist()} against {b.tolist()}"
    fin = np.isfinite(a) & np.isfinite(b)
    if not np.array_equal(np.isfinite(a), np.isfinite(b)):
        return f"{a.tolist()} against {b.tolist()}"
    s = scale if scale is not None else max(float(np.abs(b[fin]).max(initial=0.0)), 1e-300)
    err = float(np.abs(a[fin] - b[fin]).max(initial=0.0))
    return "" if err <= tol * s else f"off by {err / s:.3g} (relative), tolerance {tol:.3g}"


@functools.cache
def _setup(name: str):
    obj = go.as_object(f"problems/objects/{name}.json")
    g = go.select_grasp(obj, mu=0.5)
    c = np.asarray(obj.centroid, float)
    L = float(np.ptp(obj.exterior, axis=0).max())
    rng = np.random.default_rng(len(name))
    dirs = rng.normal(size=(4, 3))
    dirs[:, 2] *= L
    return obj, g, c, L, dirs


def _placed_object(obj, P: Place):
    holes = [P.p(h) for h in getattr(obj, "holes", ())]
    return go.as_object({"exterior": P.p(obj.exterior), "holes": holes})


def _matched(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a``'s rows reordered to match ``b``'s (nearest first)."""
    idx = [int(np.argmin(np.linalg.norm(a - r, axis=1))) for r in b]
    return a[idx]


# size: one comparison per public call, each a few lines
def _planar_checks(name: str, P: Place, off: float) -> Iterator[tuple[str, str | None]]:
    """(call, what is wrong or "" or None when the moved input was refused)."""
    obj, g, c, L, dirs = _setup(name)
    tol = rel_tol(off, P.lam * L)  # the placed object's size
    lim = {"f_max": 10.0}
    how, o2 = attempt(lambda: _placed_object(obj, P))
    if how != "value":
        # refused as below its coordinates' precision (documented) where the answers
        # could not be within 0.1 % anyway; else a valid placement refused
        yield "as_object", "" if tol > 1e-3 and "precision" in str(o2) else None
        return
    r0 = go.maximal_inscribed_circle(obj)
    how, r1 = attempt(lambda: go.maximal_inscribed_circle(o2))
    yield "maximal_inscribed_circle", None if how != "value" else (
        _close(r1.radius, P.lam * r0.radius, tol) or
        _close(r1.center, P.p(r0.center), tol, P.lam * L))
    how, g2 = attempt(lambda: go.select_grasp(o2, mu=0.5))
    yield "select_grasp", None if how != "value" else (
        _close(_matched(g2.points, P.p(g.points)), P.p(g.points), tol, P.lam * L))
    gm = go.Grasp(P.p(g.points), P.n(g.normals), mu=0.5, model=g.model)
    k0, k1 = go.force_closure(g), attempt(lambda: go.force_closure(gm))
    yield "force_closure (origin (0, 0))", None if k1[0] != "value" else \
        _close(k1[1].closed, k0.closed, 0)
    go_ = go.Grasp(P.p(g.points), P.n(g.normals), mu=0.5, model=g.model,
                   origin=P.p(g.origin))
    k2 = attempt(lambda: go.force_closure(go_))
    yield "force_closure (origin moved)", None if k2[0] != "value" else \
        _close(k2[1].closed, k0.closed, 0)
    w = np.array([0.3, -0.2, 0.004 * L / 0.05])
    d0 = go.distribute_forces(g, w + [0, 0, _cross(c, w[:2])], **lim)
    how, d1 = attempt(lambda: go.distribute_forces(gm, P.wrench(w, c), **lim))
    yield "distribute_forces", None if how != "value" else (
        _close(d1.feasible, d0.feasible, 0) or
        (_close(d1.normal, d0.normal, max(tol, 1e-5)) if d0.feasible else ""))
    about0 = dirs + np.c_[np.zeros((len(dirs), 2)), _cross(c, dirs[:, :2])]
    s0 = go.max_wrench_scale(g, about0, **lim)
    how, s1 = attempt(lambda: go.max_wrench_scale(gm, P.wrench(dirs, c), **lim))
    yield "max_wrench_scale", None if how != "value" else _close(s1, s0, max(tol, 1e-5))
    fin = np.isfinite(s0)
    W = np.vstack([0.9 * s0[fin, None] * dirs[fin], 1.1 * s0[fin, None] * dirs[fin]])
    about = W + np.c_[np.zeros((len(W), 2)), _cross(c, W[:, :2])]
    b0 = go.withstands(g, about, **lim)
    how, b1 = attempt(lambda: go.withstands(gm, P.wrench(W, c), **lim))
    yield "withstands", None if how != "value" else _close(b1, b0, 0)
    sc0 = go.score_grasps(obj, [g], directions=about0, **lim)
    how, sc1 = attempt(lambda: go.score_grasps(o2, [gm], directions=P.wrench(dirs, c), **lim))
    yield "score_grasps", None if how != "value" else (
        _close(sc1.closed, sc0.closed, 0) or _close(sc1.scale, sc0.scale, max(tol, 1e-5)))


def _pipeline_check(name: str, P: Place, off: float) -> tuple[str, str | None]:
    obj, *_ = _setup(name)
    r0 = _pipeline_ref(name)
    how, r1 = attempt(lambda: go.run_pipeline(_placed_object(obj, P)))
    if how != "value":
        return "run_pipeline", None
    if r1.success != r0.success:
        return "run_pipeline", f"success {r1.success}, untouched {r0.success}"
    return "run_pipeline", ""


@functools.cache
def _pipeline_ref(name: str):
    obj, *_ = _setup(name)
    return go.run_pipeline(obj)


def _placements(rng: np.random.Generator, n: int, hand: bool) -> Iterator[tuple[Place, float]]:
    top = 7.0 if hand else 12.0
    for k in range(n):
        u = rng.uniform(-3, top) if k else top  # the farthest once
        lam = 1.0 if hand else float(rng.choice([1e-3, 1e-2, 0.0254, 1.0, 100.0]))
        # the scene in other units, within 1e12 in number
        t = min(lam, 1.0) * 10.0 ** u * rng.normal(size=2) / np.sqrt(2)
        yield Place(rng.uniform(0, 2 * np.pi), t, lam), float(np.linalg.norm(t))


def _outcome(case: str, wrong: str | None) -> Outcome:
    if wrong is None:
        return Outcome(case, "refused valid", "the moved input was refused")
    return Outcome(case, "silent wrong", wrong) if wrong else Outcome(case, "ok")


def _mesh_checks(rng: np.random.Generator, n: int, heavy: int) -> Iterator[Outcome]:
    """as_mesh, select_grasp_plane and (``heavy`` cases) grasp_mesh and simulate."""
    import trimesh
    from scipy.spatial.transform import Rotation

    box = trimesh.creation.box((0.04, 0.06, 0.1))
    V, F = np.asarray(box.vertices), np.asarray(box.faces)
    m0 = go.as_mesh((V, F))
    p0 = go.select_grasp_plane(m0, n_evaluate=4)
    gm0 = go.grasp_mesh(m0, max_planes=1) if heavy else None
    for k in range(n):
        # the plane search takes the mesh's own z as a candidate (meshes are given
        # upright): turned about z for it, any rotation for the rest
        about_z = k % 2 == 0
        R = Rotation.from_rotvec([0, 0, rng.uniform(0, 2 * np.pi)]).as_matrix() if about_z \
            else Rotation.random(random_state=rng).as_matrix()
        t = 10.0 ** rng.uniform(-3, 12 if k % 2 else 6) * rng.normal(size=3) / np.sqrt(3)
        mm = k % 3 == 0
        V2 = (V @ R.T + t) * (1e3 if mm else 1.0)
        case = f"|t|={np.linalg.norm(t):.2g} m{' in mm' if mm else ''}"
        how, m1 = attempt(lambda V2=V2, mm=mm: go.as_mesh((V2, F), units="mm" if mm else "m"))
        if how != "value":
            yield Outcome(f"as_mesh {case}", "refused valid", str(m1)[:120])
            continue
        tol = rel_tol(float(np.linalg.norm(t)), 0.1)
        yield _outcome(f"as_mesh {case}", _close(m1.volume(), m0.volume(), tol) or
                       _close(m1.center_mass(), m0.center_mass() @ R.T + t, tol, 0.1))
        if np.linalg.norm(t) > 1e7 or not about_z:
            continue  # the hand's reach: the plane search places the hand
        how, p1 = attempt(lambda m1=m1: go.select_grasp_plane(m1, n_evaluate=4))
        radii = lambda planes: np.sort([q.mic_radius for q in planes])  # noqa: E731
        yield _outcome(f"select_grasp_plane {case}", None if how != "value" else (
            _close(len(p1), len(p0), 0) or _close(radii(p1), radii(p0), 1e-4) or
            _close(p1[0].mic_radius, p0[0].mic_radius, 1e-4)))
        if k < heavy:
            how, g1 = attempt(lambda m1=m1: go.grasp_mesh(m1, max_planes=1))
            yield _outcome(f"grasp_mesh {case}", None if how != "value" else (
                "" if g1.success == gm0.success else
                f"success {g1.success}, untouched {gm0.success}"))


def _sim_checks(rng: np.random.Generator, n: int) -> Iterator[Outcome]:
    obj, *_ = _setup("triangle_345")
    how, s0 = attempt(lambda: go.simulate(obj, directions=2, laws=("fixed",)))
    if how != "value":
        yield Outcome("simulate (untouched)", "refused valid", str(s0)[:120])
        return
    for P, off in _placements(rng, n, hand=True):
        P.t = P.t / max(1.0, off / 10.0)  # within 10 m: MuJoCo's float32 contacts
        o2 = _placed_object(obj, P)
        how, s1 = attempt(lambda o2=o2: go.simulate(o2, directions=2, laws=("fixed",)))
        held = lambda s: (s.success, s.execution.get("held"))  # noqa: E731
        yield _outcome(f"simulate |t|={np.linalg.norm(P.t):.2g} m",
                       None if how != "value" else
                       ("" if held(s1) == held(s0) else f"{held(s1)} against {held(s0)}"))


def motion_cases(mode: str) -> Iterator[Outcome]:
    """Every public call's answer under rigid motions and unit scales."""
    quick = mode == "quick"
    rng = np.random.default_rng(31)
    for name in OBJECTS:
        for P, off in _placements(rng, 4 if quick else 30, hand=False):
            for call, wrong in _planar_checks(name, P, off):
                yield _outcome(f"{call} {name} |t|={off:.2g} m lam={P.lam:g}", wrong)
        for P, off in _placements(rng, 1 if quick else 6, hand=True):
            call, wrong = _pipeline_check(name, P, off)
            yield _outcome(f"{call} {name} |t|={off:.2g} m", wrong)
    yield from _mesh_checks(rng, 4 if quick else 24, heavy=1 if quick else 4)
    yield from _sim_checks(rng, 1 if quick else 4)
