"""Shared fixtures and helpers of the Python tests (the same scenarios as tests/*.cpp)."""

import os
import pathlib
import signal

import numpy as np
import pytest

import ccplan

REPO = pathlib.Path(__file__).resolve().parents[2]
# Scales the randomised tests' counts, as for the C++ tests (scripts/test.sh).
SCALE = max(1, int(os.environ.get("CCPLAN_TEST_SCALE", "1")))

# The paper's Example 1 (docs/method.md), rounded as printed, and a nearby Example 2 goal.
EXAMPLE1_START = np.array([1.57, 2.36, 1.10, 3.93])
EXAMPLE1_GOAL = np.array([1.57, 3.93, 1.10, 2.36])
EXAMPLE2_GOAL = np.array([1.40, 2.20, 1.00, 3.80])

# The Ctrl-C tests' problem: a thin wall on the plane y = 0 above z = 100 mm, Example 1's start
# and goal on its two sides (both free), so no path exists and within the limit only Ctrl-C ends
# a plan. The limit (60 s, far beyond the 5 s those tests allow) makes a missed Ctrl-C a failure
# ("timeout") instead of a hang; tests/test_hardening.cpp interrupts a run without any limit.
WALL_SCENE = {"cavity": {"center": [-150, 0], "shell_radius": 250, "conductor_radius": 50, "danger_threshold": 10},
              "obstacles": [{"type": "box", "size": [2000, 2, 2000], "pose": {"xyz": [0, 0, 1100]}}]}
CTRL_C_TIME_LIMIT = 60.0


def motion_delta(a, b):
    """b - a along the straight C-space motion: theta linear, phi the shorter arc."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    d = b - a
    d[1::2] = (d[1::2] + np.pi) % (2 * np.pi) - np.pi
    return d


def dense_configs(a, b, max_joint_step=2.5e-5):
    """(n+1, dof) configurations along a -> b, no joint moving more than max_joint_step
    between rows (a backbone point then moves well under 0.1 mm), like tests/support/scenarios.hpp."""
    d = motion_delta(a, b)
    n = max(1, int(np.ceil(np.abs(d).max() / max_joint_step)))
    t = np.linspace(0.0, 1.0, n + 1)[:, None]
    return np.asarray(a, float)[None, :] + t * d[None, :]


def dense_path_free(checker, path):
    """Every configuration along every segment of path is valid (batch checker)."""
    return all(checker.is_valid_batch(dense_configs(path[i - 1], path[i])).all()
               for i in range(1, len(path)))


def random_configs(rng, n, robot=None):
    robot = robot or ccplan.Robot.prototype()
    q = np.empty((n, robot.dof))
    for i, s in enumerate(robot.segments):
        q[:, 2 * i] = rng.uniform(s.theta_min, s.theta_max, n)
        q[:, 2 * i + 1] = rng.uniform(0.0, 2 * np.pi, n)
    return q


@pytest.fixture(scope="session")
def robot():
    return ccplan.Robot.prototype()


@pytest.fixture(scope="session")
def checker():
    return ccplan.make_checker()


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


@pytest.fixture
def ctrl_c():
    """Ctrl-C as an interactive Python has it, for the tests that send themselves SIGINT.

    Python installs its KeyboardInterrupt handler only if SIGINT is not ignored when it starts,
    and a shell starts background jobs with SIGINT ignored: run so, those tests waited for a
    signal that never came. The handler is restored afterwards."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
