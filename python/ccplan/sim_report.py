"""The co-simulation report: PNG figures comparing a ccplan.sim.run() result with its plan (the
paper's Figs. 10-12): planned vs simulated tip path, cable targets vs simulated tendon lengths,
tip error, minimum clearance of planned and simulated body against the danger threshold, and
rendered frames (MuJoCo's offscreen renderer where an OpenGL context exists, else a
matplotlib view of the simulated backbone). Needs matplotlib (``pip install .[sim]``)."""

from __future__ import annotations

import pathlib

import numpy as np

from . import sim as _sim


def _plt():
    import matplotlib

    if matplotlib.get_backend().lower() not in ("agg", "pdf", "svg", "cairo"):
        try:
            import os

            if not os.environ.get("DISPLAY"):
                matplotlib.use("Agg")
        except Exception:  # pragma: no cover
            pass
    import matplotlib.pyplot as plt

    return plt


def render_frames(result, indices, width=480, height=360):
    """RGB images (H, W, 3) of the model at the given sample indices from MuJoCo's offscreen
    renderer, or None when no OpenGL context can be made (set MUJOCO_GL=egl or osmesa before
    importing mujoco on a headless machine)."""
    import mujoco

    m = result.model.model
    import warnings

    try:
        with warnings.catch_warnings():  # GLFW warns before failing on a headless machine
            warnings.simplefilter("ignore")
            renderer = mujoco.Renderer(m, height, width)
    except Exception:
        return None
    d = mujoco.MjData(m)
    cam = mujoco.MjvCamera()
    # Look at the middle of the simulated arm's sweep, from the side.
    pts = result.backbone.reshape(-1, 3)
    cam.lookat[:] = 0.5 * (pts.min(axis=0) + pts.max(axis=0)) * _sim.MM
    cam.distance = 2.2 * float(np.ptp(pts, axis=0).max()) * _sim.MM + 0.1
    cam.azimuth, cam.elevation = -90.0, -55.0
    images = []
    try:
        for k in indices:
            d.qpos[:] = result.qpos[k]
            mujoco.mj_forward(m, d)
            renderer.update_scene(d, camera=cam)
            _add_planned_ghost(renderer.scene, result.backbone_planned[k] * _sim.MM)
            images.append(renderer.render().copy())
    except Exception:
        return None
    finally:
        renderer.close()
    return images


def _add_planned_ghost(scn, points):
    """The planned (PCC) backbone as thin translucent green capsules in a rendered scene."""
    import mujoco

    for a, b in zip(points[:-1], points[1:]):
        if scn.ngeom >= scn.maxgeom or np.linalg.norm(b - a) < 1e-9:
            continue
        g = scn.geoms[scn.ngeom]
        mujoco.mjv_initGeom(g, mujoco.mjtGeom.mjGEOM_CAPSULE, np.zeros(3), np.zeros(3), np.eye(3).ravel(),
                            np.array([0.1, 0.8, 0.2, 0.6], np.float32))
        mujoco.mjv_connector(g, mujoco.mjtGeom.mjGEOM_CAPSULE, 0.003, a, b)
        scn.ngeom += 1


def _draw_scene_xy(ax, scene):
    cav = scene.cavity
    if cav is None:
        return
    t = np.linspace(0, 2 * np.pi, 361)
    o = cav.center
    for r, style in ((cav.shell_radius, dict(color="0.4", lw=1.5)), (cav.conductor_radius, dict(color="0.3", lw=1.5)),
                     (cav.shell_radius - cav.danger_threshold, dict(color="tab:red", lw=0.8, ls=":")),
                     (cav.conductor_radius + cav.danger_threshold, dict(color="tab:red", lw=0.8, ls=":"))):
        ax.plot(o[0] + r * np.cos(t), o[1] + r * np.sin(t), **style)


def write_report(result, out_dir, sweep=None, prefix="cosim", frames=4, title=None):
    """Writes the report's PNGs into out_dir and returns their paths (the first is the main
    figure: four panels). sweep: a MarginSweep to print its recommendation on the figure."""
    plt = _plt()
    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    r = result
    s = r.summary()
    g = "off" if s["gravity_m_s2"] == 0 else f"{s['gravity_m_s2']:g} m/s$^2$"
    title = title or f"Co-simulation (MuJoCo, {s['disks']} units per segment, gravity {g})"
    written = []

    def save(fig, name, dpi=90):
        p = out / f"{prefix}_{name}.png"
        fig.savefig(p, dpi=dpi)
        plt.close(fig)
        written.append(p)

    def tip_panels(ax_xy, ax_xyz):
        ax_xy.plot(r.tip_planned[:, 0], r.tip_planned[:, 1], "k--", lw=1.5, label="planned (FK2)")
        ax_xy.plot(r.tip[:, 0], r.tip[:, 1], "tab:blue", lw=1.5, label="simulated")
        ax_xy.plot(*r.tip_planned[0, :2], "go", ms=5, label="start")
        ax_xy.plot(*r.tip_planned[-1, :2], "rs", ms=5, label="goal")
        ax_xy.set_xlabel("x (mm)")
        ax_xy.set_ylabel("y (mm)")
        ax_xy.set_aspect("equal", adjustable="datalim")
        ax_xy.set_title("tool point, top view (Fig. 12 a)")
        ax_xy.grid(alpha=0.3)
        ax_xy.legend(fontsize=7)
        for j, (lbl, c) in enumerate(zip("xyz", ("tab:blue", "tab:orange", "tab:green"))):
            ax_xyz.plot(r.t, r.tip_planned[:, j], "--", color=c, lw=1.2)
            ax_xyz.plot(r.t, r.tip[:, j], "-", color=c, lw=1.2, label=f"{lbl} (sim; dashed planned)")
        ax_xyz.set_xlabel("t (s)")
        ax_xyz.set_ylabel("mm")
        ax_xyz.set_title("tool coordinates over time (Fig. 12 b)")
        ax_xyz.grid(alpha=0.3)
        ax_xyz.legend(fontsize=7)

    def cable_panel(ax):
        for c in range(r.cable_targets.shape[1]):
            line, = ax.plot(r.t, r.cable_targets[:, c], "--", lw=1.0)
            ax.plot(r.t, r.cable_lengths[:, c], "-", lw=1.2, color=line.get_color(), label=f"cable {c + 1}")
        ax.set_xlabel("t (s)")
        ax.set_ylabel("length change (mm)")
        ax.set_title(f"cable targets (dashed) vs simulated tendons; max |diff| {s['cable_error_max_mm']:.2f} mm")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, ncol=2)

    def error_panel(ax):
        ax.plot(r.t, r.tip_error, "tab:purple", label="tip error |sim - FK2|")
        ax.plot(r.t, r.body_deviation, "tab:brown", label="body deviation (max over spheres)")
        ax.set_xlabel("t (s)")
        ax.set_ylabel("mm")
        ax.set_title(f"PCC vs physics: tip error max {s['tip_error_max_mm']:.2f} mm, "
                     f"rms {s['tip_error_rms_mm']:.2f} mm")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)

    def clearance_panel(ax):
        ax.plot(r.t, r.clearance_planned, "k--", label="planned body (ccplan checker)")
        ax.plot(r.t, r.clearance, "tab:blue", label="simulated body")
        ax.axhline(0.0, color="tab:red", lw=1.0, label=f"danger threshold d_thr = {r.danger_threshold:g} mm")
        ax.set_xlabel("t (s)")
        ax.set_ylabel("clearance beyond d_thr (mm)")
        txt = f"min planned {s['clearance_planned_min_mm']:.2f} mm, simulated {s['clearance_min_mm']:.2f} mm"
        if sweep is not None:
            txt += (f"\nsweep: worst body deviation {sweep.worst_deviation:.2f} mm "
                    f"-> body_margin {sweep.recommended_margin:g} mm")
        ax.set_title(txt, fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)

    # Main figure: four panels.
    fig, axes = plt.subplots(2, 2, figsize=(12, 8.5), layout="constrained")
    fig.suptitle(title)
    tip_panels(axes[0, 0], axes[0, 1])
    error_panel(axes[1, 0])
    clearance_panel(axes[1, 1])
    save(fig, "overview", dpi=70)

    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5), layout="constrained")
    tip_panels(axes[0], axes[1])
    save(fig, "tip")
    fig, ax = plt.subplots(figsize=(8, 4.5), layout="constrained")
    cable_panel(ax)
    save(fig, "cables")
    fig, ax = plt.subplots(figsize=(8, 4.5), layout="constrained")
    error_panel(ax)
    save(fig, "tip_error")
    fig, ax = plt.subplots(figsize=(8, 4.5), layout="constrained")
    clearance_panel(ax)
    save(fig, "clearance")

    idx = np.unique(np.linspace(0, len(r.t) - 1, frames).round().astype(int))
    images = render_frames(r, idx)
    fig, axes = plt.subplots(1, len(idx), figsize=(3.6 * len(idx), 3.6), layout="constrained", squeeze=False)
    for ax, k in zip(axes[0], idx):
        if images is not None:
            ax.imshow(images[list(idx).index(k)])
            ax.set_axis_off()
        else:
            _draw_scene_xy(ax, r.model.scene)
            ax.plot(r.backbone_planned[k, :, 0], r.backbone_planned[k, :, 1], "k--", lw=1.2, label="planned (PCC)")
            ax.plot(r.backbone[k, :, 0], r.backbone[k, :, 1], "tab:blue", lw=2.0, label="simulated")
            ax.set_aspect("equal")
            ax.set_xlabel("x (mm)")
            if k == idx[0]:
                ax.legend(fontsize=7, loc="lower right")
        ax.set_title(f"t = {r.t[k]:.2f} s", fontsize=9)
    fig.suptitle("frames: " + ("MuJoCo offscreen rendering (green: planned PCC backbone)" if images is not None
                              else "simulated backbone (no OpenGL context: matplotlib view, xy)"))
    save(fig, "frames")
    return written
