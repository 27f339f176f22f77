"""Mesh input that cannot be trusted, refused or repaired: numbers, faces, winding, bodies.

:func:`as_mesh <graspopt.geometry.mesh.as_mesh>` calls these in order:

- :func:`vertex_array` and :func:`face_array`: real finite numbers of shape (V, 3)
  within :data:`MAX_COORDINATE` (m), integer faces (F, 3) indexing existing vertices;
  complex, string, boolean, ragged or non-integer input is refused, never coerced;
- :func:`drop_bad_faces`: degenerate (zero-area) and duplicate faces (the same three
  vertices after merging, either orientation) removed while they are at most
  :data:`MAX_BAD_FACE_SHARE` of the faces, refused beyond (the YCB scans have under
  0.05 %);
- :func:`resolve_bodies`: several closed bodies: one nested in another with the
  opposite orientation in the input is a cavity (kept); nested with the same
  orientation is a solid inside a solid (dropped: their union is the outer one); two
  bodies whose surfaces cross (a vertex of one inside the other and one outside, or an
  edge of one through a face of the other) are refused, however many bodies: the pairs
  come from a broad phase of bounding boxes and every edge-triangle pair whose boxes
  meet is tested exactly (:mod:`graspopt.geometry.overlap`); the vertex test, which
  tells nested from apart, samples at most 200 vertices of a body (no boolean engine
  here to union them, and the even-odd rule of slicing would cut their overlap out);
- :func:`orient`: the winding made consistent in each body (trimesh's
  ``fix_winding``) and each closed body turned outward (positive signed volume), or
  inward when nested in an odd number of others (a cavity), so a reversed triangle
  or a mesh turned inside out gives the volume and centre of mass of the solid.

Every refusal is an :class:`~graspopt.errors.InvalidObjectError` naming the defect.
"""

from __future__ import annotations

import numpy as np

from ..errors import InvalidObjectError
from .overlap import box_pairs, edges_cross

__all__ = ["MAX_COORDINATE", "MAX_BAD_FACE_SHARE", "vertex_array", "face_array", "winding_numbers",
           "drop_bad_faces", "orient", "resolve_bodies"]

#: Largest coordinate magnitude accepted (m; the placements graspopt documents).
MAX_COORDINATE = 1e12
#: Largest share of degenerate plus duplicate faces repaired (removed); beyond, refused.
MAX_BAD_FACE_SHARE = 0.05


def _kind(lab: str, what: str, x: object) -> np.ndarray:
    if isinstance(x, (str, bytes)):
        raise InvalidObjectError(f"{lab}: {what} must be numbers, got the string {x!r}"[:200])
    try:
        a = np.asarray(x)
    except (ValueError, TypeError) as e:  # ragged nesting
        raise InvalidObjectError(f"{lab}: {what} must be a rectangular array of numbers "
                                 f"(ragged rows?): {e}"[:300]) from e
    if a.dtype == object:
        raise InvalidObjectError(f"{lab}: {what} must be a rectangular array of numbers "
                                 "(ragged rows or non-numbers)")
    if a.dtype.kind == "c":
        raise InvalidObjectError(f"{lab}: {what} must be real numbers, got complex values "
                                 "(the imaginary part is not dropped)")
    if a.dtype.kind not in "iuf":
        raise InvalidObjectError(f"{lab}: {what} must be numbers, got dtype {a.dtype}")
    return a


def vertex_array(V: object, lab: str, bound: float = MAX_COORDINATE) -> np.ndarray:
    """Vertices as a float (V, 3) array: real, finite, within ``bound`` (m; default
    :data:`MAX_COORDINATE`; ``np.inf`` for numbers in another unit, checked again once
    in metres)."""
    a = _kind(lab, "vertices", V)
    if a.size == 0:
        raise InvalidObjectError(f"{lab} is empty (no vertices)")
    if a.ndim != 2 or a.shape[1] != 3:
        raise InvalidObjectError(f"{lab}: vertices must have shape (V, 3), got {a.shape}")
    a = a.astype(float)
    bad = ~np.isfinite(a)
    if bad.any():
        i = int(np.flatnonzero(bad.any(axis=1))[0])
        what = "NaN" if np.isnan(a).any() else "inf"
        raise InvalidObjectError(f"{lab}: {int(bad.any(axis=1).sum())} vertices are not "
                                 f"finite ({what}), the first vertex {i}: {a[i].tolist()}")
    big = float(np.abs(a).max()) if a.size else 0.0
    if big > bound:
        raise InvalidObjectError(f"{lab}: coordinates up to {big:.3g} m; at most "
                                 f"{bound:g} m in magnitude are accepted (wrong units?)")
    return a


def face_array(F: object, n_vertices: int, lab: str) -> np.ndarray:
    """Faces as an int (F, 3) array of indices into ``n_vertices`` vertices."""
    a = _kind(lab, "faces", F)
    if a.size == 0:
        raise InvalidObjectError(f"{lab} is empty (no faces)")
    if a.ndim != 2 or a.shape[1] != 3:
        raise InvalidObjectError(f"{lab}: faces must have shape (F, 3) (triangles), got "
                                 f"{a.shape}")
    if a.dtype.kind == "f" and not (np.all(np.isfinite(a)) and np.all(a == np.round(a))):
        raise InvalidObjectError(f"{lab}: faces must be integer vertex indices")
    if a.size and (a.min() < 0 or a.max() >= n_vertices):
        raise InvalidObjectError(f"{lab}: faces index vertices outside 0..{n_vertices - 1} "
                                 f"(missing vertices; got indices {int(a.min())}.."
                                 f"{int(a.max())})")
    return a.astype(np.int64)


def drop_bad_faces(m, lab: str) -> None:
    """Remove degenerate and duplicate faces of the (merged) trimesh ``m`` in place, or
    refuse when they are more than :data:`MAX_BAD_FACE_SHARE` of the faces."""
    F = np.asarray(m.faces)
    T = np.asarray(m.vertices)[F]
    scale = float(np.ptp(np.asarray(m.vertices), axis=0).max())
    area2 = np.linalg.norm(np.cross(T[:, 1] - T[:, 0], T[:, 2] - T[:, 0]), axis=1)
    good = area2 > 1e-12 * scale**2
    if not good.any():
        raise InvalidObjectError(f"{lab}: every face is degenerate (zero area)")
    _, first = np.unique(np.sort(F, axis=1), axis=0, return_index=True)
    unique = np.zeros(len(F), bool)
    unique[first] = True
    keep = good & unique
    n_deg, n_dup = int((~good).sum()), int((good & ~unique).sum())
    if n_deg + n_dup > MAX_BAD_FACE_SHARE * len(F):
        raise InvalidObjectError(
            f"{lab}: {n_deg} degenerate and {n_dup} duplicate faces of {len(F)} "
            f"({(n_deg + n_dup) / len(F):.1%}); at most {MAX_BAD_FACE_SHARE:.0%} are "
            "repaired (removed): clean the mesh (e.g. in MeshLab)")
    if not keep.all():
        m.update_faces(keep)
        m.remove_unreferenced_vertices()


def _body_faces(m) -> list[np.ndarray]:
    """Face indices of each connected body (shared edges)."""
    import trimesh

    return [np.asarray(c) for c in trimesh.graph.connected_components(
        m.face_adjacency, nodes=np.arange(len(m.faces)), min_len=1)]


def _body_stats(V: np.ndarray, F: np.ndarray, bodies: list[np.ndarray]
                ) -> tuple[list[bool], list[float]]:
    """Whether each body is closed (every edge shared by exactly two of its faces, as
    trimesh's ``is_watertight``) and its signed volume (m^3), all bodies at once."""
    label = np.empty(len(F), np.int64)
    for k, b in enumerate(bodies):
        label[b] = k
    T = V[F]
    vol = np.bincount(label, np.einsum("ij,ij->i", T[:, 0], np.cross(T[:, 1], T[:, 2])),
                      minlength=len(bodies)) / 6.0
    E = np.sort(F[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    lab3, nv = np.repeat(label, 3), int(F.max()) + 1
    if len(bodies) * nv * nv < 2**62:  # (body, edge) as one integer: a fast 1-D unique
        key = (lab3 * nv + E[:, 0]) * nv + E[:, 1]
        u, cnt = np.unique(key, return_counts=True)
        body_of = u // (nv * nv)
    else:
        u, cnt = np.unique(np.column_stack([lab3, E]), axis=0, return_counts=True)
        body_of = u[:, 0]
    bad = np.bincount(body_of[cnt != 2], minlength=len(bodies)) > 0
    return (~bad).tolist(), vol.tolist()


def _signed_volume(V: np.ndarray, F: np.ndarray) -> float:
    T = V[F]
    return float(np.einsum("ij,ij->i", T[:, 0], np.cross(T[:, 1], T[:, 2])).sum() / 6.0)


def winding_numbers(T: np.ndarray, P: np.ndarray) -> np.ndarray:
    """Generalised winding numbers ``(n,)`` of the triangles ``T`` (f, 3, 3) (m) about
    the points ``P`` (n, 3) (m): 1 inside a closed outward surface, 0 outside (the
    solid angles of the triangles, Van Oosterom and Strackee, summed over 4 pi)."""
    out = np.empty(len(P))
    for i, q in enumerate(P):
        a, b, c = (T[:, k] - q for k in range(3))
        la, lb, lc = (np.linalg.norm(v, axis=1) for v in (a, b, c))
        det = np.einsum("ij,ij->i", a, np.cross(b, c))
        den = (la * lb * lc + np.einsum("ij,ij->i", a, b) * lc +
               np.einsum("ij,ij->i", b, c) * la + np.einsum("ij,ij->i", c, a) * lb)
        out[i] = np.arctan2(det, den).sum() / (2 * np.pi)
    return out


def _winding(V: np.ndarray, F: np.ndarray, P: np.ndarray) -> np.ndarray:
    """Generalised winding numbers of the surface (V, F) about points P (n, 3)."""
    return winding_numbers(V[F], P)


def _inside_share(V, Fi, Fj, max_points: int = 200) -> float:
    """Share of body j's vertices (a seeded sample of at most ``max_points``) inside the
    closed surface of body i: absolute winding number above 3/4 inside, below 1/4
    outside; those between (on the surface: touching bodies) are not counted."""
    vj = np.unique(Fj)
    if len(vj) > max_points:
        vj = np.random.default_rng(0).choice(vj, max_points, replace=False)
    # nudged towards body j's centre: a vertex exactly on body i's surface (touching
    # bodies) has no winding number; moved 1e-6 of j's size it is off the surface
    P = V[vj]
    cj = V[np.unique(Fj)].mean(axis=0)
    P = P + 1e-6 * (cj - P)
    w = np.abs(_winding(V, Fi, P))
    n_in, n_out = int(np.sum(w > 0.75)), int(np.sum(w < 0.25))
    return n_in / (n_in + n_out) if n_in + n_out else 0.0


def _crosses(V: np.ndarray, Fi: np.ndarray, Fj: np.ndarray, lo: np.ndarray,
             hi: np.ndarray) -> bool:
    """Whether the surfaces ``Fi`` and ``Fj`` cross (an edge of either strictly through
    a triangle of the other), among their faces that meet the box ``[lo, hi]`` (m)."""
    def near(Fx: np.ndarray) -> np.ndarray:
        T = V[Fx]
        return Fx[np.all(T.max(axis=1) >= lo, axis=1) & np.all(T.min(axis=1) <= hi, axis=1)]

    Fi, Fj = near(Fi), near(Fj)
    if len(Fi) == 0 or len(Fj) == 0:
        return False
    return edges_cross(V, Fj, Fi) or edges_cross(V, Fi, Fj)


def _relation(V: np.ndarray, Fi: np.ndarray, Fj: np.ndarray, box_i: tuple,
              box_j: tuple) -> str:
    """How closed body j (not the larger) lies against closed body i: ``"inside"``,
    ``"apart"`` or ``"overlap"`` (their surfaces cross)."""
    share = _inside_share(V, Fi, Fj)
    if 0.0 < share < 1.0:
        return "overlap"
    lo, hi = np.maximum(box_i[0], box_j[0]), np.minimum(box_i[1], box_j[1])
    if _crosses(V, Fi, Fj, lo, hi):
        return "overlap"
    return "inside" if share == 1.0 else "apart"


def _boxes(V: np.ndarray, F: np.ndarray, bodies: list[np.ndarray]
           ) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper corners (B, 3) of each body's bounding box (m)."""
    T = [V[F[b]].reshape(-1, 3) for b in bodies]
    return np.array([t.min(axis=0) for t in T]), np.array([t.max(axis=0) for t in T])


def resolve_bodies(m, lab: str, max_bodies: int | None = None) -> None:
    """Several closed bodies of ``m`` (winding made consistent per body): drop solids
    nested in a solid, keep cavities, refuse bodies that overlap; see the module
    docstring. Every pair of bodies whose boxes meet is tested, however many bodies
    (``max_bodies`` is ignored: it was the old bound, kept so calls keep working)."""
    import trimesh

    trimesh.repair.fix_winding(m)
    bodies = _body_faces(m)
    if len(bodies) < 2:
        return
    V, F = np.asarray(m.vertices), np.asarray(m.faces)
    closed, vol = _body_stats(V, F, bodies)
    lo, hi = _boxes(V, F, bodies)
    drop: set[int] = set()
    for ia, ib in box_pairs(lo, hi):
        for a, b in zip(ia.tolist(), ib.tolist(), strict=True):
            if not (closed[a] and closed[b]):
                continue
            # the smaller in the larger (both ways when equal, as a cavity may be)
            for i, j in ((a, b), (b, a)):
                if abs(vol[j]) > abs(vol[i]):
                    continue
                rel = _relation(V, F[bodies[i]], F[bodies[j]], (lo[i], hi[i]),
                                (lo[j], hi[j]))
                if rel == "overlap":
                    raise InvalidObjectError(
                        f"{lab}: two of its {len(bodies)} bodies overlap (their surfaces "
                        "cross): slicing would cut the overlap out; union them first (e.g. "
                        "trimesh.boolean.union with manifold3d, or MeshLab)")
                if rel == "inside" and vol[i] * vol[j] > 0:  # a solid in a solid
                    drop.add(j)
    if drop:
        keep = np.ones(len(F), bool)
        for j in drop:
            keep[bodies[j]] = False
        m.update_faces(keep)
        m.remove_unreferenced_vertices()


def _depths(V: np.ndarray, F: np.ndarray, bodies: list[np.ndarray], closed: list[bool],
            P: np.ndarray) -> np.ndarray:
    """How many other closed bodies hold each closed body's point ``P[k]`` (m), only
    those whose boxes hold it tested."""
    depth = np.zeros(len(bodies), int)
    lo, hi = _boxes(V, F, bodies)
    for ik, ib in box_pairs(P, P, lo, hi):
        for k, i in zip(ik.tolist(), ib.tolist(), strict=True):
            if k != i and closed[k] and closed[i]:
                depth[k] += abs(_winding(V, F[bodies[i]], P[k:k + 1])[0]) > 0.5
    return depth


def orient(m, max_bodies: int | None = None) -> None:
    """Consistent winding in each body, and each closed body oriented by its nesting
    depth: outward (positive signed volume) at even depth, inward (a cavity) at odd
    (``max_bodies`` is ignored: every body's depth is found)."""
    import trimesh

    trimesh.repair.fix_winding(m)
    bodies = _body_faces(m)
    V, F = np.asarray(m.vertices), np.asarray(m.faces).copy()
    closed, vol = _body_stats(V, F, bodies)
    # a vertex of each body nudged off its surface (another body may touch it there)
    P = np.array([V[F[b[0], 0]] + 1e-6 * (V[np.unique(F[b])].mean(axis=0) - V[F[b[0], 0]])
                  for b in bodies])
    depth = _depths(V, F, bodies, closed, P)
    changed = False
    for k, b in enumerate(bodies):
        if not closed[k]:
            continue
        want = -1.0 if depth[k] % 2 else 1.0
        if vol[k] * want < 0:
            F[b] = F[b][:, ::-1]
            changed = True
    if changed:
        m.faces = F
