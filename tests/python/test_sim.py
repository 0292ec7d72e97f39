"""ccplan.sim: the MuJoCo co-simulation against the PCC model it is driven by.

Truth here is independent of the simulator: IK1 (the PCC cable lengths) for the model's tendon
routing, FK2 for the settled tip, ccplan's own checkers for the body clearance of PCC shapes.
Tolerances (gravity off, default model: 12 units per segment, 5e4 N/m cable servos): tip
within 6 mm of FK2 and fitted q within 0.08 rad (phi weighted by sin theta). They are set by
the worst case of the joint space, both segments bent near their limits, where the cables'
stretch under the bending tension and the segments' coupling through the cables leave
segment 2 under-bent; the discretisation part falls as 1/N^2 (the tendon-routing test).
The measured errors are printed (pytest -s) and listed in docs/sim.md.
"""

import os

import numpy as np
import pytest

import ccplan
from conftest import EXAMPLE1_GOAL, EXAMPLE1_START, REPO, SCALE, random_configs

if not os.environ.get("DISPLAY"):
    os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering of the report's frames
try:
    import mujoco  # noqa: F401
except ImportError as e:  # the [sim] extra is optional; CI installs it
    print(f"test_sim.py skipped: mujoco is not importable ({e}); pip install '.[sim]'")
    pytest.skip(f"mujoco is not importable ({e}); pip install '.[sim]'", allow_module_level=True)

import ccplan.sim as sim  # noqa: E402

TIP_TOL_MM = 6.0
Q_TOL_RAD = 0.08


@pytest.fixture(scope="module")
def static_configs():
    return random_configs(np.random.default_rng(20260), 4 * SCALE)


@pytest.fixture(scope="module")
def example1_trajectory():
    # The paper's planner: its Example 1 path passes close to the conductor, where the simulated
    # sag reaches into the danger zone (what the contact test below needs).
    options = ccplan.PlanOptions()
    options.irrt = ccplan.IRRTOptions.paper()
    r = ccplan.plan(EXAMPLE1_START, EXAMPLE1_GOAL, seed=0, options=options)
    assert r.status == "solved"
    return r.trajectory()


@pytest.fixture(scope="module")
def example1_off(example1_trajectory):
    return sim.run(example1_trajectory, gravity=0.0)


@pytest.fixture(scope="module")
def example1_on(example1_trajectory):
    return sim.run(example1_trajectory)  # default gravity, 9.81 m/s^2 towards the conductor


def test_tendon_routing_reproduces_ik1_and_converges_with_disks(static_configs):
    """The model in the discrete PCC shape of q has tendon length changes equal to IK1 up to
    the discretisation (no physics involved: geometry only). Between two hole planes a cable is
    g - d sin(alpha) long instead of g - d alpha, so the error is about
    sum_i r theta_i^3 / (6 N^2) at most (N joints of theta_i / N each); the universal joints'
    residual twist adds a little of the same order, hence the 25 % allowance."""
    robot = ccplan.Robot.prototype()
    r = robot.segments[0].cable_radius
    errs = {}
    for n in (4, 12):
        m = sim.SimModel(params=sim.SimParams(disks=n))
        errs[n] = 0.0
        for q in static_configs:
            e = np.abs(_routed(m, q) - ccplan.cable_changes(q)).max()
            bound = r * np.sum(q[0::2] ** 3) / (6 * n * n)
            if n == 12:
                assert e <= 1.25 * bound + 1e-6, (q, e, bound)
            errs[n] = max(errs[n], e)
    print(f"tendon length vs IK1, max |diff|: N=4 {errs[4]:.4f} mm, N=12 {errs[12]:.4f} mm")
    assert errs[12] < errs[4] / 4.0  # ~ 1/N^2: 9x expected


def _routed(model, q):
    model.set_pcc(q)
    return model.cable_changes()


def test_straight_model_has_zero_cable_changes_and_pcc_tip():
    m = sim.SimModel()
    m.set_pcc(np.zeros(4))
    np.testing.assert_allclose(m.cable_changes(), 0.0, atol=1e-9)
    np.testing.assert_allclose(m.backbone()[-1], [0, 0, ccplan.Robot.prototype().total_length], atol=1e-9)


def test_static_gravity_off_matches_pcc_and_error_shrinks_with_disks(static_configs):
    tips, qerr = {}, {}
    for n in (4, 12):
        m = sim.SimModel(params=sim.SimParams(disks=n, gravity=0.0))
        rs = [sim.settle(q, model=m) for q in static_configs]
        tips[n] = np.array([r.tip_error for r in rs])
        qerr[n] = np.array([sim._q_error(r.q_fit, q)[0] for r, q in zip(rs, static_configs)])
        cable = max(np.abs(r.cable_lengths - r.cable_targets).max() for r in rs)
        print(f"N={n:2d}: tip error mean {tips[n].mean():.2f} max {tips[n].max():.2f} mm, q_fit error max "
              f"{qerr[n].max():.4f} rad, cable |sim - target| max {cable:.3f} mm")
    assert tips[12].max() <= TIP_TOL_MM
    assert qerr[12].max() <= Q_TOL_RAD
    assert tips[12].mean() < 0.6 * tips[4].mean()


def test_fit_configuration_inverts_pcc_frames(static_configs):
    robot = ccplan.Robot.prototype()
    for q in static_configs:
        f = ccplan.segment_frames(q, robot)
        fit = sim.fit_configuration([f[0][:3, :3], f[2][:3, :3]])
        assert sim._q_error(fit, q)[0] < 1e-9


def test_example1_gravity_off_follows_the_plan(example1_off, example1_trajectory):
    r = example1_off
    k = len(example1_trajectory.sample())
    assert r.t.shape == (k,) and r.tip.shape == (k, 3) and r.tip_planned.shape == (k, 3)
    assert r.q_fit.shape == (k, 4) and r.backbone.shape[0] == k and r.backbone.shape[2] == 3
    s = r.summary()
    print("Example 1, gravity off:", {k: round(v, 3) if isinstance(v, float) else v for k, v in s.items()})
    assert s["tip_error_max_mm"] <= TIP_TOL_MM
    assert s["q_fit_error_max_rad"] <= Q_TOL_RAD
    # FK2 of the planned q is what tip_planned is.
    np.testing.assert_allclose(r.tip_planned[5], ccplan.tool_pose(r.q[5])[:3, 3], atol=1e-9)
    # The planned body is free; the simulated one stays within the tip tolerance of it.
    assert r.clearance_planned.min() >= 0.0
    assert np.all(np.isfinite(r.clearance)) and r.clearance.min() >= r.clearance_planned.min() - TIP_TOL_MM


def test_example1_gravity_on_report(example1_on, example1_off, tmp_path):
    r = example1_on
    s = r.summary()
    print("Example 1, gravity on:", {k: round(v, 3) if isinstance(v, float) else v for k, v in s.items()})
    assert len(r.clearance) == len(r.t) and np.all(np.isfinite(r.clearance))
    assert np.all(np.isfinite(r.tip_error)) and np.all(np.isfinite(r.body_deviation))
    assert s["gravity_m_s2"] == pytest.approx(9.81)
    # Gravity pulls the arm off the plan: more error than without it, towards -x (its direction).
    assert s["tip_error_max_mm"] > example1_off.summary()["tip_error_max_mm"]
    assert np.mean(r.tip[:, 0] - r.tip_planned[:, 0]) < np.mean(example1_off.tip[:, 0] - example1_off.tip_planned[:, 0])
    # Clearance is 1-Lipschitz in the sphere centres: the simulated body's cannot differ from the
    # planned body's by more than the largest centre displacement.
    assert np.all(np.abs(r.clearance - r.clearance_planned) <= r.body_deviation + 1e-6)
    from ccplan import sim_report

    files = sim_report.write_report(r, tmp_path, frames=2)
    assert len(files) == 6
    for f in files:
        data = f.read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000, f.name


def test_analytic_drive_matches_the_table(example1_trajectory, example1_off):
    a = sim.run(example1_trajectory, gravity=0.0, drive="analytic")
    d = np.abs(a.tip - example1_off.tip).max()
    print(f"analytic vs 50 ms table drive: tip differs by at most {d:.3f} mm")
    assert d < 0.5  # the quintics are smooth: linear ramps between 50 ms samples barely differ
    assert example1_off.contacts.max() == 0  # geometry only by default


def test_physical_contacts_keep_the_body_out_of_the_conductor(example1_trajectory, example1_on):
    """With contacts on, the sagging arm (which enters the conductor's danger zone) touches the
    conductor and stops there: its spheres' centres stay a tube radius from the surface, so
    their clearance is at least -(d_thr + rho - body radius), up to MuJoCo's soft contact."""
    r = sim.run(example1_trajectory, params=sim.SimParams(contacts=True))
    floor = -(r.danger_threshold + ccplan.make_checker().body.sphere_radius - 10.0)
    print(f"contacts on: {np.count_nonzero(r.contacts)} samples in contact, min clearance {r.clearance.min():.2f} mm "
          f"(free {example1_on.clearance.min():.2f} mm), contact floor {floor:.2f} mm")
    assert example1_on.clearance.min() < floor  # without contacts it goes deeper
    assert np.count_nonzero(r.contacts) > 0
    assert r.clearance.min() >= floor - 1.0


def test_run_in_a_scene_with_meshes():
    scene = ccplan.Scene.from_file(str(REPO / "scenes" / "gis550_insulators.json"))
    traj = ccplan.trajectory(np.array([[0.3, 1.0, 0.2, 2.0], [0.6, 1.5, 0.5, 2.5]]))
    r = sim.run(traj, scene=scene, params=sim.SimParams(disks=4, settle_time=0.1))
    assert r.checker_name == "fcl" and np.all(np.isfinite(r.clearance))
    # The simulated body's clearance is within its deviation (plus the FCL shell polygon's
    # error) of the planned body's.
    assert np.all(np.abs(r.clearance - r.clearance_planned) <= r.body_deviation + 0.08)


def test_body_clearance_is_ccplans_checker_on_pcc_bodies():
    """On PCC bodies (BodyModel centres of random q) the clearance of arbitrary sphere sets is
    the annulus checker's exactly and the FCL checker's within its shell polygon error."""
    rng = np.random.default_rng(7)
    qs = random_configs(rng, 40 * SCALE)
    annulus = ccplan.make_checker()
    body = annulus.body
    for q in qs:
        assert sim.body_clearance(body.centres(q), None, body.sphere_radius) == pytest.approx(
            annulus.clearance(q), abs=1e-9)
    scene = ccplan.Scene.from_file(str(REPO / "scenes" / "gis550_insulators.json"))
    fcl = ccplan.make_checker(scene, name="fcl")
    model = sim.SimModel(scene=scene, params=sim.SimParams(disks=2))
    compared = 0
    for q in random_configs(rng, 120 * SCALE):
        ref = fcl.clearance(q)
        if ref < -5.0:  # deep inside: FCL's shell depth is bounded by its boxes (documented)
            continue
        mine = model.clearance_of(fcl.body.centres(q), fcl.body.sphere_radius)
        assert ref - 1e-6 <= mine <= ref + fcl.representation_error + 1e-6, (q, mine, ref)
        compared += 1
    assert compared >= 20


def test_scene_geometry_in_the_model():
    scene = ccplan.Scene.from_file(str(REPO / "scenes" / "gis550_insulators.json"))
    m = sim.SimModel(scene=scene, params=sim.SimParams(disks=3))
    names = [m.model.geom(i).name for i in range(m.model.ngeom)]
    assert "conductor" in names and sum(n.startswith("shell") for n in names) == 64
    assert all(f"obstacle{i}" in names for i in range(len(scene.obstacles)))
    assert m.model.nmesh == 2
    # Geometry only by default: nothing collides.
    assert not np.any(m.model.geom_contype[:, None] & m.model.geom_conaffinity[None, :])
    mc = sim.SimModel(scene=scene, params=sim.SimParams(disks=3, contacts=True))
    tube = mc.model.geom("tube0_0").id
    assert mc.model.geom_contype[tube] & mc.model.geom_conaffinity[mc.model.geom("conductor").id]


def test_four_cable_segments_give_a_valid_model():
    quarter = [0.0, np.pi / 2, np.pi, 3 * np.pi / 2]
    robot = ccplan.Robot([ccplan.Segment(173, 18, hole_angles=quarter),
                          ccplan.Segment(101, 12, hole_angles=[a + np.pi / 4 for a in quarter])])
    assert robot.num_cables == 8
    m = sim.SimModel(robot, params=sim.SimParams(gravity=0.0))
    assert m.model.ntendon == 8 and m.model.nu == 8
    q = np.array([1.0, 0.7, 0.8, 4.0])
    assert np.abs(_routed(m, q) - ccplan.cable_changes(q, robot)).max() < 0.06
    r = sim.settle(q, model=m)
    print(f"4 cables per segment: tip error {r.tip_error:.2f} mm, q_fit {np.round(r.q_fit, 4)}")
    assert r.tip_error <= TIP_TOL_MM and sim._q_error(r.q_fit, q)[0] <= Q_TOL_RAD


def test_deterministic():
    q = np.array([1.2, 0.4, 0.9, 5.0])
    a, b = sim.settle(q, params=sim.SimParams(disks=6)), sim.settle(q, params=sim.SimParams(disks=6))
    np.testing.assert_array_equal(a.backbone, b.backbone)
    np.testing.assert_array_equal(a.cable_tensions, b.cable_tensions)
    traj = ccplan.trajectory(np.array([[0.3, 1.0, 0.2, 2.0], [0.6, 1.5, 0.5, 2.5]]))
    p = sim.SimParams(disks=6, settle_time=0.1)
    r1, r2 = sim.run(traj, params=p), sim.run(traj, params=p)
    np.testing.assert_array_equal(r1.tip, r2.tip)
    np.testing.assert_array_equal(r1.clearance, r2.clearance)
    # The cable table the trajectory samples drives the model the same way.
    r3 = sim.run(traj.sample(), params=p)
    np.testing.assert_array_equal(r1.tip, r3.tip)


def test_margin_sweep_covers_the_worst_deviation():
    s = sim.margin_sweep(count=3 * SCALE, seed=1, params=sim.SimParams(disks=8))
    print(f"margin sweep (gravity on, {len(s.q)} configs): worst body deviation {s.worst_deviation:.2f} mm, "
          f"tip error max {s.tip_error.max():.2f} mm -> body_margin {s.recommended_margin} mm")
    assert s.worst_deviation == s.body_deviation.max() > 0
    assert s.worst_deviation <= s.recommended_margin < s.worst_deviation + 0.5 + 1e-12


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="disks"):
        sim.SimModel(params=sim.SimParams(disks=1))
    with pytest.raises(ValueError, match="gravity_direction"):
        sim.SimModel(params=sim.SimParams(gravity_direction=(0, 0, 0)))
    with pytest.raises(ValueError, match="timestep"):
        sim.SimModel(params=sim.SimParams(timestep=float("nan")))
    with pytest.raises(ValueError):
        sim.settle([float("nan"), 0, 0, 0], params=sim.SimParams(disks=2))
    with pytest.raises(ValueError, match="table"):
        sim.run(np.zeros((3, 4)), params=sim.SimParams(disks=2))
    with pytest.raises(ValueError, match="drive"):
        sim.run(ccplan.trajectory(np.array([[0.3, 1.0, 0.2, 2.0], [0.6, 1.5, 0.5, 2.5]])), drive="bogus",
                params=sim.SimParams(disks=2))
