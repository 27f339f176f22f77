"""Figures a reader understands: legends, a force scale in newtons, labels that fit inside
the figure, path ends marked, moved contacts told apart, a visible obstacle."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import graspopt as go  # noqa: E402
from graspopt import plot  # noqa: E402
from graspopt.data import object_path, task_path  # noqa: E402


@pytest.fixture(scope="module")
def report():
    r = go.run_pipeline(object_path("triangle_345"), task=str(task_path("lift_300g")))
    assert r.success
    return r


def _texts_inside(fig) -> list[str]:
    """Labels, titles and legend entries that stick out of the figure."""
    fig.canvas.draw()
    W, H = fig.canvas.get_width_height()
    r = fig.canvas.get_renderer()
    out = []
    for ax in fig.axes:
        items = [ax.xaxis.label, ax.yaxis.label, ax.title]
        if hasattr(ax, "zaxis"):
            items.append(ax.zaxis.label)
        if ax.get_legend():
            items += ax.get_legend().get_texts()
        for t in items:
            if not t.get_text():
                continue
            b = t.get_window_extent(r)
            if b.x0 < -1 or b.y0 < -1 or b.x1 > W + 1 or b.y1 > H + 1:
                out.append(t.get_text())
    return out


def test_report_figure_has_legends_scale_labels_that_fit(report):
    fig = plot.report_figure(report)
    try:
        assert len(fig.axes) == 3
        assert all(ax.get_legend() is not None for ax in fig.axes)
        texts = [t.get_text() for t in fig.axes[0].texts]
        assert any(t.endswith(" N") for t in texts), texts  # the force scale bar
        labels = {ax.get_xlabel() for ax in fig.axes} | {fig.axes[2].get_zlabel()}
        assert {"x (m)", "q0 (rad)", "q2 (rad)"} <= labels
        assert not _texts_inside(fig)
        entries = [t.get_text() for t in fig.axes[2].get_legend().get_texts()]
        assert {"start", "end", "self-collision"} <= set(entries)
    finally:
        plt.close(fig)


def test_moved_contacts_are_told_apart():
    obj = go.as_object(object_path("L_shape"))
    m = go.maximal_inscribed_circle(obj)
    g0 = go.select_grasp(obj, mu=0.5, mic=m)
    moved = go.Grasp(g0.points + 0.004 * g0.tangents * [[1], [0], [0]], g0.normals, mu=0.5)
    fig = plot.plot_grasp(obj, moved, m)
    try:
        entries = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
        assert "moved contact" in entries and "contact at the MIC" in entries
        assert "MIC contact (not used)" in entries
    finally:
        plt.close(fig)
    fig = plot.plot_grasp(obj, g0, m)
    try:
        entries = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
        assert "moved contact" not in entries
    finally:
        plt.close(fig)


def test_force_scale_bar_is_a_round_number_of_newtons():
    assert [plot._nice(x) for x in (0.13, 1.0, 2.9, 4.0, 8.0, 61.0)] == \
        [0.1, 1.0, 2.0, 5.0, 10.0, 50.0]


def test_obstacle_cells_agree_with_the_clearance_sampled_independently():
    """The drawn obstacle is the set of cells whose centre collides: compare with a
    direct evaluation of the fingertip distances at the same centres."""
    hand = go.MDH.thesis()
    n = 10
    vox = plot._obstacle_voxels(hand, n)
    lo, hi = hand.joint_limits
    c = lo + (np.arange(n) + 0.5) * (hi - lo) / n
    i, j, k = np.meshgrid(range(n), range(n), range(n), indexing="ij")
    th = np.stack([c[i], c[j], c[k]], -1).reshape(-1, 3)
    tips = hand.fingertip_centers(th)
    d = np.min([np.linalg.norm(tips[:, a] - tips[:, b], axis=1)
                for a, b in ((0, 1), (1, 2), (0, 2))], axis=0)
    assert np.array_equal(vox.reshape(-1), d < 2 * hand.tip_radius)
    assert 0.02 < vox.mean() < 0.5  # a visible obstacle, not the whole cube
