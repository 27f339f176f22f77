"""Figures of a mesh grasp: the mesh with the grasp plane and the hand, the section grasp."""

from __future__ import annotations

import numpy as np

__all__ = ["plot_mesh_grasp", "mesh_grasp_figure"]


def _sphere(c, r, n=10):
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, n), np.linspace(0, np.pi, n // 2 + 1))
    return (c[0] + r * np.cos(u) * np.sin(v), c[1] + r * np.sin(u) * np.sin(v),
            c[2] + r * np.cos(v))


def plot_mesh_grasp(report, ax=None, max_faces: int = 4000):
    """The mesh (translucent), the grasp plane, the fingertip spheres with their tubes, the
    true contact normals and the palm's disc, in the mesh frame (3-D axes)."""
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    if ax is None:
        ax = plt.figure(figsize=(6, 6)).add_subplot(projection="3d")
    m, hand, p, c = report.mesh, report.hand, report.plane, report.contacts
    T = m.triangles
    if len(T) > max_faces:
        T = T[np.linspace(0, len(T) - 1, max_faces).astype(int)]
    ax.add_collection3d(Poly3DCollection(T, facecolor="0.7", edgecolor="none", alpha=0.25))
    fr = p.frame
    half = 0.6 * m.size
    sq = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * half
    ctr = fr.to_plane(m.bounds.mean(0))[:2]
    ax.add_collection3d(Poly3DCollection([fr.to_mesh(sq + ctr)], facecolor="tab:blue",
                                         alpha=0.12, edgecolor="tab:blue"))
    if p.section.obj is not None:
        ring = fr.to_mesh(np.vstack([p.section.obj.exterior, p.section.obj.exterior[:1]]))
        ax.plot(*ring.T, color="tab:blue", lw=1.5)
    if c is not None and c.grasp is not None:
        a = c.axes.direction
        for k in range(3):
            xs, ys, zs = _sphere(c.centers[k], hand.tip_radius)
            ax.plot_wireframe(xs, ys, zs, color="tab:orange", lw=0.4)
            top = c.centers[k] - hand.tube_height * a
            ax.plot(*np.c_[c.centers[k], top], color="tab:orange", lw=3)
        for i in range(3):
            ax.plot(*np.c_[c.axes.points[i] - hand.tube_height * a,
                           c.centers[c.ik.labeling[i]] - hand.tube_height * a],
                    color="k", lw=2)
        P, N = c.grasp.points, c.grasp.normals
        ax.quiver(*P.T, *(N * hand.tip_radius * 1.5).T, color="tab:red")
        palm = fr.to_mesh(c.ik.palm_to_object(np.zeros((1, 2))))[0] - hand.tube_height * a
        t = np.linspace(0, 2 * np.pi, 60)
        rr = hand.axis_radius
        disc = palm + rr * (np.cos(t)[:, None] * fr.axes[0] + np.sin(t)[:, None] * fr.axes[1])
        ax.plot(*disc.T, color="k", lw=1)
    lo, hi = m.bounds
    mid, span = (lo + hi) / 2, max(np.ptp(m.vertices, axis=0).max(), 2 * hand.tube_height)
    for setter, k in ((ax.set_xlim, 0), (ax.set_ylim, 1), (ax.set_zlim, 2)):
        setter(mid[k] - span / 2, mid[k] + span / 2)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    return ax


def mesh_grasp_figure(report):
    """Three panels: the mesh grasp in 3-D, the section with the grasp and its MIC, the hand."""
    import matplotlib.pyplot as plt

    from . import plot

    fig = plt.figure(figsize=(15, 5))
    ax1 = fig.add_subplot(1, 3, 1, projection="3d")
    plot_mesh_grasp(report, ax=ax1)
    ax1.set_title(f"{report.mesh_name}: plane #{report.plane_index}")
    rep = report.report
    st = rep.state
    grasp = st.grasp if st is not None else rep.selected
    ax2 = fig.add_subplot(1, 3, 2)
    plot.plot_grasp(rep.context.obj, grasp, rep.circle,
                    st.commanded_forces if st is not None else None, ax=ax2)
    ax2.set_title("section: MIC grasp and forces")
    ax3 = fig.add_subplot(1, 3, 3)
    ik = report.contacts.ik if report.contacts is not None else st.ik
    plot.plot_hand(report.hand, ik, rep.context.obj, grasp, ax=ax3)
    ax3.set_title("hand in the grasp plane")
    fig.tight_layout()
    return fig
