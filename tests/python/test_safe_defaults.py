"""Safe by default (the same rules as tests/test_safe_defaults.cpp): with no checker named a
plan sees the whole scene; 'annulus' on 3-D obstacles is refused unless they are ignored on
purpose; results carry their robot and checker; robots and scenes cannot be mutated into an
invalid or stale state."""

import numpy as np
import pytest

import ccplan
from conftest import EXAMPLE1_GOAL, EXAMPLE1_START, EXAMPLE2_GOAL, REPO, SCALE, dense_configs, random_configs

INSULATORS = REPO / "scenes" / "gis550_insulators.json"


def free_pairs(checker, rng, n, min_clearance=2.0):
    pairs = []
    for _ in range(2000):
        if len(pairs) >= n:
            break
        q = random_configs(rng, 64)
        ok = q[checker.clearance_batch(q) > min_clearance]
        pairs += [(ok[i], ok[i + 1]) for i in range(0, len(ok) - 1, 2)]
    assert len(pairs) >= n, "no free configurations in this scene"
    return pairs[:n]


def test_default_plans_in_the_insulator_scene_are_clear_by_the_exact_model(rng):
    exact = ccplan.make_checker(INSULATORS, "fcl")
    for k, (a, b) in enumerate(free_pairs(exact, rng, 3 * SCALE)):
        r = ccplan.plan(a, b, scene=INSULATORS, seed=k, time_limit=10.0)
        assert r.checker != "annulus" and not r.obstacles_ignored
        assert r.metrics["checker"] == r.checker and r.metrics["obstacles_ignored"] is False
        if r.status == "timeout":
            continue
        assert r.status == "solved", r.message
        for i in range(1, len(r.path)):
            assert exact.is_valid_batch(dense_configs(r.path[i - 1], r.path[i], 1e-4)).all(), (k, i)


def random_obstacle_scene(rng, n):
    """The default cavity with n random boxes, spheres and cylinders in the annulus."""
    obstacles = []
    for i in range(n):
        while True:  # not over the base, where every configuration starts
            a, r = rng.uniform(0, 2 * np.pi), rng.uniform(95, 200)
            x, y = -150 + r * np.cos(a), r * np.sin(a)
            if np.hypot(x, y) >= 80:
                break
        z, size = rng.uniform(40, 300), rng.uniform(10, 35)
        pose = {"xyz": [x, y, z]}
        kind = ({"type": "box", "size": [size] * 3}, {"type": "sphere", "radius": size / 2},
                {"type": "cylinder", "radius": size / 2, "length": 2 * size})[i % 3]
        obstacles.append(dict(kind, pose=pose))
    return {"cavity": {"center": [-150, 0], "shell_radius": 250, "conductor_radius": 50, "danger_threshold": 10},
            "obstacles": obstacles}


def test_default_plans_in_random_obstacle_scenes_are_clear_by_the_exact_model(rng):
    for s in range(2):
        scene = random_obstacle_scene(rng, 6 + 3 * s)
        exact = ccplan.make_checker(scene, "fcl")
        for k, (a, b) in enumerate(free_pairs(exact, rng, 2 * SCALE)):
            r = ccplan.plan(a, b, scene=scene, seed=k, time_limit=10.0)
            assert r.checker != "annulus" and not r.obstacles_ignored
            if r.status == "timeout":
                continue
            assert r.status == "solved", r.message
            for i in range(1, len(r.path)):
                assert exact.is_valid_batch(dense_configs(r.path[i - 1], r.path[i], 1e-4)).all(), (s, k, i)


def test_annulus_on_obstacles_is_refused_unless_ignored_on_purpose():
    with pytest.raises(ValueError, match="cannot see"):
        ccplan.make_checker(INSULATORS, "annulus")
    assert ccplan.make_checker(INSULATORS, "annulus", ignore_obstacles=True).name == "annulus"
    assert ccplan.make_checker(INSULATORS).name != "annulus"
    assert ccplan.make_checker().name == "annulus"  # the empty chamber: the exact, fastest test
    r = ccplan.plan(EXAMPLE1_START, EXAMPLE2_GOAL, scene=INSULATORS, checker="annulus")
    assert r.status == "invalid_input" and "ignore" in r.message
    r = ccplan.plan(EXAMPLE1_START, EXAMPLE2_GOAL, scene=INSULATORS, checker="annulus", ignore_obstacles=True)
    assert r.status == "solved" and r.obstacles_ignored and r.checker == "annulus"
    assert "ignored" in r.message


def test_a_ready_checker_cannot_come_with_a_second_scene():
    checker = ccplan.make_checker()
    r = ccplan.plan(EXAMPLE1_START, EXAMPLE2_GOAL, scene=INSULATORS, checker=checker)
    assert r.status == "invalid_input" and "scene" in r.message
    assert ccplan.plan(EXAMPLE1_START, EXAMPLE2_GOAL, checker=checker).status == "solved"
    o = ccplan.PlanOptions()
    o.body_margin = 3.0
    assert ccplan.plan(EXAMPLE1_START, EXAMPLE2_GOAL, checker=checker, options=o).status == "invalid_input"
    r = ccplan.plan(EXAMPLE1_START, EXAMPLE2_GOAL, options=o)
    assert r.status == "solved" and r.collision_checker.body.margin == 3.0


def five_mm_robot():
    p = ccplan.Robot.prototype()
    return ccplan.Robot([ccplan.Segment(s.bending_length, s.rigid_length, list(s.hole_angles), 5.0,
                                        s.theta_min, s.theta_max) for s in p.segments])


def test_result_trajectory_uses_the_planned_robot_and_checker():
    rob = five_mm_robot()
    r = ccplan.plan(EXAMPLE1_START, EXAMPLE1_GOAL, robot=rob)
    assert r.status == "solved"
    assert r.robot.segments[0].cable_radius == 5.0
    assert r.collision_checker.robot.segments[0].cable_radius == 5.0
    t = r.trajectory()
    np.testing.assert_allclose(t.state(0.0)["cables"], ccplan.cable_changes(r.path[0], robot=rob), atol=1e-9)
    assert abs(t.state(0.0)["cables"] - ccplan.cable_changes(r.path[0])).max() > 1.0  # not the prototype's
    blended = r.trajectory(blend=True)  # certified by the plan's own checker
    assert blended.num_blended_pieces + blended.num_blend_fallbacks == len(blended.pieces)


def test_robots_and_scenes_are_immutable():
    p = ccplan.Robot.prototype()
    with pytest.raises(AttributeError):
        p.segments[0].bending_length = -5
    assert p.total_length == 304.0
    with pytest.raises(AttributeError):
        p.segments.append(ccplan.Segment(10.0))
    s = ccplan.Scene.default_scene()
    with pytest.raises(AttributeError):
        s.obstacles.append(None)
    with pytest.raises(AttributeError):
        s.cavity.shell_radius = 1.0
    with pytest.raises(AttributeError):
        s.source = "x"
    o = ccplan.Scene.from_file(str(INSULATORS)).obstacles[0]
    with pytest.raises(AttributeError):
        o.radius = 0.0
