"""Kinematics, cables and IK through Python: tests/test_kinematics.cpp's scenarios."""

import numpy as np
import pytest

import ccplan
from conftest import EXAMPLE1_GOAL, EXAMPLE1_START, SCALE, random_configs

EXAMPLE1_EXACT = [np.pi / 2, 3 * np.pi / 4, 1.10, 5 * np.pi / 4]


def test_example1_start_matches_method_pose():
    p = ccplan.pose_vector(ccplan.tool_pose(EXAMPLE1_EXACT))
    assert p.shape == (6,)
    np.testing.assert_allclose(p[:3], [-195.35, 109.28, 110.14], atol=0.05)
    np.testing.assert_allclose(p[3:], [1.885, -0.785, -1.571], atol=1e-3)


def test_rounded_example1_matches_paper_print():
    np.testing.assert_allclose(ccplan.tool_pose(EXAMPLE1_START)[:3, 3], [-195.35, 109.31, 110.14], atol=1.5)
    np.testing.assert_allclose(ccplan.tool_pose(EXAMPLE1_GOAL)[:3, 3], [-195.35, -109.31, 110.14], atol=1.5)


def test_pose_vector_of_tool_pose_is_fk2(robot):
    T = ccplan.tool_pose(EXAMPLE1_EXACT)
    assert T.shape == (4, 4)
    np.testing.assert_allclose(T[3], [0, 0, 0, 1])
    np.testing.assert_allclose(ccplan.tool_pose(EXAMPLE1_EXACT, robot=robot), T)
    np.testing.assert_allclose(ccplan.pose_vector(T)[:3], T[:3, 3])
    yaw, pitch, roll = ccplan.pose_vector(T)[3:]
    np.testing.assert_allclose(ccplan.rotation_zyx(yaw, pitch, roll), T[:3, :3], atol=1e-12)
    np.testing.assert_allclose(ccplan.euler_zyx(T[:3, :3]), [yaw, pitch, roll], atol=1e-12)


def test_straight_robot_is_a_line(robot):
    T = ccplan.tool_pose([0, 0, 0, 0])
    np.testing.assert_allclose(T[:3, 3], [0, 0, robot.total_length], atol=1e-12)
    np.testing.assert_allclose(T[:3, :3], np.eye(3), atol=1e-12)
    assert robot.total_length == pytest.approx(173 + 18 + 101 + 12)


def test_frames_and_backbone_agree(robot):
    frames = ccplan.segment_frames(EXAMPLE1_EXACT)
    assert frames.shape == (4, 4, 4)
    end_of_bend1 = ccplan.backbone_point(EXAMPLE1_EXACT, 173.0)
    np.testing.assert_allclose(end_of_bend1.position, frames[0][:3, 3], atol=1e-9)
    np.testing.assert_allclose(end_of_bend1.tangent, frames[0][:3, 2], atol=1e-9)
    np.testing.assert_allclose(frames[-1], ccplan.tool_pose(EXAMPLE1_EXACT), atol=1e-12)
    pts = ccplan.backbone(EXAMPLE1_EXACT, spacing=5.0)
    assert pts.shape[1] == 3
    np.testing.assert_allclose(pts[0], 0.0, atol=1e-12)
    np.testing.assert_allclose(pts[-1], ccplan.tool_pose(EXAMPLE1_EXACT)[:3, 3], atol=1e-9)
    gaps = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    assert gaps.max() <= 5.0 + 1e-9
    grid = ccplan.BackboneGrid(robot, 5.0)
    assert grid.num_points == len(pts) == len(grid.arc_lengths)
    np.testing.assert_allclose(grid.compute(EXAMPLE1_EXACT), pts)
    for s, p in zip(grid.arc_lengths, pts):
        np.testing.assert_allclose(ccplan.backbone_point(EXAMPLE1_EXACT, s).position, p, atol=1e-9)


def test_tool_jacobian_matches_finite_differences(rng):
    for q in random_configs(rng, 5 * SCALE):
        q[0::2] = np.clip(q[0::2], 1e-3, 2.0)
        J = ccplan.tool_jacobian(q)
        assert J.shape == (6, 4)
        h = 1e-6
        for j in range(4):
            dq = np.zeros(4)
            dq[j] = h
            v = (ccplan.tool_pose(q + dq)[:3, 3] - ccplan.tool_pose(q - dq)[:3, 3]) / (2 * h)
            np.testing.assert_allclose(J[:3, j], v, atol=1e-5 * (1 + np.linalg.norm(v)))


def test_cables_sign_and_coupling():
    dl = ccplan.cable_changes([0.5, 0.0, 0.0, 0.0])
    assert dl.shape == (6,)
    assert dl[0] == pytest.approx(-7.25 * 0.5)
    assert dl[:3].sum() == pytest.approx(0.0, abs=1e-12)
    assert dl[3] == pytest.approx(-7.25 * 0.5 * np.cos(np.pi / 3))
    dl2 = ccplan.cable_changes([0.0, 0.0, 0.8, np.pi])
    assert dl2[0] == pytest.approx(0.0, abs=1e-12)
    assert dl2[4] == pytest.approx(-7.25 * 0.8)


def test_cables_round_trip_on_random_configurations(rng):
    """FK1(IK1(q)) == q, phi compared modulo 2 pi."""
    for q in random_configs(rng, 200 * SCALE):
        s = ccplan.config_from_cables(ccplan.cable_changes(q))
        assert s.within_limits and s.residual_mm < 1e-9
        np.testing.assert_allclose(s.q[0::2], q[0::2], atol=1e-9)
        dphi = (s.q[1::2] - q[1::2] + np.pi) % (2 * np.pi) - np.pi
        np.testing.assert_allclose(dphi * q[0::2], 0.0, atol=1e-9)


def test_cables_inconsistent_data_is_least_squares():
    dl = ccplan.cable_changes([0.9, 0.3, 0.4, 1.0]) + 0.3
    s = ccplan.config_from_cables(dl)
    assert s.residual_mm == pytest.approx(0.3 * np.sqrt(6.0), abs=1e-9)
    assert s.q[0] == pytest.approx(0.9, abs=1e-9)


def test_cable_jacobian_matches_finite_differences():
    q = np.array([0.9, 0.3, 0.4, 1.0])
    J = ccplan.cable_jacobian(q)
    assert J.shape == (6, 4)
    for j in range(4):
        dq = np.zeros(4)
        dq[j] = 1e-6
        fd = (ccplan.cable_changes(q + dq) - ccplan.cable_changes(q - dq)) / 2e-6
        np.testing.assert_allclose(J[:, j], fd, atol=1e-6)


def test_ik_example1_goal_and_mirror():
    x = ccplan.tool_pose(EXAMPLE1_GOAL)[:3, 3]
    r = ccplan.solve_ik(x)
    assert r.found, r.message
    assert len(r.solutions) == len(r) >= 1
    assert r.configurations.shape == (len(r), 4)
    for s in r.solutions:
        assert np.linalg.norm(ccplan.tool_pose(s.q)[:3, 3] - x) < 0.01
        assert s.position_error_mm < 0.01
    m = ccplan.solve_ik(x * [1, -1, 1])
    assert m.found
    # Every branch has its mirror image (phi -> 2 pi - phi) among the mirrored target's.
    for q in r.configurations:
        mq = q.copy()
        mq[1::2] = (-mq[1::2]) % (2 * np.pi)
        best = min(np.abs(t[0::2] - mq[0::2]).sum() +
                   (mq[0::2] * np.abs((t[1::2] - mq[1::2] + np.pi) % (2 * np.pi) - np.pi)).sum()
                   for t in m.configurations)
        assert best < 1e-3


def test_ik_position_and_axis_recovers_the_configuration():
    for q in (EXAMPLE1_GOAL, EXAMPLE1_START, np.array([0.6, 1.0, 0.9, 5.0])):
        T = ccplan.tool_pose(q)
        r = ccplan.solve_ik(T[:3, 3], axis=T[:3, 2])
        assert r.found, r.message
        hit = False
        for s in r.solutions:
            assert s.position_error_mm < 0.01 and s.axis_error_rad < 1e-5
            d = s.q - q
            d[1::2] = (d[1::2] + np.pi) % (2 * np.pi) - np.pi
            hit = hit or np.abs(d).max() < 1e-4
        assert hit


def test_ik_unreachable_and_bad_input():
    r = ccplan.solve_ik([0, 0, 400])
    assert not r.found
    assert r.best_residual == pytest.approx(96.0, abs=0.5)
    assert r.message
    with pytest.raises(ValueError):
        ccplan.solve_ik([np.nan, 0, 0])
    with pytest.raises(ValueError):
        ccplan.solve_ik([0, 0, 300], axis=[0, 0, 0])
    opts = ccplan.IkOptions()
    opts.random_seeds = 4
    assert ccplan.solve_ik(ccplan.tool_pose(EXAMPLE1_GOAL)[:3, 3], options=opts).found


def test_custom_robots():
    one = ccplan.Robot([ccplan.Segment(150.0, 10.0)])
    assert (one.dof, one.num_cables, one.num_segments) == (2, 3, 1)
    deg = np.pi / 180
    three = ccplan.Robot([
        ccplan.Segment(120.0, 10.0, hole_angles=[0, 90 * deg, 180 * deg, 270 * deg]),
        ccplan.Segment(100.0, 10.0, hole_angles=[30 * deg, 120 * deg, 210 * deg]),
        ccplan.Segment(80.0, 5.0, hole_angles=[60 * deg, 150 * deg, 240 * deg], cable_radius=6.0),
    ], body_radius=8.0)
    assert (three.dof, three.num_cables) == (6, 10)
    q = np.array([0.5, 0.2, 0.4, 1.0, 0.3, 2.0])
    assert ccplan.cable_changes(q, robot=three).shape == (10,)
    np.testing.assert_allclose(ccplan.config_from_cables(ccplan.cable_changes(q, robot=three), robot=three).q, q, atol=1e-9)
    r = ccplan.solve_ik(ccplan.tool_pose(q, robot=three)[:3, 3], robot=three)
    assert r.found and r.solutions[0].position_error_mm < 0.01
    assert ccplan.tool_jacobian(q, robot=three).shape == (6, 6)


def test_bad_input_raises_value_error_with_the_message(robot):
    with pytest.raises(ValueError, match="3 values, the robot has 4 joints"):
        ccplan.tool_pose([1, 2, 3])
    with pytest.raises(ValueError, match="theta1"):
        ccplan.tool_pose([3.0, 0, 0, 0])
    with pytest.raises(ValueError, match="phi2 is not finite"):
        ccplan.cable_changes([0.1, 0, 0.1, np.nan])
    with pytest.raises(ValueError, match="expected 6 cable changes"):
        ccplan.config_from_cables([1, 2, 3])
    with pytest.raises(ValueError, match="outside"):
        ccplan.backbone_point([0, 0, 0, 0], 1000.0)
    with pytest.raises(ValueError, match="no segments"):
        ccplan.Robot([])
    with pytest.raises(ValueError, match="bendingLength"):
        ccplan.Robot([ccplan.Segment(-1.0)])
    with pytest.raises(ValueError, match="duplicate cable hole"):
        ccplan.Robot([ccplan.Segment(100.0), ccplan.Segment(100.0)])
    with pytest.raises(ValueError):
        robot.check_config([0, 0, 0])
    assert robot.in_bounds([0, 0, 0, 0]) and not robot.in_bounds([0, 0, 0, np.inf])
    with pytest.raises(TypeError):
        ccplan.tool_pose("not a configuration")


def test_angles():
    assert ccplan.wrap_angle(-0.5) == pytest.approx(2 * np.pi - 0.5)
    assert ccplan.angle_diff(0.1, 2 * np.pi - 0.1) == pytest.approx(-0.2)
