"""Figures: the object and its grasp, slices of the withstandable set, the hand, paths.

Every function returns a matplotlib ``Figure`` (and draws on ``ax`` when
given one); nothing is shown or saved here.
"""

from __future__ import annotations

import numpy as np

from .errors import InvalidInputError

__all__ = ["plot_grasp", "plot_wrench_slice", "plot_hand", "plot_cspace_path", "AXES"]

AXES = {"fx": 0, "fy": 1, "mz": 2}


def _ax(ax, figsize=(5, 5)):
    import matplotlib.pyplot as plt

    if ax is None:
        fig, ax = plt.subplots(figsize=figsize)
        return fig, ax
    return ax.figure, ax


def _draw_object(ax, obj, **kw):
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path

    verts, codes = [], []
    for r in obj.rings:
        ring = np.vstack([r, r[:1]])
        verts.append(ring)
        codes += [Path.MOVETO] + [Path.LINETO] * (len(r) - 1) + [Path.CLOSEPOLY]
    path = Path(np.vstack(verts), codes)
    ax.add_patch(PathPatch(path, facecolor=kw.get("facecolor", "#dde5f0"),
                           edgecolor=kw.get("edgecolor", "#34495e"), lw=1.2))


def plot_grasp(obj, grasp=None, mic=None, forces=None, ax=None, cone_length=None):
    """The object, its MIC, the grasp's contacts and friction cones, and contact forces.

    Parameters
    ----------
    obj : anything :func:`graspopt.as_object` takes
    grasp : Grasp, optional
    mic : InscribedCircle, optional
    forces : ForceDistribution or ndarray (k, 2), optional
        Forces the fingers apply (N), drawn as arrows into the object.
    cone_length : float, optional
        Drawn length of the friction cones (m); default 40% of the MIC radius
        or 5% of the object size.
    """
    from .geometry import as_object

    o = as_object(obj)
    fig, ax = _ax(ax)
    _draw_object(ax, o)
    if mic is not None:
        ax.add_patch(__import__("matplotlib").patches.Circle(mic.center, mic.radius, fill=False,
                                                             ls="--", color="#7f8c8d"))
        ax.plot(*mic.center, "+", color="#7f8c8d")
    L = cone_length or (0.4 * mic.radius if mic is not None else 0.05 * o.size)
    if grasp is not None:
        p, n, t = grasp.points, grasp.normals, grasp.tangents
        for k in range(grasp.k):
            mu = grasp.mu[k] if grasp.model != "frictionless" else 0.0
            e1 = n[k] + mu * t[k]
            e2 = n[k] - mu * t[k]
            e1, e2 = e1 / np.linalg.norm(e1), e2 / np.linalg.norm(e2)
            tri = np.array([p[k], p[k] + L * e1, p[k] + L * e2])
            ax.fill(tri[:, 0], tri[:, 1], color="#e67e22", alpha=0.35, lw=0)
            ax.plot(*p[k], "o", color="#c0392b", ms=6)
            ax.annotate(str(k), p[k], textcoords="offset points", xytext=(5, 5), fontsize=8)
    if forces is not None:
        f = getattr(forces, "forces", forces)
        if f is not None and grasp is not None:
            f = np.asarray(f)[:, :2]
            s = L / max(np.linalg.norm(f, axis=1).max(), 1e-12)
            for k in range(len(f)):
                ax.annotate("", grasp.points[k], grasp.points[k] - s * f[k],
                            arrowprops={"arrowstyle": "->", "color": "#2c3e50", "lw": 1.5})
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    return fig


def _slice_polygon(S, i, j, k, at):
    """Vertices of the slice {w: w_k = at} of a WrenchSet, in axes (i, j), scaled back."""
    from scipy.optimize import linprog
    from scipy.spatial import HalfspaceIntersection

    sc = np.array([1.0, 1.0, 1.0 / S.length])
    N = S.normals
    # halfspaces a u + b v + c <= 0 in unscaled (u, v)
    a = N[:, i] * sc[i]
    b = N[:, j] * sc[j]
    c = N[:, k] * sc[k] * at - S.offsets
    H = np.c_[a, b, c]
    norm = np.linalg.norm(H[:, :2], axis=1)
    keep = norm > 1e-15
    H = H[keep]
    # interior point: Chebyshev centre of the 2-D slice
    Aub = np.c_[H[:, :2], np.linalg.norm(H[:, :2], axis=1)]
    res = linprog([0, 0, -1], A_ub=Aub, b_ub=-H[:, 2], bounds=[(None, None)] * 2 + [(0, None)])
    if not res.success or res.x[2] <= 1e-12:
        return None
    hs = HalfspaceIntersection(H, res.x[:2])
    pts = hs.intersections
    cen = pts.mean(0)
    order = np.argsort(np.arctan2(pts[:, 1] - cen[1], pts[:, 0] - cen[0]))
    return pts[order]


def plot_wrench_slice(S, axes=("fx", "fy"), at=0.0, wrenches=None, ax=None):
    """A planar slice of a :class:`~graspopt.withstand.WrenchSet` with wrenches marked.

    Parameters
    ----------
    S : WrenchSet
    axes : pair of {"fx", "fy", "mz"}
        The slice's axes; the third is fixed at ``at`` (N or N m).
    wrenches : ndarray (m, 3), optional
        Task wrenches: drawn green when withstood, red when not (their third
        coordinate is ignored for the position, not for the verdict).
    """
    if len(axes) != 2 or any(a not in AXES for a in axes) or axes[0] == axes[1]:
        raise InvalidInputError(f"axes must be two of {list(AXES)}, got {axes!r}")
    i, j = AXES[axes[0]], AXES[axes[1]]
    k = 3 - i - j
    fig, ax = _ax(ax)
    poly = None if S.empty else _slice_polygon(S, i, j, k, at)
    if poly is not None:
        ax.fill(poly[:, 0], poly[:, 1], color="#3498db", alpha=0.3, lw=1.5, ec="#2980b9")
    else:
        ax.text(0.5, 0.5, "empty slice", transform=ax.transAxes, ha="center")
    if wrenches is not None:
        w = np.atleast_2d(np.asarray(wrenches, dtype=float))
        ok = S.contains(w)
        ax.scatter(w[ok, i], w[ok, j], c="#27ae60", s=18, label="withstood", zorder=3)
        ax.scatter(w[~ok, i], w[~ok, j], c="#c0392b", s=18, marker="x", label="not withstood",
                   zorder=3)
        ax.legend(loc="best", fontsize=8)
    units = {"fx": "fx (N)", "fy": "fy (N)", "mz": "mz (N m)"}
    ax.set_xlabel(units[axes[0]])
    ax.set_ylabel(units[axes[1]])
    ax.set_title(f"withstandable wrenches, {'fx fy mz'.split()[k]} = {at:g}")
    ax.axhline(0, color="k", lw=0.5)
    ax.axvline(0, color="k", lw=0.5)
    return fig


def plot_hand(hand, ik, obj=None, grasp=None, ax=None):
    """The hand at an IK configuration, in the object frame (palm view): joint axes,
    cranks, fingertips, over the object."""
    from matplotlib.patches import Circle

    fig, ax = _ax(ax)
    if obj is not None:
        from .geometry import as_object

        _draw_object(ax, as_object(obj))
    axes = ik.palm_to_object(hand.axes)
    tips = ik.palm_to_object(hand.fingertip_centers(ik.theta))
    centre = ik.palm_to_object(np.zeros(2))
    ax.plot(*np.vstack([axes, axes[:1]]).T, ":", color="#7f8c8d", lw=1)
    colors = ["#c0392b", "#27ae60", "#2980b9"]
    for i in range(3):
        ax.plot([axes[i, 0], tips[i, 0]], [axes[i, 1], tips[i, 1]], "-", color=colors[i], lw=3)
        ax.add_patch(Circle(tips[i], hand.tip_radius, fill=False, color=colors[i], lw=1.5))
        ax.plot(*axes[i], "s", color=colors[i], ms=6)
    ax.plot(*centre, "k+")
    if grasp is not None:
        ax.plot(grasp.points[:, 0], grasp.points[:, 1], "ko", ms=4)
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_title("hand at its IK configuration (palm view)")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    return fig


def plot_cspace_path(hand, paths, ax=None, obstacle_samples=40_000, seed=0):
    """Paths in the joint cube (thesis coordinates q) with sampled self-collision
    obstacle points; ``paths`` is a Path or a dict name -> Path."""
    import matplotlib.pyplot as plt

    from .planning.cspace import self_collision_clearance

    if ax is None:
        fig = plt.figure(figsize=(6, 6))
        ax = fig.add_subplot(projection="3d")
    else:
        fig = ax.figure
    lo, hi = hand.joint_limits
    rng = np.random.default_rng(seed)
    th = rng.uniform(lo, hi, (obstacle_samples, 3))
    bad = self_collision_clearance(hand, th) < 0
    q = hand.to_cube(th[bad])
    ax.scatter(q[:, 0], q[:, 1], q[:, 2], s=2, c="#e74c3c", alpha=0.35, label="self-collision")
    if not isinstance(paths, dict):
        paths = {"path": paths}
    for name, p in paths.items():
        qq = hand.to_cube(p.waypoints)
        ax.plot(qq[:, 0], qq[:, 1], qq[:, 2], "-o", ms=2, label=name)
    ax.set_xlabel("q0 (rad)")
    ax.set_ylabel("q1 (rad)")
    ax.set_zlabel("q2 (rad)")
    ax.legend(fontsize=8)
    return fig


def animate_path(hand, path, out, frames: int = 60, fps: int = 15):
    """Write a GIF of the three fingers moving along ``path`` (palm view).

    Parameters
    ----------
    hand : MDH
    path : Path
    out : str or PathLike
        Output ``.gif`` file.
    frames : int
        Number of frames, spread along the path by time at unit joint speed.
    """
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation, PillowWriter
    from matplotlib.patches import Circle

    W = path.waypoints
    t, _ = path.trajectory(1.0)
    ts = np.linspace(0, t[-1], frames) if t[-1] > 0 else np.zeros(frames)
    TH = np.stack([np.interp(ts, t, W[:, k]) for k in range(3)], 1)
    fig, ax = plt.subplots(figsize=(4, 4))
    R = hand.axis_radius + hand.crank_length + hand.tip_radius
    ax.set_xlim(-R, R)
    ax.set_ylim(-R, R)
    ax.set_aspect("equal")
    ax.set_title("fingers along the path (palm view)")
    axes = hand.axes
    ax.plot(*np.vstack([axes, axes[:1]]).T, ":", color="#7f8c8d")
    colors = ["#c0392b", "#27ae60", "#2980b9"]
    cranks = [ax.plot([], [], "-", lw=3, color=c)[0] for c in colors]
    tips = [ax.add_patch(Circle((0, 0), hand.tip_radius, fill=False, color=c, lw=1.5))
            for c in colors]

    def draw(i):
        c = hand.fingertip_centers(TH[i])
        for k in range(3):
            cranks[k].set_data([axes[k, 0], c[k, 0]], [axes[k, 1], c[k, 1]])
            tips[k].center = c[k]
        return cranks + tips

    anim = FuncAnimation(fig, draw, frames=frames, blit=True)
    anim.save(str(out), writer=PillowWriter(fps=fps))
    plt.close(fig)
    return out
