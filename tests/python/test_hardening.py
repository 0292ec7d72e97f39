"""Bad input and odd values through Python: the same validation as C++ and the CLI, and a
plan() that Ctrl-C can stop."""

import math
import os
import signal
import threading
import time

import numpy as np
import pytest

import ccplan
from conftest import CTRL_C_TIME_LIMIT, EXAMPLE1_GOAL, EXAMPLE1_START, EXAMPLE2_GOAL, WALL_SCENE

# Free by the checker (clearance 0.028 mm) but below the certified motion floor of 0.1 mm.
BELOW_FLOOR = np.array([1.6018878173828126, 3.638560180664063, 1.166741943359375, 2.18498779296875])


@pytest.mark.parametrize("floor", [0.0, -1.0, math.nan, math.inf, 1e-9])
def test_check_motion_validates_the_floor_like_cpp(checker, floor):
    # floor 0 marched forever (ignoring Ctrl-C); NaN silently said "in collision".
    with pytest.raises(ValueError, match="clearance floor must be finite and >= 0.001"):
        checker.check_motion(EXAMPLE1_START, EXAMPLE2_GOAL, floor=floor)
    assert checker.check_motion(EXAMPLE1_START, EXAMPLE2_GOAL, floor=0.001).valid


@pytest.mark.parametrize("limit", [1e10, 2e10, math.inf])
def test_huge_and_infinite_time_limits_solve(limit):
    r = ccplan.plan(EXAMPLE1_START, EXAMPLE1_GOAL, time_limit=limit)
    assert r.status == "solved", r.message
    assert r.metrics["iterations"] > 0


@pytest.mark.parametrize("limit", [0.0, -1.0, math.nan])
def test_bad_time_limits_are_invalid_input(limit):
    r = ccplan.plan(EXAMPLE1_START, EXAMPLE1_GOAL, time_limit=limit)
    assert r.status == "invalid_input"
    assert "time limit" in r.message


def test_goal_below_the_motion_floor_is_invalid_goal():
    t0 = time.monotonic()
    r = ccplan.plan(EXAMPLE1_START, BELOW_FLOOR)
    assert time.monotonic() - t0 < 0.5  # it used to spend the whole limit, then time out
    assert r.status == "invalid_goal"
    assert "floor of 0.100 mm" in r.message


@pytest.mark.parametrize("spacing", [1e-300, 1e-9, 1e-6])
def test_tiny_sphere_spacing_is_refused(spacing):
    with pytest.raises(ValueError, match="gives more than 1000000 points"):
        ccplan.BodyModel(spacing=spacing)


def test_huge_phi_start_is_where_fk_puts_it():
    start = np.array([0.3, 1e17, 1.1, 3.93])
    r = ccplan.plan(start, EXAMPLE2_GOAL)
    assert r.status == "solved", r.message
    np.testing.assert_allclose(ccplan.tool_pose(r.path[0])[:3, 3], ccplan.tool_pose(start)[:3, 3], atol=1e-9)


def test_reproducible_flag():
    assert ccplan.plan(EXAMPLE1_START, EXAMPLE1_GOAL).reproducible
    r = ccplan.plan(EXAMPLE1_START, EXAMPLE1_GOAL, planner="KPIECE1")
    assert not r.reproducible and r.metrics["reproducible"] is False


def test_ctrl_c_interrupts_plan_with_a_status(ctrl_c):
    # No path exists through WALL_SCENE: only Ctrl-C ends the run within its limit.
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    t0 = time.monotonic()
    try:
        r = ccplan.plan(EXAMPLE1_START, EXAMPLE1_GOAL, scene=WALL_SCENE, checker="fcl", time_limit=CTRL_C_TIME_LIMIT)
    finally:
        timer.cancel()
    assert r.status == "interrupted", r.message
    assert 0.4 < time.monotonic() - t0 < 5.0
