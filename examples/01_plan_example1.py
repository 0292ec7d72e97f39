"""Example 1 of the paper (Lang et al., Sensors 2025): plan the large configuration change
q_init = (1.57, 2.36, 1.10, 3.93) -> q_goal = (1.57, 3.93, 1.10, 2.36) in the default 550 kV
GIS chamber with IRRT-Connect and RRT-Connect, time the path with quintics and map it to the
six cable-length commands, and save the figures:

  example1_cross_section.png   the arm in the GIS cross-section (xy): shell, conductor,
                               danger bands, backbone at start, waypoints and goal
  example1_3d.png              the same in 3-D
  example1_cspace.png          the C-space paths of both planners (the paper's Fig. 8)
  example1_joints.png          quintic joint trajectories (Fig. 9)
  example1_cables.png          six cable-length trajectories (Fig. 16)
  example1_overview.png        four panels of the above (the README's picture)

Usage: python examples/01_plan_example1.py [OUT_DIR]   (default out/; headless: MPLBACKEND=Agg)
"""

import os
import pathlib
import sys

import matplotlib

if not os.environ.get("MPLBACKEND") and not os.environ.get("DISPLAY"):
    matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import ccplan  # noqa: E402

Q_INIT = np.array([1.57, 2.36, 1.10, 3.93])
Q_GOAL = np.array([1.57, 3.93, 1.10, 2.36])
JOINTS = [r"$\theta_1$", r"$\varphi_1$", r"$\theta_2$", r"$\varphi_2$"]
PLANNERS = {"irrt": "IRRT-Connect", "rrtconnect": "RRT-Connect"}


def unwrap_phi(q):
    """phi columns unwrapped so plots do not jump at 2 pi (theta columns unchanged)."""
    q = np.array(q, float)
    q[:, 1::2] = np.unwrap(q[:, 1::2], axis=0)
    return q


def circle(ax, center, radius, **kw):
    t = np.linspace(0, 2 * np.pi, 361)
    return ax.plot(center[0] + radius * np.cos(t), center[1] + radius * np.sin(t), **kw)


def ring(ax, center, r_in, r_out, **kw):
    """A filled annulus r_in <= |p - center| <= r_out."""
    t = np.linspace(0, 2 * np.pi, 361)
    x = np.concatenate([r_out * np.cos(t), r_in * np.cos(t[::-1])]) + center[0]
    y = np.concatenate([r_out * np.sin(t), r_in * np.sin(t[::-1])]) + center[1]
    return ax.fill(x, y, **kw)


def draw_cross_section(ax, scene, checker, path):
    cav = scene.cavity
    o = cav.center
    ring(ax, o, cav.shell_radius, cav.shell_radius + 15, color="0.55", lw=0, label="metal shell")
    ring(ax, o, cav.shell_radius - cav.danger_threshold, cav.shell_radius, color="tab:red", alpha=0.25, lw=0,
         label=f"danger bands ($d_{{thr}}$ = {cav.danger_threshold:g} mm)")
    ring(ax, o, cav.conductor_radius, cav.conductor_radius + cav.danger_threshold, color="tab:red", alpha=0.25, lw=0)
    circle(ax, o, cav.conductor_radius, color="0.3", lw=1)
    ax.fill(*[o[i] + cav.conductor_radius * f(np.linspace(0, 2 * np.pi, 181)) for i, f in ((0, np.cos), (1, np.sin))],
            color="0.7", label="conductor")
    circle(ax, o, checker.min_radius, color="tab:red", lw=0.8, ls=":", label="free band of sphere centres")
    circle(ax, o, checker.max_radius, color="tab:red", lw=0.8, ls=":")
    draw_arms(ax, path, dims=(0, 1))
    ax.plot(0, 0, "k+", ms=10, mew=1.5)
    ax.annotate("base $O_0$", (0, 0), (8, -18), textcoords="offset points", fontsize=8)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title("Example 1 in the GIS cross-section (IRRT-Connect)")
    lim = cav.shell_radius + 30
    ax.set_xlim(o[0] - lim, o[0] + lim)
    ax.set_ylim(o[1] - lim, o[1] + lim)
    ax.legend(loc="upper right", fontsize=7, framealpha=0.9)


def draw_arms(ax, path, dims):
    """Backbone (the real PCC shape, ccplan.backbone) at start, every waypoint and goal."""
    n = len(path)
    for k, q in enumerate(path):
        pts = ccplan.backbone(q, spacing=2.0)
        if k == 0:
            style = dict(color="tab:blue", lw=2.5, label="start")
        elif k == n - 1:
            style = dict(color="tab:green", lw=2.5, label="goal")
        else:
            style = dict(color="tab:orange", lw=1.2, alpha=0.8, label="waypoints" if k == 1 else None)
        ax.plot(*[pts[:, d] for d in dims], **style)
        ax.plot(*[pts[-1:, d] for d in dims], "o", color=style["color"], ms=4)


def draw_3d(ax, scene, path):
    cav = scene.cavity
    o = cav.center
    t = np.linspace(0, 2 * np.pi, 61)
    z = np.linspace(-20, 340, 2)
    T, Z = np.meshgrid(t, z)
    for r, color, alpha in ((cav.shell_radius, "0.6", 0.06), (cav.conductor_radius, "0.35", 0.18)):
        ax.plot_surface(o[0] + r * np.cos(T), o[1] + r * np.sin(T), Z, color=color, alpha=alpha, lw=0)
        for zz in z:  # rims, so the cylinders read as cylinders
            ax.plot(o[0] + r * np.cos(t), o[1] + r * np.sin(t), zz, color=color, lw=0.6)
    draw_arms(ax, path, dims=(0, 1, 2))
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_zlabel("z (mm)")
    ax.set_title("Example 1 in 3-D: shell (light), conductor (dark cylinder)")
    r = cav.shell_radius
    ax.set_xlim(o[0] - r, o[0] + r)
    ax.set_ylim(o[1] - r, o[1] + r)
    ax.set_zlim(-20, 340)
    ax.set_box_aspect((2 * r, 2 * r, 360))
    ax.view_init(elev=22, azim=-60)
    ax.legend(loc="upper left", fontsize=8)


def draw_cspace(axes, results):
    for ax, (name, r) in zip(axes, results.items()):
        q = unwrap_phi(r.path)
        for j in range(4):
            ax.plot(np.arange(len(q)), q[:, j], "o-", label=JOINTS[j])
        m = r.metrics
        ax.set_title(f"{PLANNERS[name]}: {m['iterations']} iterations, {m['path_nodes']} path nodes "
                     f"({m['path_nodes_raw']} before pruning)", fontsize=9)
        ax.set_xlabel("waypoint")
        ax.set_ylabel("joint value (rad; $\\varphi$ unwrapped)")
        ax.set_xticks(np.arange(len(q)))
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)


def draw_joints(ax, traj):
    s = traj.evaluate(np.linspace(0, traj.duration, 1000))
    q = unwrap_phi(s["q"])
    for j in range(4):
        ax.plot(s["t"], q[:, j], label=JOINTS[j])
    for seg in traj.segments[1:]:
        ax.axvline(seg.start_time, color="0.7", lw=0.8, ls="--")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("joint value (rad)")
    ax.set_title(f"Quintic joint trajectories ({traj.duration:.1f} s; dashed: waypoints)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)


def draw_cables(ax, traj):
    table = traj.sample()  # at the motor command period, 50 ms
    names = traj.column_names[5:]
    for k, name in enumerate(names):
        seg, cable = name[2:].split("_")
        ax.plot(table[:, 0], table[:, 5 + k], ls="-" if seg == "1" else "--",
                label=rf"$\Delta l_{{{seg}}}^{{{cable}}}$")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("cable length change (mm)")
    ax.set_title(f"Cable-length commands, sampled every {traj.period * 1e3:.0f} ms")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, ncol=2)


def main(out):
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    scene = ccplan.Scene.default()
    checker = ccplan.make_checker(scene)

    results = {}
    for name in PLANNERS:
        r = ccplan.plan(Q_INIT, Q_GOAL, scene=scene, planner=name, seed=0)
        if r.status != "solved":
            raise SystemExit(f"{name}: {r.status}: {r.message}")
        results[name] = r
        m = r.metrics
        print(f"{PLANNERS[name]:13s} iterations {m['iterations']:4d}  tree nodes {m['tree_nodes']:4d}  "
              f"leaf nodes {m['leaf_nodes']:4d}  path nodes {m['path_nodes']:2d}  "
              f"time {m['plan_time_s'] * 1e3:.2f} ms")
    best = results["irrt"]
    print("IRRT-Connect path (theta1, phi1, theta2, phi2):")
    print(np.array2string(best.path, precision=3, suppress_small=True))
    traj = best.trajectory()
    print(f"trajectory: {traj.duration:.2f} s, {traj.sample().shape[0]} commands at {traj.period} s")

    written = []

    def save(fig, name, dpi=110):
        path = out / name
        fig.savefig(path, dpi=dpi)
        plt.close(fig)
        written.append(path)

    fig, ax = plt.subplots(figsize=(6.5, 6.5), layout="constrained")
    draw_cross_section(ax, scene, checker, best.path)
    save(fig, "example1_cross_section.png")

    fig = plt.figure(figsize=(7.5, 6.5), layout="constrained")
    draw_3d(fig.add_subplot(projection="3d"), scene, best.path)
    save(fig, "example1_3d.png")

    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5), layout="constrained", sharey=True)
    draw_cspace(axes, results)
    save(fig, "example1_cspace.png")

    fig, ax = plt.subplots(figsize=(8, 4.5), layout="constrained")
    draw_joints(ax, traj)
    save(fig, "example1_joints.png")

    fig, ax = plt.subplots(figsize=(8, 4.5), layout="constrained")
    draw_cables(ax, traj)
    save(fig, "example1_cables.png")

    fig = plt.figure(figsize=(13, 10), layout="constrained")
    grid = fig.add_gridspec(2, 2)
    draw_cross_section(fig.add_subplot(grid[0, 0]), scene, checker, best.path)
    draw_3d(fig.add_subplot(grid[0, 1], projection="3d"), scene, best.path)
    draw_cspace([fig.add_subplot(grid[1, 0])], {"irrt": best})
    draw_cables(fig.add_subplot(grid[1, 1]), traj)
    save(fig, "example1_overview.png", dpi=75)

    for path in written:
        print("wrote", path)
    return written


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "out")
