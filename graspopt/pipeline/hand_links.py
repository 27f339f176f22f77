"""Whether a hand's links and palm clear a mesh at a placement (:func:`link_clearance`).

The mesh route with any hand (:mod:`.hand_mesh`) seats the fingertips on the mesh; the
2-D run it starts from checks the fingertips against the section only, so a link or the
palm can pass through the mesh away from the section plane (issue 29: the barrett and
allegro grasps of YCB meshes that fell out in MuJoCo had links 5 to 25 mm inside the
object at the placement). This is the check, on the hand's own collision geoms.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable

import numpy as np

from ..geometry.mesh import Object3D
from ..hand import Hand, Placement, place_contacts
from ..hand.place import clear_placement
from .mesh_contacts import IndexedMesh

__all__ = ["link_clearance", "link_clearances", "LINK_CLEAR", "LINK_SAMPLE", "approach_palms",
           "clear_links", "APPROACH_ROLLS", "MAX_STEERED", "STEER_PER_ORDER",
           "STEER_SAMPLE"]

#: Spacing (m) of the points sampled along a capsule's axis and on a box's or a cylinder's
#: surface for :func:`link_clearance`.
LINK_SAMPLE = 2e-3
#: The spacing (m) of the links' spheres while :func:`clear_links` steers (a capsule of
#: radius 11 mm covered by spheres 6 mm apart is short of its surface by at most 0.42 mm
#: between them); the placement it returns is measured at :data:`LINK_SAMPLE`.
STEER_SAMPLE = 6e-3
#: Rolls about each approach direction of :func:`approach_palms` (evenly spaced).
APPROACH_ROLLS = 4
#: Placements steered at most by :func:`clear_links` (the given one, then the approaches'
#: end states in rounds over the orders of the fingers: each order's clearest, then each
#: one's second clearest, ...; :data:`STEER_PER_ORDER` of an order at most). Issue 29: on
#: the Robotiq-like gripper's refused mustard bottle the placement that steers clear is
#: the fifth steered (``benchmarks/results/hand_links_probe.md``: 5 steered, +2.19 mm):
#: the clearest before steering is not the clearest after, so several basins are steered.
MAX_STEERED = 6
#: End states of one order of the fingers steered at most (:data:`MAX_STEERED`).
STEER_PER_ORDER = 3
#: The clearance (m) by which the links and palm must clear the mesh (:func:`clear_links`):
#: MuJoCo simulates the mesh as CoACD's convex pieces (:mod:`graspopt.sim.decompose`),
#: which stand out of the mesh, so a link that clears the mesh by less can start inside
#: the pieces (issue 29: links 0.478 and 0.611 mm inside them on the YCB grasps of
#: ``benchmarks/results/hands_ycb.md``, where the mesh was cleared). A fixed 1 mm (the
#: route does not know the pieces: they are the simulation's, and CoACD is optional),
#: above those depths.
LINK_CLEAR = 1e-3


def _geom_samples(kind: str, size: np.ndarray, pos: np.ndarray, R: np.ndarray,
                  step: float) -> tuple[np.ndarray, np.ndarray]:
    """Points ``(n, 3)`` (m) and radii ``(n,)`` (m) whose spheres cover a geom: a sphere's
    centre, a capsule's axis, a box's or a cylinder's surface (radius 0)."""
    if kind == "sphere":
        return pos[None], np.array([size[0]])
    if kind == "capsule":
        n = max(2, int(np.ceil(2 * size[1] / step)) + 1)
        z = np.linspace(-size[1], size[1], n)
        return pos + np.outer(z, R[:, 2]), np.full(n, size[0])
    if kind == "box":
        h = size[:3]
        axes = [np.linspace(-a, a, max(2, int(np.ceil(2 * a / step)) + 1)) for a in h]
        pts = []
        for i in range(3):
            j, k = [x for x in range(3) if x != i]
            A, B = np.meshgrid(axes[j], axes[k], indexing="ij")
            for s in (-h[i], h[i]):
                P = np.zeros((A.size, 3))
                P[:, i], P[:, j], P[:, k] = s, A.ravel(), B.ravel()
                pts.append(P)
        P = np.concatenate(pts)
    else:  # cylinder: its side and its two discs
        r, hz = size[0], size[1]
        na = max(8, int(np.ceil(2 * np.pi * r / step)))
        t = np.linspace(0.0, 2 * np.pi, na, endpoint=False)
        z = np.linspace(-hz, hz, max(2, int(np.ceil(2 * hz / step)) + 1))
        rr = np.linspace(0.0, r, max(2, int(np.ceil(r / step)) + 1))
        side = np.c_[np.repeat(r * np.cos(t)[None], len(z), 0).ravel(),
                     np.repeat(r * np.sin(t)[None], len(z), 0).ravel(),
                     np.repeat(z, na)]
        disc = np.c_[np.outer(rr, np.cos(t)).ravel(), np.outer(rr, np.sin(t)).ravel()]
        P = np.r_[side, np.c_[disc, np.full(len(disc), hz)], np.c_[disc, np.full(len(disc), -hz)]]
    return pos + P @ R.T, np.zeros(len(P))


def _signed(m: Object3D | IndexedMesh, P: np.ndarray, rad: np.ndarray, step: float, tree,
            edge: float, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Clearance ``(n,)`` (m) of spheres ``(P, rad)`` from the mesh: exact (the closest
    point, inside by the closest face's outward normal) for those within ``step`` of it,
    a lower bound for the others (the distance from the nearest mesh vertex, or from the
    mesh's bounding box, less the longest edge ``edge``); inside the mesh, minus the
    distance plus the radius."""
    out = np.linalg.norm(np.maximum(np.maximum(lo - P, P - hi), 0.0), axis=1) - rad
    box = np.flatnonzero(out <= step)
    if len(box):
        dv, _ = tree.query(P[box])
        out[box] = dv - edge - rad[box]
        near = box[out[box] <= step]
        if len(near):
            q, d, face = m.closest_points(P[near])
            nrm = np.asarray(m.trimesh.face_normals, dtype=float)[face]
            inside = np.einsum("ij,ij->i", P[near] - q, nrm) < 0
            out[near] = np.where(inside, -d - rad[near], d - rad[near])
    return out


def link_clearance(m: Object3D, hand: Hand, p: Placement,
                   step: float = LINK_SAMPLE) -> tuple[float, str]:
    """The smallest clearance (m; negative: inside) between the mesh and the hand's links
    and palm at placement ``p`` (mesh frame), and the geom that has it
    (:func:`link_clearances`' least; ``(inf, "")`` for a hand with no such geoms)."""
    c, names = link_clearances(m, hand, p, step)
    if not len(c):
        return float("inf"), ""
    i = int(np.argmin(c))
    return float(c[i]), names[i]


# size: one loop over the hand's geoms, each filtered, covered by spheres and measured
def link_clearances(m: Object3D, hand: Hand, p: Placement,
                    step: float = LINK_SAMPLE) -> tuple[np.ndarray, list[str]]:
    """The clearance (m; negative: inside) between the mesh and each of the hand's links
    and palm at placement ``p`` (mesh frame) ``(g,)``, and their geoms' names.

    The geoms are those the simulation lets meet the object
    (:func:`graspopt.sim.hand_scene.build_hand_scene`): every collidable sphere, capsule,
    box and cylinder of an :class:`~graspopt.hand.MJCFHand` but those on the fingertips'
    bodies (a fingertip's clearance is the seat's and the unused fingertips' check of
    :mod:`.hand_mesh`). Each geom is covered by spheres (:func:`_geom_samples`, ``step``
    apart), each sphere's clearance :func:`_signed`'s (exact within ``step`` of the mesh,
    else a lower bound); a geom none of whose spheres nears the surface is inside when its
    first sphere's centre is (the mesh's winding number); a box or a cylinder also meets
    the mesh where a mesh vertex is inside it. ``(inf, "")`` for a hand with no such
    geoms (one not from an MJCF file)."""
    from scipy.spatial import cKDTree

    from ..hand.mjcf import require_mujoco

    model = getattr(hand, "model", None)
    if model is None or not hasattr(hand, "tip_bodies"):
        return np.zeros(0), []
    mujoco = require_mujoco()
    d = mujoco.MjData(model)
    d.qpos[hand.qpos_adr] = p.q
    mujoco.mj_kinematics(model, d)
    tips = set(np.asarray(hand.tip_bodies).tolist())
    G = mujoco.mjtGeom
    kinds = {int(G.mjGEOM_SPHERE): "sphere", int(G.mjGEOM_CAPSULE): "capsule",
             int(G.mjGEOM_BOX): "box", int(G.mjGEOM_CYLINDER): "cylinder"}
    V = np.asarray(m.vertices, dtype=float)
    T = m.triangles
    edge = float(np.max(np.linalg.norm(T - T[:, [1, 2, 0]], axis=2)))
    tree, lo, hi = cKDTree(V), V.min(axis=0), V.max(axis=0)
    mi = IndexedMesh(m)  # closest points on a broad phase built once per mesh
    out, names = [], []
    for g in range(model.ngeom):
        if not (model.geom_contype[g] or model.geom_conaffinity[g]) or \
                int(model.geom_bodyid[g]) in tips or int(model.geom_type[g]) not in kinds:
            continue
        kind, size = kinds[int(model.geom_type[g])], model.geom_size[g]
        pos = p.to_object(d.geom_xpos[g][None])[0]
        R = p.rotation @ d.geom_xmat[g].reshape(3, 3)
        P, rad = _geom_samples(kind, size, pos, R, step)
        c = _signed(mi, P, rad, step, tree, edge, lo, hi)
        cl = float(np.min(c))
        if cl > step and np.all(P[0] >= lo) and np.all(P[0] <= hi) and \
                m.winding_number(P[:1])[0] > 0.5:  # wholly inside
            cl = -cl
        if kind in ("box", "cylinder"):
            loc = (V - pos) @ R  # mesh vertices in the geom's frame
            hit = (np.all(np.abs(loc) <= size[:3], axis=1) if kind == "box" else
                   (np.hypot(loc[:, 0], loc[:, 1]) <= size[0]) & (np.abs(loc[:, 2]) <= size[1]))
            cl = min(cl, -1e-9) if np.any(hit) else cl
        out.append(cl)
        names.append(mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom{g}")
    return np.asarray(out, dtype=float), names


def approach_palms(hand: Hand, targets: np.ndarray, fingers: tuple) -> list[tuple]:
    """Starting palm poses ``(R, t)`` that approach fingertip-centre targets ``(k, 3)``
    (m) from six directions, :data:`APPROACH_ROLLS` rolls each: the hand's approach axis
    (its ``+z``, the fingers' direction at ``q = 0``) along plus and minus the normal of
    the targets' best-fit plane and plus and minus its two in-plane axes, the fingertips
    ``fingers`` at mid-range joints centred on the targets."""
    lo, hi = np.asarray(hand.joint_range, dtype=float).T
    lo, hi = np.where(np.isfinite(lo), lo, -np.pi), np.where(np.isfinite(hi), hi, np.pi)
    c0 = hand.fingertips((lo + hi) / 2)[list(fingers)].mean(axis=0)
    T = np.asarray(targets, dtype=float)
    _, _, Vt = np.linalg.svd(T - T.mean(axis=0))
    Vt = np.r_[Vt, np.eye(3)][:3] if len(Vt) < 3 else Vt
    out = []
    for a in (Vt[2], -Vt[2], Vt[0], -Vt[0], Vt[1], -Vt[1]):
        x0 = np.cross(a, [1.0, 0.0, 0.0] if abs(a[0]) < 0.9 else [0.0, 1.0, 0.0])
        x0 /= np.linalg.norm(x0)
        for psi in 2 * np.pi * np.arange(APPROACH_ROLLS) / APPROACH_ROLLS:
            x = np.cos(psi) * x0 + np.sin(psi) * np.cross(a, x0)
            R = np.column_stack([x, np.cross(a, x), a])
            out.append((R, T.mean(axis=0) - R @ c0))
    return out


# size: the given placement, then the other approaches' by clearance, each steered once
def clear_links(m: Object3D, hand: Hand, p: Placement, contacts: tuple,
                free_clearance: Callable, margin: float, rounds: int,
                steer_depth: float, seen: set | None = None, clear_by: float = LINK_CLEAR
                ) -> tuple[Placement, float, float, str, dict]:
    """A placement on ``contacts`` (points, inward normals ``(k, 3)``, mesh frame) whose
    unused fingertips (``free_clearance(placement)``, m) clear the mesh ``m`` and whose
    links and palm (:func:`link_clearance`) clear it by more than ``clear_by`` (m,
    :data:`LINK_CLEAR`): ``p`` when it does; else the hand placed anew from
    :func:`approach_palms`' poses with the same fingers on the contacts in every order
    (those whose fingertips have the same radii: the contacts stay seated), every
    reachable end state ranked on spheres :data:`STEER_SAMPLE` apart and the clearest of
    each order measured; then the given one, those (clearest first), and each order's
    next clearest in rounds (:data:`STEER_PER_ORDER` of an order), at most
    :data:`MAX_STEERED`, none deeper than ``steer_depth`` (m) inside, steered along the
    fingertips' null space, the first that clears returned
    (:func:`~graspopt.hand.place.clear_placement`: the least of the unused fingertips',
    each link's beyond ``clear_by`` and the fingers' self-clearance raised together,
    a max-min) towards ``margin`` (m) for at most ``rounds`` gradients. ``seen``: the
    contacts (to 0.1 mm) and the set of fingers whose approaches were tried before (a set this adds
    to; those are not tried again: the same contacts give the same end states).

    Returns
    -------
    placement, free, link, geom, info
        The placement (when none clears, the clearest one found, or ``p``), its
        fingertips' and links' clearances (m), the geom of the least link clearance, and
        ``info``: ``approaches`` (end states tried), ``steered`` (placements steered).
    """
    clear = free_clearance(p)
    link, geom = link_clearance(m, hand, p)
    info = {"approaches": 0, "steered": 0}
    if clear > 0 and link > clear_by:
        return p, clear, link, geom, info

    def measure(x: Placement) -> tuple[float, float, float, str]:
        """``(the least of the three clearances, free, link, link geom)`` (m; the links'
        beyond ``clear_by``)."""
        f = free_clearance(x)
        lk, g = link_clearance(m, hand, x)
        return min(f, lk - clear_by, float(hand.self_clearance(x.q))), f, lk, g

    def rank(x: Placement) -> float:
        """:func:`measure`'s least on the spheres :data:`STEER_SAMPLE` apart (m)."""
        lk = link_clearances(m, hand, x, STEER_SAMPLE)[0]
        return min(free_clearance(x), float(np.min(lk, initial=np.inf)) - clear_by,
                   float(hand.self_clearance(x.q)))

    def each(x: Placement) -> np.ndarray:
        """Every clearance the steering raises (m): the free fingertips', each link's
        beyond ``clear_by`` (spheres :data:`STEER_SAMPLE` apart), the self-clearance."""
        return np.r_[free_clearance(x), link_clearances(m, hand, x, STEER_SAMPLE)[0] - clear_by,
                     float(hand.self_clearance(x.q))]

    pts, nrm = (np.asarray(a, dtype=float) for a in contacts)
    radii = np.asarray(hand.tip_radii, dtype=float)
    key = (tuple(sorted(p.fingers)), np.round(pts, 4).tobytes())
    others = []
    if seen is None or key not in seen:  # every order of the same fingers on the contacts
        for fi in [tuple(p.fingers)] + [  # (fingertips of the same radius: still seated)
                f for f in itertools.permutations(p.fingers) if f != tuple(p.fingers)
                and np.array_equal(radii[list(f)], radii[list(p.fingers)])]:
            palms = approach_palms(hand, pts - radii[list(fi)][:, None] * nrm, fi)
            others += [x for x in place_contacts(hand, (pts, nrm), fingers=fi, palms=palms)
                       if x.reachable]
    if seen is not None:
        seen.add(key)
    info["approaches"] = len(others)
    # each end state ranked once on the coarse spheres (link_clearance is the costly part),
    # the best of each finger order measured at LINK_SAMPLE: (score, ..., i, x)
    rough = sorted(((rank(x), i, x) for i, x in enumerate(others)), key=lambda z: -z[0])
    by_order: dict = {}
    for z in rough:
        by_order.setdefault(tuple(z[2].fingers), []).append(z)
    scored = sorted(((*measure(v[0][2]), v[0][1], v[0][2]) for v in by_order.values()),
                    key=lambda z: -z[0])
    if scored and scored[0][0] > 0:
        _, f, lk, g, _, x = scored[0]
        return x, f, lk, g, info
    # the steered starts: the given one, each order's clearest (measured), then each
    # order's next clearest (ranked), round by round, STEER_PER_ORDER of an order at most
    start = (min(clear, link - clear_by), clear, link, geom, -1, p)
    tiers = [sorted(((z[0], 0, 0, "", z[1], z[2]) for v in by_order.values()
                     if len(v) > k for z in [v[k]]), key=lambda z: -z[0])
             for k in range(1, STEER_PER_ORDER)]
    queue = [z for z in [start, *scored, *(z for t in tiers for z in t)]
             if z[0] >= -steer_depth][:MAX_STEERED]
    for z in queue:
        info["steered"] += 1
        x2 = clear_placement(hand, z[5], (pts, nrm), each, margin=margin, rounds=rounds)
        if x2.reachable:
            scored.append((*measure(x2), len(scored), x2))
            if scored[-1][0] > 0:
                _, f, lk, g, _, x = scored[-1]
                return x, f, lk, g, info
    best = max(scored, key=lambda z: z[0], default=start)
    _, f, lk, g, _, x = best if best[0] > start[0] else start  # the clearest, as it is
    return x, f, lk, g, info
