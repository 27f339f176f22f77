"""Issue 29: the links' search of graspopt.pipeline.hand_links.clear_links on a refused case.

The Robotiq-like gripper's first placement on the YCB mustard bottle (plane 0 of
``go.grasp_mesh(mesh, hand="robotiq3f")``, recorded by wrapping the route's call) was
returned with its links 0.085 mm clear of the mesh, short of ``LINK_CLEAR`` (1 mm), and
refused; a brute force over random palms finds them 2.53 mm clear
(``benchmarks/results/hand_links_probe.md``). Under random rigid motions of the mesh, the
contacts and the placement together, ``clear_links`` must return a placement whose links
and palm clear the mesh by more than ``LINK_CLEAR``.

The references share no code with the search: the fingertip centres by ``mujoco``'s own
forward kinematics of the MJCF; each link's and the palm's clearance as the exact distance
from points along the capsule's axis (0.5 mm apart) and on the palm box's faces (1 mm
apart) to the mesh's triangles (a point-to-triangle distance written here, every
triangle near enough measured), less the capsule's radius; and the geoms outside the
mesh (its bounding box, or a ray's crossings).

Heavy (about a minute: the mesh route, then the search twice), so it runs with
``GRASPOPT_HAND_REACH=1``, as ``tests/hand/test_reach_approach.py``'s heavy tests do.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")
trimesh = pytest.importorskip("trimesh")

import graspopt as go  # noqa: E402
from graspopt.hand import Placement  # noqa: E402
from graspopt.pipeline import hand_links, hand_mesh  # noqa: E402

from .hand_refs import random_rotation  # noqa: E402


def _point_triangle(P: np.ndarray, A: np.ndarray, B: np.ndarray, C: np.ndarray) -> np.ndarray:
    """Exact distances ``(n, t)`` from points ``(n, 3)`` to triangles ``(t, 3)`` each
    (Ericson's closest-point regions, vectorised)."""
    ab, ac = B - A, C - A
    ap = P[:, None] - A[None]
    d1, d2 = np.einsum("ntk,tk->nt", ap, ab), np.einsum("ntk,tk->nt", ap, ac)
    bp = P[:, None] - B[None]
    d3, d4 = np.einsum("ntk,tk->nt", bp, ab), np.einsum("ntk,tk->nt", bp, ac)
    cp = P[:, None] - C[None]
    d5, d6 = np.einsum("ntk,tk->nt", cp, ab), np.einsum("ntk,tk->nt", cp, ac)
    va, vb, vc = d3 * d6 - d5 * d4, d5 * d2 - d1 * d6, d1 * d4 - d3 * d2
    with np.errstate(divide="ignore", invalid="ignore"):
        den = va + vb + vc
        v, w = vb / den, vc / den
        Q = A[None] + v[..., None] * ab[None] + w[..., None] * ac[None]  # the face's interior
        t_ab = np.clip(d1 / (d1 - d3), 0, 1)
        t_ac = np.clip(d2 / (d2 - d6), 0, 1)
        t_bc = np.clip((d4 - d3) / ((d4 - d3) + (d5 - d6)), 0, 1)
    edges = [A[None] + np.nan_to_num(t_ab)[..., None] * ab[None],
             A[None] + np.nan_to_num(t_ac)[..., None] * ac[None],
             B[None] + np.nan_to_num(t_bc)[..., None] * (C - B)[None]]
    inside = (va >= 0) & (vb >= 0) & (vc >= 0) & (den > 0)
    dist = np.min([np.linalg.norm(P[:, None] - E, axis=2) for E in edges], axis=0)
    dface = np.linalg.norm(P[:, None] - np.nan_to_num(Q), axis=2)
    return np.where(inside, np.minimum(dface, dist), dist)


def _surface_distance(P: np.ndarray, V: np.ndarray, F: np.ndarray, near: float) -> np.ndarray:
    """Each point's exact distance (m) to the mesh, where under ``near`` (else ``near``)."""
    A, B, C = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    cen = (A + B + C) / 3
    rad = np.max(np.linalg.norm(np.stack([A, B, C]) - cen, axis=2), axis=0)
    out = np.full(len(P), near)
    for i in range(0, len(P), 64):
        Q = P[i:i + 64]
        lb = np.linalg.norm(Q[:, None] - cen[None], axis=2) - rad[None]
        cand = np.flatnonzero(np.min(lb, axis=0) < near)
        if len(cand):
            d = _point_triangle(Q, A[cand], B[cand], C[cand])
            out[i:i + 64] = np.minimum(np.min(d, axis=1), near)
    return out


def _crossings(p: np.ndarray, V: np.ndarray, F: np.ndarray) -> int:
    """How many triangles a ray from ``p`` along a fixed generic direction crosses."""
    d = np.array([0.5377, 0.8622, -0.0236])
    A, B, C = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    e1, e2 = B - A, C - A
    h = np.cross(d, e2)
    a = np.einsum("ij,ij->i", e1, h)
    ok = np.abs(a) > 1e-15
    f = np.where(ok, 1.0 / np.where(ok, a, 1.0), 0.0)
    s = p - A
    u = f * np.einsum("ij,ij->i", s, h)
    qv = np.cross(s, e1)
    v = f * (qv @ d)
    t = f * np.einsum("ij,ij->i", e2, qv)
    return int(np.sum(ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0)))


def _reference_clearance(hand, p: Placement, V: np.ndarray, F: np.ndarray) -> dict:
    """Each link's and the palm's clearance (m) from the mesh ``(V, F)`` at ``p``, by the
    test's own geometry: MuJoCo's geom poses, exact point-to-triangle distances."""
    model = hand.model
    d = mujoco.MjData(model)
    d.qpos[hand.qpos_adr] = p.q
    mujoco.mj_kinematics(model, d)
    tips = set(np.asarray(hand.tip_bodies).tolist())
    lo, hi = V.min(axis=0), V.max(axis=0)
    out = {}
    for g in range(model.ngeom):
        if not (model.geom_contype[g] or model.geom_conaffinity[g]) or \
                int(model.geom_bodyid[g]) in tips:
            continue
        R = p.rotation @ d.geom_xmat[g].reshape(3, 3)
        c = p.rotation @ d.geom_xpos[g] + p.translation
        size = model.geom_size[g]
        if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_CAPSULE:
            z = np.linspace(-size[1], size[1], int(np.ceil(2 * size[1] / 5e-4)) + 1)
            P, r = c + np.outer(z, R[:, 2]), size[0]
        else:  # the palm's box: points on its faces 1 mm apart
            assert model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX
            grids = [np.linspace(-s, s, int(np.ceil(2 * s / 1e-3)) + 1) for s in size[:3]]
            pts = []
            for i in range(3):
                j, k = [x for x in range(3) if x != i]
                G1, G2 = np.meshgrid(grids[j], grids[k], indexing="ij")
                for sgn in (-1.0, 1.0):
                    X = np.zeros((G1.size, 3))
                    X[:, i], X[:, j], X[:, k] = sgn * size[i], G1.ravel(), G2.ravel()
                    pts.append(X)
            P, r = c + np.concatenate(pts) @ R.T, 0.0
        dist = _surface_distance(P, V, F, 0.02) - r
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g)
        outside = np.any(P[0] < lo) or np.any(P[0] > hi) or _crossings(P[0], V, F) % 2 == 0
        out[name] = float(np.min(dist)) if outside else -1.0
    return out


@pytest.fixture(scope="module")
def refused():
    """The route's first call to clear_links on the mustard bottle (plane 0)."""
    hand, mesh = go.load_hand("robotiq3f"), go.as_mesh("ycb:006_mustard_bottle")
    got = []
    orig = hand_mesh.clear_links

    def spy(m, h, p, contacts, *args):
        got.append((p, contacts, args))
        return orig(m, h, p, contacts, *args)

    hand_mesh.clear_links = spy
    try:
        go.grasp_mesh(mesh, hand=hand, max_planes=1)
    finally:
        hand_mesh.clear_links = orig
    return hand, mesh, got[0]


@pytest.mark.skipif(os.environ.get("GRASPOPT_HAND_REACH") != "1",
                    reason="heavy (about a minute): set GRASPOPT_HAND_REACH=1")
@pytest.mark.parametrize("seed", [0, 1])
def test_clear_links_finds_the_clear_placement_under_rigid_motions(refused, seed):
    hand, mesh, (p, (pts, nrm), args) = refused
    rng = np.random.default_rng(seed)
    A, b = random_rotation(rng), rng.uniform(-0.3, 0.3, 3)
    V = np.asarray(mesh.vertices, dtype=float) @ A.T + b
    F = np.asarray(mesh.faces)
    moved = go.as_mesh(trimesh.Trimesh(V, F, process=False))
    p2 = Placement(p.q, A @ p.rotation, A @ p.translation + b, p.fingers, p.residual,
                   p.at_limit, p.self_clearance, p.reachable, p.reason, p.info)
    P2, N2 = np.asarray(pts) @ A.T + b, np.asarray(nrm) @ A.T
    x, free, link, geom, info = hand_links.clear_links(
        moved, hand, p2, (P2, N2), lambda y: hand_mesh._free_clearance(moved, hand, y),
        *args[1:4])
    assert x.reachable, x.reason
    ref = _reference_clearance(hand, x, V, F)
    assert min(ref.values()) > hand_links.LINK_CLEAR, (ref, link, geom, info)
    # the fingertips are on the contacts (MuJoCo's forward kinematics)
    d = mujoco.MjData(hand.model)
    d.qpos[hand.qpos_adr] = x.q
    mujoco.mj_kinematics(hand.model, d)
    c = np.array([d.geom_xpos[g] for g in hand.tip_geoms])[list(x.fingers)]
    want = P2 - np.asarray(hand.tip_radii, dtype=float)[list(x.fingers)][:, None] * N2
    assert np.max(np.linalg.norm(c @ x.rotation.T + x.translation - want, axis=1)) < 1e-5
