"""Trajectories through Python: tests/test_trajectory.cpp's scenarios on a planned path."""

import json

import numpy as np
import pytest

import ccplan
from conftest import EXAMPLE1_GOAL, EXAMPLE1_START, EXAMPLE2_GOAL, motion_delta

HEADER = "t,theta1,phi1,theta2,phi2,dl1_1,dl1_2,dl1_3,dl2_1,dl2_2,dl2_3"


@pytest.fixture(scope="module")
def planned():
    r = ccplan.plan(EXAMPLE1_START, EXAMPLE1_GOAL, seed=1)
    assert r.status == "solved", r.message
    return r


def wrapped_close(a, b, atol):
    d = np.asarray(a, float) - np.asarray(b, float)
    d[..., 1::2] = (d[..., 1::2] + np.pi) % (2 * np.pi) - np.pi
    return np.abs(d).max() <= atol


def test_sample_table_starts_and_ends_on_the_path(planned):
    t = planned.trajectory()
    assert t.duration == pytest.approx(t.minimum_duration) and t.duration > 0
    assert t.column_names == HEADER.split(",") and t.csv_header == HEADER
    table = t.sample()
    assert table.shape[1] == 11
    np.testing.assert_allclose(np.diff(table[:-1, 0]), 0.05)  # the motor period
    assert table[-1, 0] == pytest.approx(t.duration)
    assert wrapped_close(table[0, 1:5], EXAMPLE1_START, 1e-12)
    assert wrapped_close(table[-1, 1:5], EXAMPLE1_GOAL, 1e-9)
    assert len(t.pieces) == len(planned.path) - 1
    np.testing.assert_allclose(t.sample_times(), table[:, 0])
    assert t.sample(0.01).shape[0] > table.shape[0]


def test_cable_columns_are_ik1_of_the_joint_columns(planned):
    table = planned.trajectory().sample(0.01)
    for row in table:
        np.testing.assert_allclose(row[5:], ccplan.cable_changes(row[1:5]), atol=1e-9)


def test_limits_hold_and_every_sample_is_free(planned, checker):
    limits = ccplan.TrajectoryLimits()
    t = planned.trajectory(limits=limits)
    s = t.evaluate(np.arange(0.0, t.duration, 1e-3))
    assert s["q"].shape == (len(s["t"]), 4) and s["cables"].shape == (len(s["t"]), 6)
    tol = 1 + 1e-6
    assert np.abs(s["qd"][:, 0::2]).max() <= limits.theta_velocity * tol
    assert np.abs(s["qd"][:, 1::2]).max() <= limits.phi_velocity * tol
    assert np.abs(s["qdd"][:, 0::2]).max() <= limits.theta_acceleration * tol
    assert np.abs(s["qdd"][:, 1::2]).max() <= limits.phi_acceleration * tol
    assert np.abs(s["cable_velocity"]).max() <= limits.cable_velocity * tol
    assert np.abs(s["cable_acceleration"]).max() <= limits.cable_acceleration * tol
    assert checker.is_valid_batch(s["q"]).all()
    one = t.state(1.0)
    np.testing.assert_allclose(one["q"], t.evaluate(np.array([1.0]))["q"][0])


def test_single_rest_to_rest_quintic_peaks():
    path = np.array([EXAMPLE1_START, EXAMPLE2_GOAL])
    t = ccplan.trajectory(path, duration=10.0)
    assert t.duration == 10.0 and len(t.pieces) == 1
    s = t.evaluate(np.linspace(0.0, 10.0, 20001))
    delta = np.abs(motion_delta(EXAMPLE1_START, EXAMPLE2_GOAL))
    np.testing.assert_allclose(np.abs(s["qd"]).max(axis=0), 15 / 8 * delta / 10.0, rtol=1e-6)
    np.testing.assert_allclose(np.abs(s["qdd"]).max(axis=0), 10 / np.sqrt(3) * delta / 100.0, rtol=1e-4)
    np.testing.assert_allclose(s["qd"][[0, -1]], 0.0, atol=1e-12)
    np.testing.assert_allclose(s["qdd"][[0, -1]], 0.0, atol=1e-12)


def test_duration_blend_and_exports(planned, checker, tmp_path):
    slow = planned.trajectory(duration=60.0)
    assert slow.duration == 60.0
    with pytest.raises(ValueError, match="duration.*enforce_limits=False"):
        planned.trajectory(duration=0.5)
    assert planned.trajectory(duration=0.5, enforce_limits=False).duration == 0.5
    with pytest.raises(ValueError, match="checker"):
        ccplan.trajectory(planned.path, blend=True)  # a bare path has no checker to certify blends
    blended = planned.trajectory(blend=True)  # the plan's own checker
    assert ccplan.trajectory(planned.path, blend=True, checker=checker).duration == blended.duration
    assert blended.duration <= planned.trajectory().duration + 1e-9
    assert checker.is_valid_batch(blended.evaluate(np.arange(0, blended.duration, 1e-3))["q"]).all()
    csv = planned.trajectory().to_csv()
    assert csv.splitlines()[0] == HEADER and len(csv.splitlines()) == planned.trajectory().sample().shape[0] + 1
    f = tmp_path / "trajectory.csv"
    planned.trajectory().write_csv(f)
    assert f.read_text() == csv
    doc = json.loads(planned.trajectory().to_json())
    assert doc["columns"] == HEADER.split(",")


def test_bad_input_is_a_value_error(planned):
    with pytest.raises(ValueError, match="period"):
        ccplan.trajectory(planned.path, period=0.0)
    with pytest.raises(ValueError, match="empty"):
        ccplan.trajectory(np.zeros((0, 4)))
    with pytest.raises(ValueError, match=r"\(N, 4\)"):
        ccplan.trajectory(np.zeros((2, 3)))
    limits = ccplan.TrajectoryLimits()
    limits.cable_velocity = np.nan
    with pytest.raises(ValueError, match="cable"):
        ccplan.trajectory(planned.path, limits=limits)
    with pytest.raises(ValueError, match="invalid_start"):
        ccplan.plan([2.0, np.pi, 0, 0], EXAMPLE1_GOAL).trajectory()
    with pytest.raises(RuntimeError):
        planned.trajectory().write_csv("/nonexistent-dir/x.csv")
