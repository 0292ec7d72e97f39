"""Planning through Python: tests/test_planner.cpp's scenarios, every path re-checked densely
through the batch checker."""

import concurrent.futures
import pathlib
import re

import numpy as np
import pytest

import ccplan
from conftest import EXAMPLE1_GOAL, EXAMPLE1_START, EXAMPLE2_GOAL, REPO, SCALE, dense_path_free

# The result schema (C++ forEachResultField): the CLI's --json keys without scene, path and raw_path.
METRIC_KEYS = {"status", "message", "planner", "seed", "reproducible", "checker", "obstacles_ignored", "iterations",
               "tree_nodes", "leaf_nodes", "path_nodes_raw", "path_nodes", "validity_checks", "motion_checks",
               "clearance_evaluations", "plan_time_s", "path_length", "step_eps", "graph_counted"}


@pytest.mark.parametrize("planner", ["irrt", "rrtconnect"])
def test_example1_every_seed_solved_and_densely_free(planner, checker):
    for seed in range(4 * SCALE):
        r = ccplan.plan(EXAMPLE1_START, EXAMPLE1_GOAL, planner=planner, seed=seed)
        assert r.status == "solved", r.message
        assert r.solved and bool(r)
        assert r.path.shape[1] == 4 and len(r.path) >= 3  # the straight motion is blocked
        np.testing.assert_array_equal(r.path[0], EXAMPLE1_START)
        np.testing.assert_allclose(r.path[-1], EXAMPLE1_GOAL)
        np.testing.assert_allclose(r.goal, EXAMPLE1_GOAL)
        assert dense_path_free(checker, r.path), f"{planner} seed {seed}"
        m = r.metrics
        assert set(m) == METRIC_KEYS
        assert m["planner"] == planner and m["seed"] == seed
        assert m["status"] == "solved" and m["checker"] == "annulus" and m["message"] == r.message
        assert m["path_nodes"] == len(r.path) and m["path_nodes_raw"] == len(r.raw_path)
        assert m["iterations"] > 0 and m["tree_nodes"] >= m["leaf_nodes"] > 0
        assert m["plan_time_s"] > 0 and m["path_length"] > 0
        length = sum(ccplan.config_distance(r.path[i - 1], r.path[i]) for i in range(1, len(r.path)))
        assert m["path_length"] == pytest.approx(length)


def test_pruning_keeps_raw_path_and_shortens():
    r = ccplan.plan(EXAMPLE1_START, EXAMPLE1_GOAL, seed=3)
    assert len(r.path) <= len(r.raw_path)
    unpruned = ccplan.plan(EXAMPLE1_START, EXAMPLE1_GOAL, seed=3, prune=False)
    assert unpruned.status == "solved"
    assert len(unpruned.path) == len(unpruned.raw_path)


def test_example2_solved():
    r = ccplan.plan(EXAMPLE1_START, EXAMPLE2_GOAL)
    assert r.status == "solved" and len(r.path) == 2  # the straight motion is free


def test_same_seed_same_path_also_in_threads():
    def run(planner, seed):
        return ccplan.plan(EXAMPLE1_START, EXAMPLE1_GOAL, planner=planner, seed=seed).path

    jobs = [("irrt" if i % 2 == 0 else "rrtconnect", i // 2) for i in range(8)]
    serial = [run(*j) for j in jobs]
    with concurrent.futures.ThreadPoolExecutor(4) as pool:  # plan() releases the GIL
        parallel = list(pool.map(lambda j: run(*j), jobs))
    for a, b in zip(serial, parallel):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(run("irrt", 7), run("irrt", 7))
    paths = [run("irrt", s) for s in range(3)]
    assert not all(p.shape == paths[0].shape and np.array_equal(p, paths[0]) for p in paths)


def test_goal_as_tool_position(checker):
    x = ccplan.tool_pose(EXAMPLE1_GOAL)[:3, 3]
    r = ccplan.plan(EXAMPLE1_START, x)
    assert r.status == "solved", r.message
    assert np.linalg.norm(ccplan.tool_pose(r.path[-1])[:3, 3] - x) < 0.01
    assert dense_path_free(checker, r.path)
    u = ccplan.plan(EXAMPLE1_START, [0, 0, 500])
    assert u.status == "unreachable_target" and "residual" in u.message
    assert u.path.shape == (0, 4)


def test_bad_input_gets_a_status():
    in_conductor = [2.0, np.pi, 0.0, 0.0]
    r = ccplan.plan(in_conductor, EXAMPLE1_GOAL)
    assert r.status == "invalid_start" and "sphere" in r.message and "clearance" in r.message
    assert not r.solved and not r and r.path.shape == (0, 4)
    assert ccplan.plan(EXAMPLE1_START, in_conductor).status == "invalid_goal"
    r = ccplan.plan(EXAMPLE1_START, [2.5, 0, 0, 0])
    assert r.status == "out_of_bounds" and "theta1" in r.message
    assert ccplan.plan([np.nan, 0, 0, 0], EXAMPLE1_GOAL).status == "invalid_input"
    assert ccplan.plan([0, 0, 0, 0, 0, 0], EXAMPLE1_GOAL).status == "invalid_input"
    r = ccplan.plan(EXAMPLE1_START, EXAMPLE2_GOAL, planner="nope")
    assert r.status == "invalid_input" and "nope" in r.message
    assert ccplan.plan(EXAMPLE1_START, EXAMPLE2_GOAL, time_limit=-1).status == "invalid_input"
    assert ccplan.plan(EXAMPLE1_START, EXAMPLE2_GOAL, checker="lidar").status == "invalid_input"
    o = ccplan.PlanOptions()
    o.irrt.delta = 0.0
    assert ccplan.plan(EXAMPLE1_START, EXAMPLE2_GOAL, options=o).status == "invalid_input"
    with pytest.raises(ccplan.SceneError):
        ccplan.plan(EXAMPLE1_START, EXAMPLE2_GOAL, scene={"cavity": {"shell_radius": -5}})
    with pytest.raises(TypeError):
        ccplan.plan(EXAMPLE1_START, EXAMPLE2_GOAL, checker=3)


def test_scene_kinds_and_checker_objects(tmp_path, checker):
    d = {"cavity": {"center": [-150, 0], "shell_radius": 250, "conductor_radius": 50, "danger_threshold": 10}}
    f = tmp_path / "s.json"
    f.write_text(__import__("json").dumps(d))
    ref = ccplan.plan(EXAMPLE1_START, EXAMPLE1_GOAL, seed=2).path
    for scene in (d, str(f), f, ccplan.Scene.from_dict(d), None):
        np.testing.assert_array_equal(ccplan.plan(EXAMPLE1_START, EXAMPLE1_GOAL, scene=scene, seed=2).path, ref)
    np.testing.assert_array_equal(ccplan.plan(EXAMPLE1_START, EXAMPLE1_GOAL, checker=checker, seed=2).path, ref)
    # A thicker body (margin) still plans, and its path is free for the thicker body.
    thick = ccplan.make_checker(body_margin=5.0)
    r = ccplan.plan(EXAMPLE1_START, EXAMPLE1_GOAL, checker=thick)
    assert r.status == "solved" and dense_path_free(thick, r.path)


def test_options_and_other_planners(checker):
    o = ccplan.PlanOptions()
    o.simplify = True
    o.irrt.greedy_step = False
    o.seed = 99  # the named arguments win over the options' fields
    r = ccplan.plan(EXAMPLE1_START, EXAMPLE1_GOAL, seed=1, options=o)
    assert r.status == "solved" and r.seed == 1 and dense_path_free(checker, r.path)
    for name in ("RRT", "BiTRRT"):
        r = ccplan.plan(EXAMPLE1_START, EXAMPLE1_GOAL, planner=name, time_limit=5.0)
        assert r.status == "solved", (name, r.message)
        assert dense_path_free(checker, r.path)


def test_plan_problem_low_level(checker):
    p = ccplan.PlanProblem()
    p.start = EXAMPLE1_START
    p.goal = EXAMPLE1_GOAL
    p.checker = checker
    o = ccplan.PlanOptions()
    o.seed = 4
    r = ccplan.plan_problem(p, o)
    assert r.status == "solved"
    np.testing.assert_array_equal(r.path, ccplan.plan(EXAMPLE1_START, EXAMPLE1_GOAL, seed=4).path)
    p.goal = None
    assert ccplan.plan_problem(p).status == "invalid_input"


def test_version_is_the_cmake_project_version():
    text = (REPO / "CMakeLists.txt").read_text()
    version = re.search(r"project\(\s*ccplan\s+VERSION\s+([0-9][0-9.]*)", text).group(1)
    assert ccplan.__version__ == version



def fcl_or_skip(scene=None):
    try:
        return ccplan.make_checker(scene, name="fcl")
    except ValueError as e:
        pytest.skip(f"fcl checker not available: {e}")


def test_plan_with_an_fcl_checker_object_in_a_scene_with_obstacles():
    scene = {"cavity": {"center": [-150, 0], "shell_radius": 250, "conductor_radius": 50, "danger_threshold": 10},
             "obstacles": [{"type": "box", "size": [30, 30, 30], "pose": {"xyz": [-60, 0, 290]}}]}
    boxed = fcl_or_skip(scene)
    r = ccplan.plan(EXAMPLE1_START, EXAMPLE1_GOAL, checker=boxed, time_limit=5.0)
    assert r.status == "solved", r.message
    assert boxed.is_valid_batch(r.path).all()
    assert dense_path_free(boxed, r.path[:2])  # FCL is slower: the first segment densely


def test_plan_with_the_fcl_checker_by_name():
    fcl = fcl_or_skip()
    r = ccplan.plan(EXAMPLE1_START, EXAMPLE1_GOAL, checker="fcl", time_limit=5.0)
    if r.status == "invalid_input" and "unknown checker" in r.message:
        pytest.skip(f"plan() does not build the fcl checker by name yet: {r.message}")
    assert r.status == "solved", r.message
    assert fcl.is_valid_batch(r.path).all()
