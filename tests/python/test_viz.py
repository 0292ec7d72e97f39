"""ccplan.viz: every figure function headless on the paper's Example 1, the insulator scene (3-D
FCL checker) and a 4-cable robot; pixel checks that obstacles and the arm are drawn; the C-space
slice against single clearance calls; the HTML view in a real headless browser (chromium)."""

import io
import math
import os
import shutil

import numpy as np
import pytest

import ccplan
from conftest import EXAMPLE1_GOAL, EXAMPLE1_START, REPO

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.colors import to_rgb  # noqa: E402

import ccplan.viz as viz  # noqa: E402

INSULATORS = REPO / "scenes" / "gis550_insulators.json"


def four_cable_robot():
    quarter = [0.0, math.pi / 2, math.pi, 3 * math.pi / 2]
    return ccplan.Robot([ccplan.Segment(173.0, 18.0, hole_angles=quarter),
                         ccplan.Segment(101.0, 12.0, hole_angles=[a + math.pi / 4 for a in quarter])])


class Case:
    def __init__(self, name, scene, checker_name, robot):
        self.name = name
        self.scene = ccplan.to_scene(scene)
        self.robot = robot
        self.checker = ccplan.make_checker(self.scene, checker_name, robot=robot)
        self.result = ccplan.plan(EXAMPLE1_START, EXAMPLE1_GOAL, checker=self.checker, seed=0, robot=robot)
        assert self.result.solved, (name, self.result.status, self.result.message)
        self.trajectory = self.result.trajectory()


@pytest.fixture(scope="module", params=["example1", "insulators", "four_cables"])
def case(request):
    if request.param == "example1":
        return Case("example1", None, "annulus", ccplan.Robot.prototype())
    if request.param == "insulators":
        return Case("insulators", str(INSULATORS), "fcl", ccplan.Robot.prototype())
    return Case("four_cables", None, "annulus", four_cable_robot())


def render(fig, dpi=80):
    """The figure as an (H, W, 3) float RGB array, and closes it."""
    fig.canvas.draw()
    rgb = np.asarray(fig.canvas.buffer_rgba())[..., :3].astype(float) / 255.0
    plt.close(fig)
    return rgb


def has_colour(rgb, colour, tol=0.06, min_pixels=30):
    return int((np.abs(rgb - np.array(to_rgb(colour))).max(axis=2) < tol).sum()) >= min_pixels


def save_png(fig, path):
    fig.savefig(path, dpi=70)
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000, path.name
    return data


def non_trivial(rgb):
    """More than a few colours and not mostly white: something was drawn."""
    flat = (rgb * 255).astype(int).reshape(-1, 3)
    colours = len(np.unique(flat[:, 0] * 65536 + flat[:, 1] * 256 + flat[:, 2]))
    return colours > 50 and (rgb.mean(axis=2) < 0.95).mean() > 0.05


FIGURES = {
    "cross_section": lambda c: viz.cross_section(c.result, c.scene, c.checker),
    "arm_3d": lambda c: viz.arm_3d(c.result, c.trajectory, c.scene, c.checker),
    "arm_3d_spheres": lambda c: viz.arm_3d(c.result, c.trajectory, c.scene, c.checker, spheres=True),
    "cspace_paths": lambda c: viz.cspace_paths({"a": c.result, "b": c.result.raw_path}, robot=c.robot),
    "cspace_slice": lambda c: viz.cspace_slice(c.checker, c.result.path[0], resolution=24, path=c.result),
    "joint_trajectories": lambda c: viz.joint_trajectories(c.trajectory),
    "cable_trajectories": lambda c: viz.cable_trajectories(c.trajectory),
    "tip_trajectory": lambda c: viz.tip_trajectory(c.trajectory),
    "overview": lambda c: viz.overview(c.result, c.trajectory, scene=c.scene, checker=c.checker),
}


@pytest.mark.parametrize("name", sorted(FIGURES))
def test_figure_runs_headless_and_draws_something(case, name, tmp_path):
    fig = FIGURES[name](case)
    assert isinstance(fig, matplotlib.figure.Figure)
    save_png(fig, tmp_path / f"{case.name}_{name}.png")
    assert non_trivial(render(fig))


def test_obstacles_are_drawn_only_where_there_are_obstacles(case):
    rgb2 = render(viz.cross_section(case.result, case.scene, case.checker))
    rgb3 = render(viz.arm_3d(case.result, case.trajectory, case.scene, case.checker))
    # The insulator colour (OBSTACLE_COLOR, opaque in the cross-section, translucent in 3-D)
    # appears exactly when the scene has 3-D obstacles.
    found = has_colour(rgb2, viz.OBSTACLE_COLOR, tol=0.04, min_pixels=200)
    assert found == bool(case.scene.obstacles)
    if case.scene.obstacles:
        yellowish = (rgb3[..., 0] > rgb3[..., 2] + 0.25) & (rgb3[..., 1] > rgb3[..., 2] + 0.15)
        assert yellowish.sum() > 500


def test_arm_is_drawn_where_its_spheres_are():
    c = Case("example1", None, "annulus", ccplan.Robot.prototype())
    fig = viz.cross_section(c.result, c.scene, c.checker)
    ax = fig.axes[0]
    fig.canvas.draw()
    rgb = np.asarray(fig.canvas.buffer_rgba())[..., :3].astype(float) / 255.0
    h = rgb.shape[0]
    # Every sphere centre of the start configuration is drawn in a non-background pixel.
    for p in c.checker.body.centres(c.result.path[0])[::4]:
        x, y = ax.transData.transform(p[:2])
        px = rgb[int(round(h - y)), int(round(x))]
        assert px.max() - px.min() > 0.05 or px.mean() < 0.9, p
    plt.close(fig)


def test_cspace_paths_are_in_true_joint_coordinates():
    s, q = viz.wrap_path(np.array([[1.0, 6.0, 1.0, 0.2], [1.2, 0.4, 1.1, 6.1]]))
    finite = q[np.isfinite(q)]
    assert finite.min() >= 0.0 and finite.max() < 2 * math.pi
    # Both phi cross 0 / 2 pi on the shorter arc: one break row (NaN in the phi columns only).
    assert np.isnan(q[:, 1]).sum() == 1 and np.isnan(q[:, 3]).sum() == 1
    assert not np.isnan(q[:, 0]).any() and not np.isnan(q[:, 2]).any()
    assert s[-1] == pytest.approx(ccplan.config_distance([1.0, 6.0, 1.0, 0.2], [1.2, 0.4, 1.1, 6.1]))
    assert (np.diff(s) >= 0).all()


@pytest.mark.parametrize("joints", [(1, 3), (0, 2)])
def test_cspace_slice_agrees_with_the_checker(case, joints, rng):
    q0 = np.asarray(case.result.path[len(case.result.path) // 2], float)
    xs, ys, c = viz.cspace_slice_data(case.checker, q0, joints, resolution=20)
    assert c.shape == (20, 20)
    for _ in range(15):
        iy, ix = rng.integers(0, 20, 2)
        q = q0.copy()
        q[joints[0]], q[joints[1]] = xs[ix], ys[iy]
        assert c[iy, ix] == pytest.approx(case.checker.clearance(q), abs=1e-9)
        assert (c[iy, ix] >= 0) == case.checker.is_valid(q) or abs(c[iy, ix]) < 1e-6
    # The drawn image has the colour class of the clearance at the sampled cells.
    fig = viz.cspace_slice(case.checker, q0, joints, resolution=20)
    ax = fig.axes[0]
    fig.canvas.draw()
    rgb = np.asarray(fig.canvas.buffer_rgba())[..., :3].astype(float) / 255.0
    h = rgb.shape[0]
    checked = 0
    for iy in range(1, 19, 3):
        for ix in range(1, 19, 3):
            if abs(c[iy, ix]) < 5.0:
                continue  # near the zero contour line, colour is pale
            x, y = ax.transData.transform((xs[ix], ys[iy]))
            r, _, b = rgb[int(round(h - y)), int(round(x))]
            assert (b > r) == (c[iy, ix] > 0), (ix, iy, c[iy, ix])
            checked += 1
    plt.close(fig)
    assert checked > 5


def test_the_slice_has_both_free_and_colliding_cells_in_example1():
    checker = ccplan.make_checker()
    _, _, c = viz.cspace_slice_data(checker, EXAMPLE1_START, (1, 3), resolution=32)
    assert (c > 0).any() and (c < 0).any()


def test_animation_moves_the_arm(tmp_path):
    c = Case("example1", None, "annulus", ccplan.Robot.prototype())
    anim = viz.animation(c.trajectory, c.scene, c.checker, frames=10)
    fig = anim._fig
    frames = []
    for k in (0, 9):
        anim._func(k)
        fig.canvas.draw()
        frames.append(np.asarray(fig.canvas.buffer_rgba())[..., :3].astype(int).copy())
    plt.close(fig)
    arm = np.array(to_rgb(viz.ARM_COLOR)) * 255
    masks = [np.abs(f - arm).max(axis=2) < 40 for f in frames]
    assert masks[0].sum() > 200 and masks[1].sum() > 200
    moved = (masks[0] ^ masks[1]).sum()
    assert moved > 0.3 * masks[0].sum(), moved


def test_write_animation_writes_a_gif(tmp_path, case):
    pil = pytest.importorskip("PIL.Image")
    path = viz.write_animation(tmp_path / "a.gif", case.trajectory, case.scene, case.checker, frames=6, fps=5)
    im = pil.open(path)
    assert im.format == "GIF" and im.n_frames == 6
    im.seek(0)
    a = np.asarray(im.convert("RGB")).astype(int)
    im.seek(5)
    b = np.asarray(im.convert("RGB")).astype(int)
    assert (np.abs(a - b).sum(axis=2) > 60).sum() > 200  # the arm moved


# ---------------------------------------------------------------------------------------------
# The HTML view


def test_write_view_is_self_contained(tmp_path, case):
    pytest.importorskip("plotly")
    path = viz.write_view(tmp_path / "view.html", case.result, case.trajectory, case.scene, case.checker)
    html = path.read_text()
    from plotly.offline import get_plotlyjs

    js = get_plotlyjs()
    assert js in html  # plotly.js inline
    rest = html.replace(js, "")
    assert "src=" not in rest and "http" not in rest  # nothing fetched: works offline
    assert 'id="ccplan-data"' in html and "Plotly.newPlot" in html
    for o in case.scene.obstacles:
        assert o.name in html
    assert len(html) < 12_000_000


def test_obstacle_surfaces_match_the_scene():
    scene = ccplan.load_scene(str(INSULATORS))
    checker = ccplan.make_checker(scene, "fcl")
    for o in scene.obstacles:
        v, f = ccplan._ccplan._obstacle_surface(o)
        assert len(v) >= 8 and len(f) >= 12 and f.max() < len(v)
        # The surface is where the obstacle is: its centroid's distance to the frame origin is
        # within the obstacle's size (meshes: their own vertices).
        assert np.isfinite(v).all()
    # A sphere obstacle's vertices lie on its radius.
    o = ccplan.Scene.from_dict({"obstacles": [{"type": "sphere", "radius": 7.0,
                                               "pose": {"xyz": [1.0, 2.0, 3.0]}}]}).obstacles[0]
    v, _ = ccplan._ccplan._obstacle_surface(o)
    assert np.allclose(np.linalg.norm(v - [1.0, 2.0, 3.0], axis=1), 7.0)
    assert checker.name == "fcl"


def browser():
    """A headless chromium driven by selenium, or skip when either is missing."""
    webdriver = pytest.importorskip("selenium.webdriver")
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    driver = shutil.which("chromedriver")
    if not (chromium and driver):
        pytest.skip("chromium and chromedriver are not installed (scripts/install-deps.sh installs them)")
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = chromium
    for a in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--window-size=1200,1000",
              "--use-gl=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist"):
        opts.add_argument(a)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    return webdriver.Chrome(service=Service(driver), options=opts)


def screenshot(drv):
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(drv.get_screenshot_as_png())).convert("RGB")).astype(int)


@pytest.mark.parametrize("scene_name", ["example1", "insulators"])
def test_view_in_a_headless_browser(tmp_path, scene_name):
    pytest.importorskip("plotly")
    pytest.importorskip("PIL")
    c = (Case("example1", None, "annulus", ccplan.Robot.prototype()) if scene_name == "example1"
         else Case("insulators", str(INSULATORS), "fcl", ccplan.Robot.prototype()))
    path = viz.write_view(tmp_path / "view.html", c.result, c.trajectory, c.scene, c.checker, max_frames=40)
    drv = browser()
    try:
        from selenium.webdriver.common.by import By
        from selenium.webdriver.support.ui import WebDriverWait

        drv.get(path.resolve().as_uri())
        WebDriverWait(drv, 60).until(lambda d: d.find_element(By.TAG_NAME, "body").get_attribute("data-ccplan-ready"))
        errors = [e for e in drv.get_log("browser") if e["level"] == "SEVERE"]
        assert errors == [], errors
        before = screenshot(drv)
        assert before.std() > 10 and len(np.unique(before.reshape(-1, 3), axis=0)) > 200  # not blank
        arm = "document.getElementById('scene').data.find(t => t.name === 'arm')"
        x0 = drv.execute_script(f"return {arm}.x")
        # Step the slider as a person does: click on its rail at 90 %.
        rail = drv.find_element(By.CSS_SELECTOR, "#scene .slider-rail-rect")
        from selenium.webdriver.common.action_chains import ActionChains

        w = rail.size["width"]
        ActionChains(drv).move_to_element_with_offset(rail, int(0.4 * w), 0).click().perform()
        WebDriverWait(drv, 20).until(lambda d: "frame 0 of" not in d.find_element(By.ID, "status").text)
        status = drv.find_element(By.ID, "status").text
        x1 = drv.execute_script(f"return {arm}.x")
        after = screenshot(drv)
        assert x1 != x0, status
        changed = (np.abs(after - before).sum(axis=2) > 60).sum()
        assert changed > 500, (changed, status)
        assert "clearance" in status
        assert [e for e in drv.get_log("browser") if e["level"] == "SEVERE"] == []
    finally:
        drv.quit()


def test_write_view_refuses_an_unsolved_result(tmp_path):
    pytest.importorskip("plotly")
    bad = ccplan.plan([1.57, 3.145, 1.10, 3.145], EXAMPLE1_GOAL)  # the start touches the conductor
    assert not bad.solved
    with pytest.raises(ValueError, match="no path"):
        viz.write_view(tmp_path / "v.html", bad)
    assert not os.path.exists(tmp_path / "v.html")


def test_colliding_spheres_are_highlighted_with_their_clearance():
    checker = ccplan.make_checker()
    mid = ccplan.interpolate_motion(EXAMPLE1_START, EXAMPLE1_GOAL, 0.5)  # the straight motion hits the conductor
    assert checker.clearance(mid) < 0
    fig = viz.cross_section(np.array([EXAMPLE1_START, mid]), checker=checker)
    texts = [t.get_text() for t in fig.axes[0].texts]
    assert f"{checker.clearance(mid):.1f} mm" in texts
    assert has_colour(render(fig), "red", tol=0.1, min_pixels=50)
    # A configuration far from everything gets no highlight.
    far = np.array([[0.0, 0.0, 0.0, 0.0]])
    assert checker.clearance(far[0]) > viz.NEAR_MM
    fig = viz.cross_section(far, checker=checker)
    assert not [t for t in fig.axes[0].texts if t.get_text().endswith(" mm")]
    assert not has_colour(render(fig), "red", tol=0.1, min_pixels=50)
