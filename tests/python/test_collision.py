"""Scenes, body model and checkers through Python: the scenarios of tests/test_collision*.cpp
and tests/test_motion.cpp that the bindings expose."""

import json
import pathlib

import numpy as np
import pytest

import ccplan
from conftest import EXAMPLE1_GOAL, EXAMPLE1_START, EXAMPLE2_GOAL, REPO, SCALE, dense_configs, random_configs

DEFAULT_DICT = {"cavity": {"center": [-150, 0], "shell_radius": 250, "conductor_radius": 50,
                           "danger_threshold": 10}}


def same_cavity(a, b):
    return (np.allclose(a.center, b.center) and a.shell_radius == b.shell_radius and
            a.conductor_radius == b.conductor_radius and a.danger_threshold == b.danger_threshold)


def test_default_scene_is_method_md():
    s = ccplan.Scene.default_scene()
    assert s.source == "default" and s.obstacles == ()
    c = s.cavity
    np.testing.assert_allclose(c.center, [-150, 0])
    assert (c.shell_radius, c.conductor_radius, c.danger_threshold) == (250, 50, 10)
    assert same_cavity(ccplan.default_scene().cavity, ccplan.Cavity())


def test_scene_from_dict_json_and_file(tmp_path):
    for s in (ccplan.Scene.from_dict(DEFAULT_DICT), ccplan.Scene.from_json(json.dumps(DEFAULT_DICT)),
              ccplan.to_scene(DEFAULT_DICT)):
        assert same_cavity(s.cavity, ccplan.Scene.default_scene().cavity)
    f = tmp_path / "scene.json"
    f.write_text(json.dumps(DEFAULT_DICT))
    for s in (ccplan.Scene.from_file(str(f)), ccplan.load_scene(str(f)), ccplan.to_scene(f)):
        assert same_cavity(s.cavity, ccplan.Scene.default_scene().cavity)
    # numpy values are fine in a dict.
    d = {"cavity": dict(DEFAULT_DICT["cavity"], center=np.array([-150.0, 0.0]), shell_radius=np.float64(250))}
    assert same_cavity(ccplan.Scene.from_dict(d).cavity, ccplan.Scene.default_scene().cavity)


def test_scene_with_obstacles_from_dict():
    d = dict(DEFAULT_DICT, obstacles=[
        {"type": "box", "size": [40, 40, 20], "pose": {"xyz": [-150, 150, 100], "rpy": [0, 0, 0]}},
        {"type": "sphere", "radius": 15, "pose": {"xyz": [0, 0, 350]}},
    ])
    s = ccplan.Scene.from_dict(d)
    assert [o.type for o in s.obstacles] == ["box", "sphere"]
    np.testing.assert_allclose(s.obstacles[0].size, [40, 40, 20])
    np.testing.assert_allclose(s.obstacles[0].pose[:3, 3], [-150, 150, 100])
    assert s.obstacles[1].radius == 15


def test_shipped_scenes_load():
    files = sorted((REPO / "scenes").glob("*.json"))
    if not files:
        pytest.skip("no scenes/*.json yet")
    for f in files:
        assert ccplan.load_scene(str(f)).source


def test_bad_scenes_raise_scene_error_naming_the_json_path(tmp_path):
    with pytest.raises(ccplan.SceneError, match="radius"):
        ccplan.Scene.from_dict({"obstacles": [{"type": "sphere", "radius": -1}]})
    with pytest.raises(ValueError, match=r"obstacles\[0\]"):  # SceneError is a ValueError
        ccplan.Scene.from_dict({"obstacles": [{"type": "teapot"}]})
    with pytest.raises(ValueError):
        ccplan.Scene.from_dict({"cavity": dict(DEFAULT_DICT["cavity"], shell_radius=40)})
    with pytest.raises(ValueError):
        ccplan.Scene.from_dict({"cavity": dict(DEFAULT_DICT["cavity"], shell_radius=np.nan)})
    with pytest.raises(ValueError):
        ccplan.Scene.from_json("{not json")
    with pytest.raises(ValueError):
        ccplan.load_scene(str(tmp_path / "missing.json"))
    with pytest.raises(TypeError):
        ccplan.to_scene(42)
    with pytest.raises(ValueError, match="shell_radius"):
        ccplan.Cavity(shell_radius=-1).validate()


def test_body_model():
    body = ccplan.BodyModel()
    assert body.sphere_radius >= np.hypot(10.0, body.spacing / 2)
    kappa = (2 * np.pi / 3) / 101.0  # the tightest bend: segment 2 at its limit (collision/body_model.hpp)
    expected = np.sqrt(10.0 ** 2 + (1 + 10.0 * kappa) * (body.spacing / 2) ** 2)
    assert body.sphere_radius == pytest.approx(expected) and body.spacing <= 10.0
    c = body.centres(EXAMPLE1_START)
    assert c.shape == (body.num_spheres, 3)
    np.testing.assert_allclose(c[-1], ccplan.tool_pose(EXAMPLE1_START)[:3, 3], atol=1e-9)
    assert ccplan.BodyModel(spacing=5.0, margin=1.0).sphere_radius > body.sphere_radius


def test_examples_valid_and_straight_motion(checker):
    assert checker.name == "annulus" and checker.representation_error == 0.0
    assert checker.is_valid(EXAMPLE1_START) and checker.is_valid(EXAMPLE1_GOAL)
    assert checker.clearance(EXAMPLE1_START) > 0
    # Example 1's straight motion passes through the conductor; Example 2's is free.
    assert not checker.check_motion(EXAMPLE1_START, EXAMPLE1_GOAL).valid
    assert not checker.is_valid_batch(dense_configs(EXAMPLE1_START, EXAMPLE1_GOAL, 1e-3)).all()
    m = checker.check_motion(EXAMPLE1_START, EXAMPLE2_GOAL)
    assert m.valid and m.last_valid_fraction == 1.0 and m.evaluations > 0
    assert checker.is_valid_batch(dense_configs(EXAMPLE1_START, EXAMPLE2_GOAL)).all()


def test_in_conductor_and_closest(checker):
    q = [2.0, np.pi, 0.0, 0.0]
    assert not checker.is_valid(q)
    c = checker.closest(q)
    assert c.clearance < 0 and c.obstacle == "conductor" and c.sphere >= 0
    assert c.clearance == pytest.approx(checker.clearance(q))
    assert checker.clearance([np.nan, 0, 0, 0]) == -np.inf
    assert not checker.is_valid([np.nan, 0, 0, 0])


def test_batch_equals_single(checker, rng):
    qs = random_configs(rng, 500 * SCALE)
    valid = checker.is_valid_batch(qs)
    clear = checker.clearance_batch(qs)
    assert valid.dtype == bool and valid.shape == (len(qs),) and clear.shape == (len(qs),)
    assert 0 < valid.sum() < len(qs)
    # The annulus test takes several rows per pass: the single calls' values to rounding.
    for q, v, c in zip(qs, valid, clear):
        one = checker.clearance(q)
        assert c == pytest.approx(one, abs=1e-9)
        if abs(one) > 1e-9:
            assert v == checker.is_valid(q)
    np.testing.assert_array_equal(valid[np.abs(clear) > 1e-9], (clear >= 0)[np.abs(clear) > 1e-9])
    # On two threads (the batch is split from 512 rows) the same values.
    big = random_configs(rng, 1200)
    np.testing.assert_array_equal(checker.clearance_batch(big, threads=2), checker.clearance_batch(big, threads=1))
    # Any float array (Fortran order, float32, a list) is accepted.
    np.testing.assert_array_equal(checker.is_valid_batch(np.asfortranarray(qs)), valid)
    np.testing.assert_array_equal(checker.is_valid_batch(qs[:3].tolist()), valid[:3])
    assert checker.is_valid_batch(np.zeros((0, 4))).shape == (0,)
    with pytest.raises(ValueError, match=r"\(N, 4\)"):
        checker.is_valid_batch(np.zeros((5, 3)))


def test_annulus_radii_and_custom_checkers():
    a = ccplan.AnnulusChecker(ccplan.BodyModel(), ccplan.Cavity())
    rho = a.body.sphere_radius
    assert a.min_radius == pytest.approx(50 + 10 + rho)
    assert a.max_radius == pytest.approx(250 - 10 - rho)
    wide = ccplan.make_checker({"cavity": dict(DEFAULT_DICT["cavity"], shell_radius=400)})
    assert wide.clearance(EXAMPLE1_START) >= ccplan.make_checker().clearance(EXAMPLE1_START)
    with pytest.raises(ValueError, match="lidar"):
        ccplan.make_checker(name="lidar")
    with pytest.raises(ValueError, match="cavity"):
        ccplan.make_checker(ccplan.Scene(), "annulus")


def test_fcl_checker_when_available(checker, rng):
    try:
        fcl = ccplan.make_checker(name="fcl")
    except ValueError as e:
        pytest.skip(f"fcl checker not available yet: {e}")
    qs = random_configs(rng, 300 * SCALE)
    ca, cf = checker.clearance_batch(qs), fcl.clearance_batch(qs)
    sure = np.abs(ca) > fcl.representation_error + 1e-6
    np.testing.assert_array_equal((ca >= 0)[sure], (cf >= 0)[sure])
    box = ccplan.make_checker(
        dict(DEFAULT_DICT, obstacles=[{"type": "box", "size": [60, 60, 60],
                                       "pose": {"xyz": list(ccplan.tool_pose(EXAMPLE1_START)[:3, 3])}}]),
        name="fcl")
    assert checker.is_valid(EXAMPLE1_START) and not box.is_valid(EXAMPLE1_START)


def test_motion_helpers():
    a, b = np.array([0.1, 6.2, 0.3, 0.1]), np.array([0.3, 0.2, 0.5, 6.0])
    mid = ccplan.interpolate_motion(a, b, 0.5)
    np.testing.assert_allclose(mid, [0.2, (6.2 + (0.2 + 2 * np.pi - 6.2) / 2) % (2 * np.pi), 0.4,
                                     (0.1 - (0.1 + 2 * np.pi - 6.0) / 2) % (2 * np.pi)])
    d = motion = np.hypot(0.2, 0.2 + 2 * np.pi - 6.2) ** 2 + np.hypot(0.2, 0.1 + 2 * np.pi - 6.0) ** 2
    assert ccplan.config_distance(a, b) == pytest.approx(np.sqrt(d))
    del motion
