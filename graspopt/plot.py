"""Figures: the object and its grasp, slices of the withstandable set, the hand, paths.

Every function returns a matplotlib ``Figure`` (and draws on ``ax`` when
given one); nothing is shown or saved here.
"""

from __future__ import annotations

import numpy as np

from .errors import InvalidInputError

__all__ = ["plot_grasp", "plot_wrench_slice", "plot_hand", "plot_cspace_path", "animate_path",
           "report_figure", "AXES"]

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


def _nice(x: float) -> float:
    """A round number (1, 2 or 5 times a power of ten) near ``x`` > 0."""
    e = np.floor(np.log10(x))
    m = x / 10**e
    return float((1 if m < 1.5 else 2 if m < 3.5 else 5 if m < 7.5 else 10) * 10**e)


def _moved_flags(grasp, mic, tol: float) -> np.ndarray:
    """True for each contact of ``grasp`` that is not at one of ``mic``'s contacts."""
    if mic is None or not len(getattr(mic, "contacts", ())):
        return np.zeros(grasp.k, bool)
    mp = np.array([c.point for c in mic.contacts])
    d = np.linalg.norm(grasp.points[:, None, :] - mp[None, :, :], axis=2).min(1)
    return d > tol


def _draw_contacts(ax, grasp, mic, L: float, moved: np.ndarray) -> list:
    """Contacts (at the MIC: red dots; moved: purple diamonds) and friction cones of
    drawn length ``L`` (m); returns the legend handles."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles = []
    if moved.any():
        mp = np.array([c.point for c in mic.contacts])
        ax.plot(mp[:, 0], mp[:, 1], "o", mfc="none", mec="#7f8c8d", ms=7)
        handles.append(Line2D([], [], marker="o", ls="", mfc="none", mec="#7f8c8d",
                              label="MIC contact (not used)"))
    p, n, t = grasp.points, grasp.normals, grasp.tangents
    for k in range(grasp.k):
        mu = grasp.mu[k] if grasp.model != "frictionless" else 0.0
        e1, e2 = n[k] + mu * t[k], n[k] - mu * t[k]
        e1, e2 = e1 / np.linalg.norm(e1), e2 / np.linalg.norm(e2)
        tri = np.array([p[k], p[k] + L * e1, p[k] + L * e2])
        ax.fill(tri[:, 0], tri[:, 1], color="#e67e22", alpha=0.35, lw=0)
        ax.plot(*p[k], "D" if moved[k] else "o", color="#8e44ad" if moved[k] else "#c0392b",
                ms=6)
        ax.annotate(str(k), p[k], textcoords="offset points", xytext=(5, 5), fontsize=8)
    if grasp.model != "frictionless":
        handles.append(Patch(color="#e67e22", alpha=0.35,
                             label=f"friction cone (mu = {float(np.max(grasp.mu)):g})"))
    if (~moved).any():
        handles.append(Line2D([], [], marker="o", ls="", color="#c0392b",
                              label="contact at the MIC"))
    if moved.any():
        handles.append(Line2D([], [], marker="D", ls="", color="#8e44ad", label="moved contact"))
    return handles


def _draw_forces(ax, grasp, f: np.ndarray, L: float, bounds) -> list:
    """Force arrows (N) into the contacts, one scale for all, and a labelled scale bar
    below the object; returns the legend handles."""
    from matplotlib.lines import Line2D

    fmax = float(np.linalg.norm(f, axis=1).max()) if len(f) else 0.0
    if not fmax > 0:
        return []
    bar = _nice(fmax)
    s = 1.2 * L / bar  # m per N: the scale bar's force is 1.2 cone lengths long
    for k in range(len(f)):
        ax.annotate("", grasp.points[k], grasp.points[k] - s * f[k],
                    arrowprops={"arrowstyle": "->", "color": "#2c3e50", "lw": 1.5})
    x0, y0, x1, y1 = np.asarray(bounds, dtype=float)
    yb = y0 - 0.12 * (y1 - y0) - 0.3 * L
    ax.annotate("", (x0 + s * bar, yb), (x0, yb),
                arrowprops={"arrowstyle": "->", "color": "#2c3e50", "lw": 1.5})
    ax.text(x0 + 0.5 * s * bar, yb, f"{bar:g} N", ha="center", va="bottom", fontsize=8)
    ax.plot([x0], [yb - 0.1 * L], alpha=0)  # keep the bar inside the limits
    return [Line2D([], [], color="#2c3e50", marker=">", ms=4,
                   label="contact force (scale bar below)")]


def plot_grasp(obj, grasp=None, mic=None, forces=None, ax=None, cone_length=None,
               legend: bool | str = "best"):
    """The object, its MIC, the grasp's contacts and friction cones, and contact forces.

    Contacts at the MIC's contacts are drawn as red dots; contacts the grasp
    moved elsewhere (reachable, couples, marginal moves) as purple diamonds,
    with the MIC's own contacts left as hollow circles. Force arrows have a
    common scale, drawn as a labelled bar in newtons.

    Parameters
    ----------
    obj : anything :func:`graspopt.as_object` takes
    grasp : Grasp, optional
    mic : InscribedCircle, optional
    forces : ForceDistribution, SpatialDistribution or ndarray (k, 2) or (k, 3), optional
        Forces the fingers apply (N), drawn as arrows into the object (for 3-D
        forces, their part in the grasp plane).
    cone_length : float, optional
        Drawn length of the friction cones (m); default 40% of the MIC radius
        or 5% of the object size.
    legend : bool or str
        Where the legend goes: a matplotlib location inside the axes (default
        ``"best"``), ``"outside"`` (right of the axes), or False for none.
    """
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle, Patch

    from .geometry import as_object

    o = as_object(obj)
    fig, ax = _ax(ax)
    _draw_object(ax, o)
    handles = [Patch(facecolor="#dde5f0", edgecolor="#34495e", label="object")]
    if mic is not None:
        ax.add_patch(Circle(mic.center, mic.radius, fill=False, ls="--", color="#7f8c8d"))
        ax.plot(*mic.center, "+", color="#7f8c8d")
        handles.append(Line2D([], [], ls="--", color="#7f8c8d",
                              label=f"MIC (r = {mic.radius * 1e3:.1f} mm)"))
    L = cone_length or (0.4 * mic.radius if mic is not None else 0.05 * o.size)
    if grasp is not None:
        handles += _draw_contacts(ax, grasp, mic, L, _moved_flags(grasp, mic, 1e-6 * o.size))
    f = getattr(forces, "forces", forces)
    if f is not None and grasp is not None:
        handles += _draw_forces(ax, grasp, np.asarray(f, dtype=float)[:, :2], L, o.bounds)
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    _legend(ax, handles, legend)
    return fig


def _legend(ax, handles, where) -> None:
    if where is False or where is None:
        return
    if where == "outside":
        ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7,
                  frameon=False)
    else:
        ax.legend(handles=handles, loc="best" if where is True else where, fontsize=7,
                  framealpha=0.85)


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


def plot_hand(hand, ik, obj=None, grasp=None, ax=None, legend: bool | str = "best"):
    """The hand at an IK configuration, in the object frame (palm view): joint axes,
    cranks, fingertips, over the object; ``legend`` as in :func:`plot_grasp`."""
    from matplotlib.lines import Line2D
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
    handles = []
    for i in range(3):
        ax.plot([axes[i, 0], tips[i, 0]], [axes[i, 1], tips[i, 1]], "-", color=colors[i], lw=3)
        ax.add_patch(Circle(tips[i], hand.tip_radius, fill=False, color=colors[i], lw=1.5))
        ax.plot(*axes[i], "s", color=colors[i], ms=6)
        handles.append(Line2D([], [], color=colors[i], lw=3,
                              label=f"finger {i}: theta {ik.theta[i]:.2f} rad"))
    ax.plot(*centre, "k+")
    handles += [Line2D([], [], marker="s", ls="", color="#7f8c8d", label="joint axis"),
                Line2D([], [], marker="o", ls="", mfc="none", mec="#7f8c8d", ms=9,
                       label="fingertip"),
                Line2D([], [], marker="+", ls="", color="k", label="palm centre")]
    if grasp is not None:
        ax.plot(grasp.points[:, 0], grasp.points[:, 1], "ko", ms=4)
        handles.append(Line2D([], [], marker="o", ls="", color="k", ms=4, label="contact"))
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_title("hand at its IK configuration (palm view)")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    _legend(ax, handles, legend)
    return fig


def _obstacle_voxels(hand, grid: int) -> np.ndarray:
    """(grid, grid, grid) bool: cells of the joint cube whose centre is in self-collision."""
    from .planning.cspace import self_collision_clearance

    lo, hi = hand.joint_limits
    c = lo + (np.arange(grid) + 0.5) * (hi - lo) / grid
    T = np.stack(np.meshgrid(c, c, c, indexing="ij"), -1).reshape(-1, 3)
    return (self_collision_clearance(hand, T) < 0).reshape(grid, grid, grid)


def plot_cspace_path(hand, paths, ax=None, obstacle_samples=None, seed=0, grid: int = 20):
    """Paths in the joint cube (thesis coordinates q = theta - gamma/2) over the
    self-collision obstacle, drawn as the cells of a ``grid``^3 lattice whose
    centre collides; ``paths`` is a Path or a dict name -> Path. Each path's
    start is a dot and its end a square.

    ``obstacle_samples`` (n) sets the lattice to about n cells when given;
    ``seed`` is kept for compatibility (the lattice is deterministic).
    """
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    if obstacle_samples is not None:
        grid = int(np.clip(round(obstacle_samples ** (1 / 3)), 6, 40))
    if ax is None:
        fig = plt.figure(figsize=(6.5, 6))
        ax = fig.add_subplot(projection="3d", computed_zorder=False)
    else:
        fig = ax.figure
        ax.computed_zorder = False
    lo, hi = hand.joint_limits
    qlo, qhi = hand.to_cube(np.full(3, lo)), hand.to_cube(np.full(3, hi))
    edges = [np.linspace(qlo[k], qhi[k], grid + 1) for k in range(3)]
    X, Y, Z = np.meshgrid(*edges, indexing="ij")
    ax.voxels(X, Y, Z, _obstacle_voxels(hand, grid), facecolors="#e74c3c30",
              edgecolors="#c0392b40", linewidth=0.2)
    handles = [Patch(facecolor="#e74c3c", alpha=0.4, label="self-collision")]
    if not isinstance(paths, dict):
        paths = {"path": paths}
    for name, p in paths.items():
        qq = hand.to_cube(p.waypoints)
        (line,) = ax.plot(qq[:, 0], qq[:, 1], qq[:, 2], "-", lw=2.2, zorder=5)
        col = line.get_color()
        ax.scatter(*qq[0], s=45, color=col, edgecolors="k", zorder=6)
        ax.scatter(*qq[-1], s=45, marker="s", color=col, edgecolors="k", zorder=6)
        handles.append(Line2D([], [], color=col, lw=2.2, label=name))
    handles += [Line2D([], [], marker="o", ls="", color="#999", mec="k", label="start"),
                Line2D([], [], marker="s", ls="", color="#999", mec="k", label="end")]
    ax.set_xlim(qlo[0], qhi[0])
    ax.set_ylim(qlo[1], qhi[1])
    ax.set_zlim(qlo[2], qhi[2])
    ax.set_xlabel("q0 (rad)")
    ax.set_ylabel("q1 (rad)")
    ax.set_zlabel("q2 (rad)", labelpad=2)
    ax.set_box_aspect(None, zoom=0.82)  # room for the tick and axis labels
    ax.legend(handles=handles, fontsize=8, loc="upper left", bbox_to_anchor=(-0.05, 0.98))
    return fig


def report_figure(report):
    """The figure of a :class:`~graspopt.GraspReport`: the grasp with its cones and
    forces (N, with a scale bar), the hand at its configuration (palm view), and the
    path to the pre-grasp configuration in the joint cube.

    Parameters
    ----------
    report : GraspReport
        A report of :func:`graspopt.run_pipeline` in this session (its typed results:
        object, hand, MIC, grasp, IK solution, forces, path).
    """
    import matplotlib.pyplot as plt

    if getattr(report, "results", None) is None:
        raise InvalidInputError("report_figure needs a report of run_pipeline from this "
                                "session (its live objects are not serialised)")
    ctx, st = report.context, report.state
    grasp = st.grasp if st is not None else report.selected
    forces = st.commanded_forces if st is not None else None
    fig = plt.figure(figsize=(18, 5.6))
    ax1 = fig.add_axes((0.045, 0.11, 0.2, 0.76))
    ax2 = fig.add_axes((0.37, 0.11, 0.2, 0.76))
    ax3 = fig.add_axes((0.69, 0.0, 0.3, 0.93), projection="3d", computed_zorder=False)
    plot_grasp(ctx.obj, grasp, report.circle, forces, ax=ax1, legend="outside")
    f = getattr(forces, "forces", None)
    plane = " (in-plane part)" if f is not None and np.shape(f)[-1] == 3 else ""
    ax1.set_title(f"{report.object_name}: grasp and contact forces{plane}", fontsize=10)
    if st is not None:
        plot_hand(ctx.hand, st.ik, ctx.obj, grasp, ax=ax2, legend="outside")
        ax2.set_title("hand at its IK configuration (palm view)", fontsize=10)
    else:
        ax2.set_axis_off()
    if st is not None and st.path is not None:
        plot_cspace_path(ctx.hand, {"path to the pre-grasp": st.path}, ax=ax3)
        ax3.set_title("finger path in the joint cube", fontsize=10, y=0.98)
    else:
        ax3.set_axis_off()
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
