"""The reusable planner through Python (tests/test_planner_object.cpp's scenarios): a
Planner's solve gives ccplan.plan's result seed for seed, ccplan.plan's kept planners give a
new Planner's, bad arguments raise ValueError, and two Planners in two threads repeat the
serial results."""

import concurrent.futures

import numpy as np
import pytest

import ccplan
from conftest import EXAMPLE1_GOAL, EXAMPLE1_START, EXAMPLE2_GOAL, dense_path_free

SAME_WORK = ("iterations", "tree_nodes", "leaf_nodes", "path_nodes_raw", "path_nodes", "validity_checks",
             "motion_checks")


def assert_same_run(a, b):
    assert type(a) is type(b)
    assert a.status == b.status, (a.message, b.message)
    np.testing.assert_array_equal(a.path, b.path)
    assert a.seed == b.seed and a.planner == b.planner and a.checker == b.checker
    ma, mb = a.metrics, b.metrics
    for key in SAME_WORK:
        assert ma[key] == mb[key], key


@pytest.mark.parametrize("planner", ["irrt", "rrtconnect", "RRT"])
def test_solve_equals_plan_seed_for_seed(planner, checker):
    p = ccplan.Planner(checker=checker, planner=planner, time_limit=5.0)
    assert p.planner == planner and p.checker is not None and p.robot.dof == 4
    for seed in (3, 0, 7, 0):
        for goal in (EXAMPLE1_GOAL, EXAMPLE2_GOAL):
            got = p.solve(EXAMPLE1_START, goal, seed=seed)
            expected = ccplan.plan(EXAMPLE1_START, goal, planner=planner, checker=checker, seed=seed,
                                   time_limit=5.0)
            assert got.status == "solved", got.message
            assert_same_run(got, expected)
            assert dense_path_free(checker, got.path)


def test_plan_keeps_planners_that_plan_as_new_ones(checker):
    # ccplan.plan keeps the planners of its last set-ups per thread; each call still returns
    # what a Planner built for it returns, also after clear_plan_cache.
    thick = ccplan.make_checker(body_margin=3.0)  # another checker object, with other plans
    calls = [dict(checker=checker), dict(checker=thick), dict(planner="rrtconnect", checker=checker),
             dict(), dict(planner="RRT", checker=checker), dict(checker=checker, prune=False)]
    for round_ in range(3):
        if round_ == 2:
            ccplan.clear_plan_cache()
        for k, kwargs in enumerate(calls):
            seed = (round_ + k) % 4
            got = ccplan.plan(EXAMPLE1_START, EXAMPLE1_GOAL, seed=seed, **kwargs)
            expected = ccplan.Planner(**kwargs).solve(EXAMPLE1_START, EXAMPLE1_GOAL, seed=seed)
            assert got.status == "solved", got.message
            assert_same_run(got, expected)


def test_scene_goal_position_and_default_seed():
    # Built from the default scene (no checker given); the goal as a tool position.
    p = ccplan.Planner(seed=2)
    target = [-195.35, -109.28, 110.14]
    assert_same_run(p.solve(EXAMPLE1_START, target), ccplan.plan(EXAMPLE1_START, target, seed=2))
    assert_same_run(p.solve(EXAMPLE1_START, EXAMPLE1_GOAL), ccplan.plan(EXAMPLE1_START, EXAMPLE1_GOAL, seed=2))
    r = p.solve(EXAMPLE1_START, EXAMPLE1_GOAL)
    traj = r.trajectory()  # a result like any other: it carries its robot and checker
    assert traj.duration > 0


def test_bad_arguments_raise_value_error_and_bad_endpoints_are_statuses(checker):
    with pytest.raises(ValueError, match="nope"):
        ccplan.Planner(planner="nope")
    with pytest.raises(ValueError, match="time limit"):
        ccplan.Planner(time_limit=-1.0)
    with pytest.raises(ValueError, match="lidar"):
        ccplan.Planner(checker="lidar")
    with pytest.raises(ValueError, match="scene"):
        ccplan.Planner(scene={"cavity": {"center": [-150, 0], "shell_radius": 250, "conductor_radius": 50,
                                         "danger_threshold": 10}}, checker=checker)
    o = ccplan.PlanOptions()
    o.irrt.delta = 0.0
    with pytest.raises(ValueError, match="delta"):
        ccplan.Planner(options=o)
    o = ccplan.PlanOptions()
    assert o.range is None  # unset: the planner's default
    o.range = 0.0
    with pytest.raises(ValueError, match="range"):
        ccplan.Planner(options=o)
    o = ccplan.PlanOptions()
    o.range = 1.0  # irrt's step is irrt.delta
    with pytest.raises(ValueError, match="irrt.delta"):
        ccplan.Planner(options=o)
    with pytest.raises(TypeError):
        ccplan.Planner(checker=3)
    p = ccplan.Planner(checker=checker)
    assert p.solve([np.nan, 0, 0, 0], EXAMPLE1_GOAL).status == "invalid_input"
    assert p.solve(EXAMPLE1_START, [2.5, 0, 0, 0]).status == "out_of_bounds"
    assert p.solve(EXAMPLE1_START, [0, 0]).status == "invalid_input"
    assert p.solve(EXAMPLE1_START, EXAMPLE1_GOAL).status == "solved"


def test_two_planners_in_two_threads_repeat_the_serial_results(checker):
    def run(planner):
        p = ccplan.Planner(checker=checker, planner=planner)
        return [p.solve(EXAMPLE1_START, EXAMPLE1_GOAL if s % 2 else EXAMPLE2_GOAL, seed=s) for s in range(8)]

    serial = [run("irrt"), run("rrtconnect")]
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        threaded = list(pool.map(run, ["irrt", "rrtconnect"]))
    for a, b in zip(serial, threaded):
        for x, y in zip(a, b):
            assert_same_run(x, y)


def test_planner_params_reach_ompl_and_pickle(checker):
    import pickle
    base = ccplan.PlanOptions()
    base.planner = "RRT"
    other = ccplan.PlanOptions()
    other.planner = "RRT"
    other.planner_params = {"goal_bias": "0.5"}
    again = pickle.loads(pickle.dumps(other))
    assert again.planner_params == {"goal_bias": "0.5"}
    a = ccplan.Planner(checker=checker, options=base).solve(EXAMPLE1_START, EXAMPLE1_GOAL)
    b = ccplan.Planner(checker=checker, options=again).solve(EXAMPLE1_START, EXAMPLE1_GOAL)
    assert a.solved and b.solved and dense_path_free(checker, b.path)
    assert (a.metrics["iterations"], a.metrics["motion_checks"]) != (b.metrics["iterations"], b.metrics["motion_checks"])
    bad = ccplan.PlanOptions()
    bad.planner = "RRT"
    bad.planner_params = {"goal_bia": "0.1"}
    with pytest.raises(ValueError, match="goal_bias"):
        ccplan.Planner(checker=checker, options=bad)


def test_named_arguments_override_options_only_when_given(checker):
    # options.planner is not replaced by a default of the named argument: one value per setting.
    o = ccplan.PlanOptions()
    o.planner, o.seed = "rrtconnect", 3
    assert ccplan.Planner(checker=checker, options=o).planner == "rrtconnect"
    r = ccplan.plan(EXAMPLE1_START, EXAMPLE1_GOAL, checker=checker, options=o)
    assert (r.planner, r.seed) == ("rrtconnect", 3)
    r = ccplan.plan(EXAMPLE1_START, EXAMPLE1_GOAL, checker=checker, options=o, planner="irrt", seed=4)
    assert (r.planner, r.seed) == ("irrt", 4)
    p, opts = ccplan._ccplan._plan_args(EXAMPLE1_START, EXAMPLE1_GOAL, checker=checker, options=o, time_limit=2.5)
    assert (opts.planner, opts.seed, opts.time_limit) == ("rrtconnect", 3, 2.5)
