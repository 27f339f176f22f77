"""The MJCF hand has the MDH's kinematics; the object prism is the object."""

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

import graspopt as go
from graspopt.hand.ik import IKSolution
from graspopt.sim.model import build_model, convex_pieces

OBJ = str(__import__("pathlib").Path(__file__).resolve().parents[2] / "problems" / "objects") + "/"

HAND = go.MDH.thesis()
SQUARE = go.as_object(np.array([[0, 0], [0.06, 0], [0.06, 0.06], [0, 0.06]]) - 0.03)
ang = st.floats(0.4, 2 * np.pi - 0.4)


def _ik(pose, mirrored):
    z = np.zeros(3)
    return IKSolution(theta=z, alpha=z, labeling=(0, 1, 2), palm_pose=np.asarray(pose),
                      mirrored=mirrored, in_range=True, double=False, continuum=False,
                      residual=0.0, clearance=0.0, torque_per_newton=z)


@settings(max_examples=15, deadline=None)
@given(t=st.tuples(ang, ang, ang), x=st.floats(-0.05, 0.05), y=st.floats(-0.05, 0.05),
       phi=st.floats(-np.pi, np.pi), mirrored=st.booleans())
def test_fingertip_centres_match_mdh(t, x, y, phi, mirrored):
    ik = _ik((x, y, phi), mirrored)
    sm = build_model(HAND, SQUARE, ik)
    d = sm.data(np.array(t))
    # expected: MDH's palm-frame centres mapped by the IK pose (p = R M c + t), written
    # out here from the definition rather than through IKSolution.palm_to_object
    c = HAND.fingertip_centers(np.array(t))
    if mirrored:
        c = c * np.array([1.0, -1.0])
    R = np.array([[np.cos(phi), -np.sin(phi)], [np.sin(phi), np.cos(phi)]])
    expect = c @ R.T + np.array([x, y])
    np.testing.assert_allclose(d.site_xpos[:3, :2], expect, atol=1e-9)
    np.testing.assert_allclose(d.site_xpos[:3, 2], 0.0, atol=1e-9)


def test_joint_ranges_and_actuators():
    sm = build_model(HAND, SQUARE)
    lo, hi = HAND.joint_limits
    np.testing.assert_allclose(sm.model.jnt_range[sm.model.jnt_type == 3], [[lo, hi]] * 3)
    np.testing.assert_allclose(sm.model.actuator_forcerange, [[-3.5, 3.5]] * 3)
    np.testing.assert_allclose(sm.model.actuator_ctrlrange, [[-3.5, 3.5]] * 3)
    assert sm.model.opt.cone == 1 and sm.model.opt.impratio == 100  # elliptic


@pytest.mark.parametrize("name", ["cross", "square_with_hole", "C_shape", "star_5",
                                  "notched_square"])
def test_convex_pieces_tile_the_object(name):
    o = go.as_object(OBJ + f"{name}.json")
    pieces = [shapely.Polygon(p) for p in convex_pieces(o)]
    for p in pieces:
        assert p.is_valid and p.convex_hull.area - p.area <= 1e-9 * p.area
    u = shapely.union_all(pieces)
    assert u.symmetric_difference(o.polygon).area <= 1e-9 * o.area
    assert abs(sum(p.area for p in pieces) - o.area) <= 1e-9 * o.area  # no overlaps


def test_mass_and_inertia_of_the_prism():
    sm = build_model(HAND, SQUARE, mass=0.3, thickness=0.04)
    b = sm.model.body("object")
    assert b.mass[0] == pytest.approx(0.3)
    # a 6 x 6 x 4 cm box: I_zz = m (a^2 + b^2) / 12
    assert sorted(b.inertia)[-1] == pytest.approx(0.3 * (0.06**2 * 2) / 12, rel=1e-6)


def test_bad_input():
    with pytest.raises(go.InvalidInputError, match="thickness"):
        build_model(HAND, SQUARE, thickness=1.0)
    with pytest.raises(go.InvalidInputError, match="mass"):
        build_model(HAND, SQUARE, mass=-1)
    with pytest.raises(go.InvalidInputError, match="unknown settings"):
        build_model(HAND, SQUARE, settings={"bogus": 1})


@pytest.mark.parametrize("mirrored", [False, True])
def test_palm_on_the_approach_side(mirrored):
    """The hand approaches along +z (the grasp plane's normal n, palm towards the object):
    the non-mirrored palm, cranks and tubes are on the -z side (docs/mesh.md), the mirrored
    ones on +z; the fingertips stay in the plane."""
    import mujoco

    sm = build_model(HAND, SQUARE, _ik((0.0, 0.0, 0.3), mirrored))
    d = sm.data(np.array([2.0, 2.5, 3.0]))
    mujoco.mj_forward(sm.model, d)
    z = {n: d.geom_xpos[sm.model.geom(n).id][2] for n in
         ["palm_plate"] + [f"{k}{i}" for k in ("crank", "tube") for i in range(3)]}
    side = 1.0 if mirrored else -1.0
    assert all(side * v > 0 for v in z.values()), z
    np.testing.assert_allclose([side * z[f"crank{i}"] for i in range(3)], HAND.tube_height,
                               atol=1e-9)
    np.testing.assert_allclose(d.site_xpos[:3, 2], 0.0, atol=1e-9)
