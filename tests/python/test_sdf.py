"""The distance-field checker through Python: by name everywhere checkers are named, its
clearances against the exact fcl checker, the threaded batches, and its cache."""

import numpy as np
import pytest

import ccplan
from conftest import EXAMPLE1_GOAL, EXAMPLE1_START, REPO, SCALE, random_configs

INSULATORS = str(REPO / "scenes" / "gis550_insulators.json")


@pytest.fixture(autouse=True)
def cache_dir(tmp_path, monkeypatch):
    monkeypatch.setenv("CCPLAN_CACHE_DIR", str(tmp_path / "cache"))
    # The planners ccplan.plan kept from earlier tests hold their checkers, and so their grids
    # (then shared in memory, without a file): these tests see where a grid comes from.
    ccplan.clear_plan_cache()
    return tmp_path / "cache"


def test_sdf_by_name_is_the_default_for_3d_scenes(cache_dir):
    c = ccplan.make_checker(INSULATORS, "sdf")
    assert isinstance(c, ccplan.SdfChecker) and c.name == "sdf"
    assert c.grid_source in ("built", "disk", "memory")
    assert c.grid_file.startswith(str(cache_dir))
    assert c.grid_bytes == 4 * np.prod(c.grid_shape)
    assert c.options.cell == 3.0 and 1.0 <= c.lipschitz < np.sqrt(3.0)
    assert ccplan.make_checker(INSULATORS, "sdf:6").options.cell == 6.0
    with pytest.raises(ValueError, match="sdf:CELL"):
        ccplan.make_checker(INSULATORS, "sdf:abc")


def test_sdf_never_above_fcl_and_batches_match(rng):
    sdf = ccplan.make_checker(INSULATORS, "sdf")
    fcl = ccplan.make_checker(INSULATORS, "fcl")
    qs = random_configs(rng, 3000 * SCALE)
    cs, cf = sdf.clearance_batch(qs), fcl.clearance_batch(qs)
    assert np.all(cs <= cf + fcl.representation_error + 1e-9)
    assert np.array_equal(cs, sdf.clearance_batch(qs, threads=1))
    assert np.array_equal(cs, np.array([sdf.clearance(q) for q in qs]))
    valid = sdf.is_valid_batch(qs)
    assert np.array_equal(valid, cs >= 0.0)
    sure = np.abs(cf) > fcl.representation_error + 1e-6
    assert np.array_equal(valid[sure], fcl.is_valid_batch(qs)[sure])


def test_plan_with_sdf_by_name_is_safe_by_fcl():
    r = ccplan.plan(EXAMPLE1_START, EXAMPLE1_GOAL, scene=INSULATORS, checker="sdf", seed=3)
    assert r.solved
    fcl = ccplan.make_checker(INSULATORS, "fcl")
    assert fcl.is_valid_batch(np.asarray(r.path)).all()


def test_sdf_checker_constructor_and_cache(tmp_path):
    scene = ccplan.to_scene(INSULATORS)
    body = ccplan.BodyModel(ccplan.Robot.prototype())
    a = ccplan.SdfChecker(body, scene, cell=8.0, cache_dir=str(tmp_path / "c"))
    assert a.grid_source == "built"
    del a
    b = ccplan.SdfChecker(body, scene, cell=8.0, cache_dir=str(tmp_path / "c"))
    assert b.grid_source == "disk"
    with pytest.raises(ValueError):
        ccplan.SdfChecker(body, scene, cell=0.0)
