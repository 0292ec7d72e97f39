"""ccplan.plan_many against its truth, the serial ccplan.plan: the same results in input order,
seed for seed, on this machine's threads and through executors (threads, processes, a local
Dask cluster); and pickle round trips of what crosses a process boundary."""

import concurrent.futures
import multiprocessing
import os
import pickle
import shutil
import signal
import threading
import time

import numpy as np
import pytest

import ccplan
from conftest import (CTRL_C_TIME_LIMIT, EXAMPLE1_GOAL, EXAMPLE1_START, EXAMPLE2_GOAL, REPO, WALL_SCENE, dense_path_free,
                      random_configs)

INSULATORS = REPO / "scenes" / "gis550_insulators.json"
# Generous: a timeout would differ between runs on a loaded machine.
TIME_LIMIT = 30.0
COMPARED_METRICS = ("iterations", "tree_nodes", "leaf_nodes", "path_nodes_raw", "path_nodes", "validity_checks",
                    "motion_checks", "clearance_evaluations", "path_length", "step_eps")


def random_free_pairs(n, seed=5):
    checker = ccplan.make_checker()
    rng = np.random.default_rng(seed)
    pairs = []
    while len(pairs) < n:
        q = random_configs(rng, 2)
        if all(checker.clearance(x) >= 1.0 for x in q):
            pairs.append((q[0], q[1]))
    return pairs


def suite_dicts():
    """Example 1 with 8 seeds and a few random pairs, as dicts of ccplan.plan's keywords."""
    out = [dict(start=EXAMPLE1_START, goal=EXAMPLE1_GOAL, seed=s, time_limit=TIME_LIMIT) for s in range(8)]
    out += [dict(start=a, goal=b, seed=11, planner="rrtconnect", time_limit=TIME_LIMIT)
            for a, b in random_free_pairs(3)]
    return out


def serial(dicts):
    return [ccplan.plan(**d) for d in dicts]


def assert_same_run(batch, reference):
    assert len(batch) == len(reference)
    for i, (a, b) in enumerate(zip(batch, reference)):
        assert a.status == b.status, (i, a.message, b.message)
        np.testing.assert_array_equal(a.path, b.path, err_msg=f"problem {i}")
        np.testing.assert_array_equal(a.raw_path, b.raw_path, err_msg=f"problem {i}")
        np.testing.assert_array_equal(a.goal, b.goal, err_msg=f"problem {i}")
        assert (a.seed, a.planner, a.checker) == (b.seed, b.planner, b.checker)
        assert {k: a.metrics[k] for k in COMPARED_METRICS} == {k: b.metrics[k] for k in COMPARED_METRICS}, i


@pytest.fixture(scope="module")
def suite():
    dicts = suite_dicts()
    reference = serial(dicts)
    assert all(r.solved for r in reference)
    # Eight seeds are eight searches, not one result copied.
    assert len({r.path.tobytes() for r in reference[:8]}) > 1
    return dicts, reference


def test_plan_many_on_this_machine_equals_the_serial_run(suite):
    dicts, reference = suite
    for threads in (0, 1, 3):
        assert_same_run(ccplan.plan_many(dicts, threads=threads), reference)


def test_plan_problems_with_shared_and_per_problem_options(suite):
    dicts, reference = suite
    pairs = [ccplan._ccplan._plan_args(**d) for d in dicts]
    problems = [p for p, _ in pairs]
    assert_same_run(ccplan.plan_many(problems, [o for _, o in pairs]), reference)
    shared = ccplan.PlanOptions()
    shared.seed, shared.time_limit = 3, TIME_LIMIT
    expected = [ccplan.plan_problem(p, shared) for p in problems]
    assert_same_run(ccplan.plan_many(problems, shared), expected)
    with pytest.raises(ValueError, match="2 option sets for 11 problems"):
        ccplan.plan_many(problems, [shared, shared])
    with pytest.raises(TypeError, match="PlanProblem or a dict"):
        ccplan.plan_many([(EXAMPLE1_START, EXAMPLE1_GOAL)])
    assert ccplan.plan_many([]) == []


def test_bad_input_is_that_problems_status():
    dicts = [dict(start=EXAMPLE1_START, goal=EXAMPLE2_GOAL), dict(start=[np.nan, 0, 0, 0], goal=EXAMPLE1_GOAL),
             dict(start=EXAMPLE1_START, goal=EXAMPLE2_GOAL, planner="nope"), dict(start=EXAMPLE1_START, goal=EXAMPLE2_GOAL),
             dict(start=EXAMPLE1_START, goal=EXAMPLE2_GOAL, scene=str(INSULATORS), checker="annulus")]
    expected = ["solved", "invalid_input", "invalid_input", "solved", "invalid_input"]
    assert [r.status for r in ccplan.plan_many(dicts, threads=2)] == expected
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        results = ccplan.plan_many(dicts, executor=pool, chunk_size=2)
    assert [r.status for r in results] == expected
    assert "nope" in results[2].message and "annulus" in results[4].message


def test_ctrl_c_stops_the_whole_batch(ctrl_c):
    # No path exists through WALL_SCENE: only the interrupt ends a plan within its limit. Two
    # threads, four problems: the two running end, the two waiting are not started.
    dicts = [dict(start=EXAMPLE1_START, goal=EXAMPLE1_GOAL, scene=WALL_SCENE, checker="fcl", seed=s,
                  time_limit=CTRL_C_TIME_LIMIT)
             for s in range(4)]
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    t0 = time.monotonic()
    try:
        results = ccplan.plan_many(dicts, threads=2)
    finally:
        timer.cancel()
    assert 0.4 < time.monotonic() - t0 < 5.0
    assert [r.status for r in results] == ["interrupted"] * 4, [r.message for r in results]
    assert sum("before this problem started" in r.message for r in results) == 2


def robots():
    d = np.pi / 180
    odd = ccplan.Robot([ccplan.Segment(150.3, 7.1, [0.1, 2.2, 4.3], 6.9, 0.01, 2.0),
                        ccplan.Segment(99.9, 0.0, [1.0 / 3, 1.4, 3.0, 5.5], 7.25, 0.0, 1.9),
                        ccplan.Segment(50.0, 10.0, [17 * d, 190 * d, 290 * d])], body_radius=9.5)
    return [ccplan.Robot.prototype(), odd]


def test_robots_and_scenes_pickle_exactly():
    for robot in robots():
        back = pickle.loads(pickle.dumps(robot))
        assert back == robot and back is not robot
        assert back.segments == robot.segments
        assert [s.hole_angles for s in back.segments] == [s.hole_angles for s in robot.segments]
    assert robots()[0] != robots()[1]
    scene = ccplan.Scene.from_file(str(INSULATORS))
    assert {o.type for o in scene.obstacles} == {"mesh", "cylinder", "box", "capsule"}
    back = pickle.loads(pickle.dumps(scene))
    assert back == scene and back.source == scene.source
    for a, b in zip(back.obstacles, scene.obstacles):
        assert a == b and a.name == b.name
        np.testing.assert_array_equal(a.pose, b.pose)
    assert pickle.loads(pickle.dumps(scene.cavity)) == scene.cavity
    assert pickle.loads(pickle.dumps(ccplan.Scene.default_scene())) != scene
    assert pickle.loads(pickle.dumps(ccplan.Scene())) == ccplan.Scene()


def test_problems_and_options_pickle_with_every_field():
    p, o = ccplan._ccplan._plan_args(EXAMPLE1_START, EXAMPLE1_GOAL, scene=str(INSULATORS), checker="fcl",
                                     seed=7, planner="rrtconnect", robot=robots()[0])
    o.irrt.delta, o.irrt.multipliers, o.sphere_spacing, o.simplify = 0.7, [0.5, 1.0], 8.0, True
    p2, o2 = pickle.loads(pickle.dumps((p, o)))
    assert p2.scene == p.scene and p2.robot == p.robot and o2.checker_name == "fcl"
    np.testing.assert_array_equal(p2.start, p.start)
    np.testing.assert_array_equal(p2.goal, p.goal)
    assert p2.goal_position is None and p2.checker is None
    assert (o2.planner, o2.seed, o2.simplify, o2.sphere_spacing) == ("rrtconnect", 7, True, 8.0)
    assert (o2.irrt.delta, o2.irrt.multipliers) == (0.7, [0.5, 1.0])
    p.checker = ccplan.make_checker()
    with pytest.raises(pickle.PicklingError, match="ready checker"):
        pickle.dumps(p)


def test_results_pickle_without_their_checker():
    r = ccplan.plan(EXAMPLE1_START, EXAMPLE1_GOAL, seed=2)
    back = pickle.loads(pickle.dumps(r))
    assert_same_run([back], [r])
    assert back.metrics == r.metrics and back.message == r.message and back.robot == r.robot
    assert back.collision_checker is None
    with pytest.raises(ValueError, match="no trajectory"):
        back.trajectory()
    checked = back.with_checker(ccplan.make_checker())
    assert checked.collision_checker is not None
    np.testing.assert_array_equal(checked.trajectory().sample(0.05), r.trajectory().sample(0.05))
    with pytest.raises(ValueError, match="another robot"):
        back.with_checker(ccplan.make_checker(robot=robots()[1]))
    rejected = pickle.loads(pickle.dumps(ccplan.plan([np.nan, 0, 0, 0], EXAMPLE1_GOAL)))
    assert rejected.status == "invalid_input" and rejected.path.shape == (0, 4)


def test_thread_and_process_pools_equal_the_serial_run(suite):
    dicts, reference = suite
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        assert_same_run(ccplan.plan_many(dicts, executor=pool, chunk_size=3), reference)
    spawn = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(2, mp_context=spawn) as pool:
        results = ccplan.plan_many(dicts, executor=pool, chunk_size=2)
    assert_same_run(results, reference)
    # The checkers came back: every path re-checked densely, a trajectory from the result.
    assert all(dense_path_free(r.collision_checker, r.path) for r in results)
    assert results[0].trajectory().duration > 0


def test_mesh_scene_crosses_processes_without_its_files(tmp_path):
    shutil.copy(INSULATORS, tmp_path / "scene.json")
    shutil.copytree(REPO / "scenes" / "meshes", tmp_path / "meshes")
    scene = ccplan.Scene.from_file(str(tmp_path / "scene.json"))
    dicts = [dict(start=EXAMPLE1_START, goal=g, scene=scene, checker="fcl", seed=s, time_limit=TIME_LIMIT)
             for s, g in ((0, EXAMPLE1_GOAL), (1, EXAMPLE2_GOAL))]
    reference = serial(dicts)
    assert all(r.solved for r in reference)
    shutil.rmtree(tmp_path / "meshes")  # the worker has only the pickled triangles
    with concurrent.futures.ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        results = ccplan.plan_many(dicts, executor=pool, chunk_size=1)
    assert_same_run(results, reference)
    assert all(r.collision_checker.name == "fcl" for r in results)


def test_dask_local_cluster_equals_the_serial_run(suite):
    import distributed  # the dask extra (pyproject.toml); missing, this test fails
    dicts, reference = suite
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None,
                                  silence_logs=40) as cluster, distributed.Client(cluster, timeout="30s") as client:
        client.wait_for_workers(2, timeout=30)
        direct = ccplan.plan_many(dicts, executor=client, chunk_size=2, timeout=120)
        through = ccplan.plan_many(dicts, executor=client.get_executor(), chunk_size=3, timeout=120)
        workers = client.run(lambda: 1)
    assert len(workers) == 2
    assert_same_run(direct, reference)
    assert_same_run(through, reference)
