"""Figures of a plan (matplotlib) and the interactive 3-D view in the browser (plotly.js).

Every figure function takes ccplan objects and returns a ``matplotlib.figure.Figure``:

=========================  ===================================================================
``cross_section``          the arm in the chamber's xy cross-section: shell, conductor, danger
                           bands, 3-D obstacles projected, bounding spheres at start, waypoints
                           and goal, the nearest spheres marked with their clearance (Fig. 7)
``arm_3d``                 the same in 3-D: the body as a tube of its real radius, every
                           obstacle (primitives and meshes), the tip path
``cspace_paths``           the C-space paths of one or more planners side by side in true joint
                           coordinates, phi in [0, 2 pi) with its 0/2 pi crossings as breaks
                           (Fig. 8)
``cspace_slice``           a 2-D slice of the C-space obstacle region: two joints swept, the
                           others fixed, shaded by the checker's clearance, the path projected
``joint_trajectories``     q, dq/dt, d2q/dt2 against time with the limits (Fig. 9)
``cable_trajectories``     the cable length changes, their rates and the limits (Fig. 16)
``tip_trajectory``         the tool tip's x, y, z against time and its 3-D path (Fig. 12)
``overview``               four panels of the above
=========================  ===================================================================

``animation`` returns a matplotlib ``FuncAnimation`` of the arm moving along a trajectory and
``write_animation`` saves it as a GIF (Pillow). ``write_view`` writes the interactive view: one
self-contained HTML file, plotly.js inline, the same file ``ccplan plan --out DIR`` writes.

Needs the ``viz`` extra (``pip install ccplan[viz]``): matplotlib, Pillow, plotly.
Lengths in mm, angles in rad, times in s.
"""

from __future__ import annotations

import math
import os

import numpy as np

from . import _ccplan as _cc

TWO_PI = 2.0 * math.pi
OBSTACLE_COLOR = "#c9a227"  # insulators and other 3-D obstacles (also in the HTML view)
SHELL_COLOR = "0.55"
CONDUCTOR_COLOR = "0.7"
DANGER_COLOR = "tab:red"
ARM_COLOR = "#1f4e9c"
NEAR_MM = 5.0  # a sphere this close to the scene is highlighted
PLANNER_NAMES = {"irrt": "IRRT-Connect", "rrtconnect": "RRT-Connect"}

__all__ = ["cross_section", "arm_3d", "cspace_paths", "cspace_slice", "cspace_slice_data",
           "joint_trajectories", "cable_trajectories", "tip_trajectory", "overview", "animation",
           "write_animation", "write_view", "joint_labels", "wrap_path"]


# ---------------------------------------------------------------------------------------------
# Inputs


def _plt():
    import matplotlib.pyplot as plt

    return plt


def _context(result=None, scene=None, checker=None, robot=None, trajectory=None):
    """(robot, scene, checker) for a figure: what the caller gave, else what the result,
    trajectory or checker carries, else the prototype robot in the default scene with the
    checker that sees the whole scene."""
    scene = _cc.to_scene(scene)
    if checker is None and result is not None:
        checker = getattr(result, "checker", None)
    if robot is None:
        for source in (result, trajectory, checker):
            robot = getattr(source, "robot", None) if source is not None else None
            if robot is not None:
                break
    robot = robot or _cc.Robot.prototype()
    if checker is None:
        checker = _cc.make_checker(scene, "fcl" if scene.obstacles else "annulus", robot=robot)
    return robot, scene, checker


def _path_of(result):
    """(N, dof) waypoints of a PlanResult, Trajectory-less path array, or None."""
    if result is None:
        return None
    path = getattr(result, "path", result)
    path = np.asarray(path, float)
    return path if path.ndim == 2 and len(path) else None


def joint_labels(robot):
    """theta_1, phi_1, ... as matplotlib mathtext."""
    out = []
    for i in range(robot.num_segments):
        out += [rf"$\theta_{i + 1}$", rf"$\varphi_{i + 1}$"]
    return out


def wrap_path(path, samples_per_rad=40):
    """The straight C-space motions between the waypoints densely sampled (theta linear, phi
    along the shorter arc, as the planners move) in true joint coordinates: (s, q) with s the
    C-space arc length from the start and q (K, dof), phi wrapped to [0, 2 pi) and NaN inserted
    where a phi crosses 0 / 2 pi, so a plotted line breaks there instead of jumping."""
    path = np.asarray(path, float)
    qs, ss = [path[:1].copy()], [np.zeros(1)]
    s0 = 0.0
    for a, b in zip(path[:-1], path[1:]):
        d = _cc.config_distance(a, b)
        n = max(2, int(math.ceil(d * samples_per_rad)))
        t = np.linspace(0.0, 1.0, n + 1)[1:]
        qs.append(np.array([_cc.interpolate_motion(a, b, x) for x in t]))
        ss.append(s0 + d * t)
        s0 += d
    return _break_wraps(np.concatenate(ss), np.vstack(qs))


def _break_wraps(s, q):
    q = np.array(q, float)
    q[:, 1::2] = np.mod(q[:, 1::2], TWO_PI)
    jump = (np.abs(np.diff(q[:, 1::2], axis=0)) > math.pi).any(axis=1)
    if not jump.any():
        return s, q
    rows, svals = [], []
    for k in range(len(q)):
        if k > 0 and jump[k - 1]:
            # A break row: NaN in the wrapping phi columns only (theta stays continuous).
            br = q[k].copy()
            cols = np.where(np.abs(q[k, 1::2] - q[k - 1, 1::2]) > math.pi)[0] * 2 + 1
            br[cols] = np.nan
            rows.append(br)
            svals.append(s[k])
        rows.append(q[k])
        svals.append(s[k])
    return np.array(svals), np.array(rows)


def _configs_to_draw(path, max_ghosts=8):
    """Indices of the waypoints drawn as ghosts (all, thinned to max_ghosts)."""
    n = len(path)
    if n <= max_ghosts:
        return list(range(n))
    return sorted(set(np.linspace(0, n - 1, max_ghosts).round().astype(int)))


def _sphere_clearances(checker, scene, q):
    """Per-sphere clearance (mm) against the cavity (the annulus test of the paper's Fig. 7),
    and the checker's closest contact (which also sees the 3-D obstacles)."""
    body = checker.body
    c = body.centres(q)
    out = np.full(len(c), np.inf)
    cav = scene.cavity
    if cav is not None:
        r = np.hypot(c[:, 0] - cav.center[0], c[:, 1] - cav.center[1])
        rmin = cav.conductor_radius + cav.danger_threshold + body.sphere_radius
        rmax = cav.shell_radius - cav.danger_threshold - body.sphere_radius
        out = np.minimum(r - rmin, rmax - r)
    contact = checker.closest(q)
    if 0 <= contact.sphere < len(out):
        out[contact.sphere] = min(out[contact.sphere], contact.clearance)
    return c, out, contact


# ---------------------------------------------------------------------------------------------
# Drawing helpers


def _ring(ax, center, r_in, r_out, **kw):
    t = np.linspace(0, TWO_PI, 361)
    x = np.concatenate([r_out * np.cos(t), r_in * np.cos(t[::-1])]) + center[0]
    y = np.concatenate([r_out * np.sin(t), r_in * np.sin(t[::-1])]) + center[1]
    return ax.fill(x, y, **kw)


def _obstacle_surfaces(scene):
    return [(o, *_cc._obstacle_surface(o)) for o in scene.obstacles]


def _draw_chamber_xy(ax, scene, checker):
    cav = scene.cavity
    if cav is not None:
        o = cav.center
        _ring(ax, o, cav.shell_radius, cav.shell_radius + 15, color=SHELL_COLOR, lw=0, label="metal shell")
        _ring(ax, o, cav.shell_radius - cav.danger_threshold, cav.shell_radius, color=DANGER_COLOR, alpha=0.25,
              lw=0, label=f"danger bands ($d_{{thr}}$ = {cav.danger_threshold:g} mm)")
        _ring(ax, o, cav.conductor_radius, cav.conductor_radius + cav.danger_threshold, color=DANGER_COLOR,
              alpha=0.25, lw=0)
        _ring(ax, o, 0.0, cav.conductor_radius, color=CONDUCTOR_COLOR, lw=0, label="conductor")
        if hasattr(checker, "min_radius"):
            t = np.linspace(0, TWO_PI, 361)
            for k, r in enumerate((checker.min_radius, checker.max_radius)):
                ax.plot(o[0] + r * np.cos(t), o[1] + r * np.sin(t), color=DANGER_COLOR, lw=0.8, ls=":",
                        label="free band of sphere centres" if k == 0 else None)
    from matplotlib.collections import PolyCollection

    for k, (_, v, f) in enumerate(_obstacle_surfaces(scene)):
        # Opaque: the projected front and back faces overlap, so a translucent fill would
        # darken unevenly.
        ax.add_collection(PolyCollection(v[f][:, :, :2], facecolor=OBSTACLE_COLOR, edgecolor=OBSTACLE_COLOR,
                                         lw=0.2, label="3-D obstacles" if k == 0 else None))


def _limits_xy(ax, scene, points):
    cav = scene.cavity
    if cav is not None:
        lim = cav.shell_radius + 30
        ax.set_xlim(cav.center[0] - lim, cav.center[0] + lim)
        ax.set_ylim(cav.center[1] - lim, cav.center[1] + lim)
    else:
        lo, hi = points.min(axis=0) - 40, points.max(axis=0) + 40
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")


def _tube(points, radius, sides=16):
    """(X, Y, Z) grids of a tube of the given radius around a polyline (parallel-transported
    frames, so the surface does not twist)."""
    p = np.asarray(points, float)
    t = np.gradient(p, axis=0)
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    n = np.cross(t[0], [1.0, 0.0, 0.0] if abs(t[0][0]) < 0.9 else [0.0, 1.0, 0.0])
    n /= np.linalg.norm(n)
    normals = [n]
    for k in range(1, len(p)):
        n = n - np.dot(n, t[k]) * t[k]
        n /= np.linalg.norm(n)
        normals.append(n)
    normals = np.array(normals)
    binormals = np.cross(t, normals)
    a = np.linspace(0, TWO_PI, sides + 1)
    grid = (p[:, None, :] + radius * (np.cos(a)[None, :, None] * normals[:, None, :]
                                      + np.sin(a)[None, :, None] * binormals[:, None, :]))
    return grid[..., 0], grid[..., 1], grid[..., 2]


def _draw_chamber_3d(ax, scene, z_range):
    cav = scene.cavity
    a = np.linspace(0, TWO_PI, 73)
    z = np.array(z_range)
    if cav is not None:
        for r, color, alpha in ((cav.shell_radius, SHELL_COLOR, 0.08), (cav.conductor_radius, CONDUCTOR_COLOR, 0.5)):
            A, Z = np.meshgrid(a, z)
            ax.plot_surface(cav.center[0] + r * np.cos(A), cav.center[1] + r * np.sin(A), Z, color=color,
                            alpha=alpha, linewidth=0, shade=False)
        for zz in z:
            ax.plot(cav.center[0] + cav.shell_radius * np.cos(a), cav.center[1] + cav.shell_radius * np.sin(a),
                    zz, color=SHELL_COLOR, lw=0.6)
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    for k, (o, v, f) in enumerate(_obstacle_surfaces(scene)):
        ax.add_collection3d(Poly3DCollection(v[f], facecolor=OBSTACLE_COLOR, edgecolor="none", alpha=0.8,
                                             label="3-D obstacles" if k == 0 else None))


def _set_equal_3d(ax, points):
    lo, hi = points.min(axis=0), points.max(axis=0)
    c, r = (lo + hi) / 2, (hi - lo).max() / 2
    ax.set_xlim(c[0] - r, c[0] + r)
    ax.set_ylim(c[1] - r, c[1] + r)
    ax.set_zlim(c[2] - r, c[2] + r)
    ax.set_box_aspect((1, 1, 1))


def _new_axes(ax, projection=None, figsize=(7, 6)):
    if ax is not None:
        return ax.figure, ax
    fig = _plt().figure(figsize=figsize, constrained_layout=True)
    return fig, fig.add_subplot(projection=projection)


# ---------------------------------------------------------------------------------------------
# Figures


def cross_section(result=None, scene=None, checker=None, robot=None, path=None, ax=None, title=None,
                  near=NEAR_MM):
    """The arm in the chamber's xy cross-section (the paper's Fig. 7 view): shell, conductor,
    danger bands, the free band of sphere centres, 3-D obstacles (their surfaces projected),
    and the body's bounding spheres at the start, the goal and the waypoints between; a
    sphere closer than ``near`` mm to the scene is outlined red and the closest one labelled
    with its clearance."""
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Circle

    robot, scene, checker = _context(result, scene, checker, robot)
    path = _path_of(path if path is not None else result)
    fig, ax = _new_axes(ax)
    _draw_chamber_xy(ax, scene, checker)
    pts = [np.zeros((1, 3))]
    if path is not None:
        idx = _configs_to_draw(path)
        cmap = _plt().get_cmap("viridis")
        rho = checker.body.sphere_radius
        for n, i in enumerate(idx):
            q = path[i]
            centres, clear, contact = _sphere_clearances(checker, scene, q)
            color = "tab:green" if i == 0 else "tab:red" if i == len(path) - 1 else cmap(0.15 + 0.7 * n / len(idx))
            label = "start" if i == 0 else "goal" if i == len(path) - 1 else ("waypoints" if n == 1 else None)
            ax.add_collection(PatchCollection([Circle(c[:2], rho) for c in centres], facecolor=color, alpha=0.18,
                                              edgecolor="none"))
            bb = _cc.backbone(q, 4.0, robot)
            ax.plot(bb[:, 0], bb[:, 1], color=color, lw=1.6, label=label)
            near_idx = np.where(clear < near)[0]
            if len(near_idx):
                ax.add_collection(PatchCollection([Circle(centres[k, :2], rho) for k in near_idx],
                                                  facecolor="none", edgecolor="red", lw=1.2))
            if contact.sphere >= 0 and contact.clearance < near:
                c = centres[contact.sphere]
                ax.annotate(f"{contact.clearance:.1f} mm", c[:2], (6, 6), textcoords="offset points", fontsize=7,
                            color="red")
            pts.append(centres)
    ax.plot(0, 0, "k+", ms=10, mew=1.5)
    _limits_xy(ax, scene, np.vstack(pts))
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(title or "the arm in the chamber cross-section (spheres: the body model)")
    ax.legend(loc="upper right", fontsize=7, framealpha=0.9)
    return fig


def arm_3d(result=None, trajectory=None, scene=None, checker=None, robot=None, path=None, ax=None, title=None,
           spheres=False, near=NEAR_MM):
    """The arm in 3-D: chamber shell and conductor, every 3-D obstacle, the body as a tube of
    its real radius (or, with spheres=True, its bounding spheres) at the start, the waypoints
    and the goal, the sphere centres closer than ``near`` mm to the scene as red dots, and the
    tip path of the trajectory when given."""
    robot, scene, checker = _context(result, scene, checker, robot, trajectory)
    path = _path_of(path if path is not None else result)
    fig, ax = _new_axes(ax, "3d", figsize=(8, 7))
    pts = [np.zeros((1, 3))]
    if path is not None:
        idx = _configs_to_draw(path)
        cmap = _plt().get_cmap("viridis")
        for n, i in enumerate(idx):
            q = path[i]
            color = "tab:green" if i == 0 else "tab:red" if i == len(path) - 1 else cmap(0.15 + 0.7 * n / len(idx))
            bb = _cc.backbone(q, 4.0, robot)
            pts.append(bb)
            if spheres:
                c = checker.body.centres(q)
                ax.scatter(c[:, 0], c[:, 1], c[:, 2], s=30, color=color, alpha=0.4)
            else:
                X, Y, Z = _tube(bb, robot.body_radius)
                ax.plot_surface(X, Y, Z, color=color, alpha=0.9 if i in (0, len(path) - 1) else 0.45,
                                linewidth=0, shade=True)
            ax.plot(bb[:, 0], bb[:, 1], bb[:, 2], color=color, lw=0.8,
                    label="start" if i == 0 else "goal" if i == len(path) - 1 else None)
            centres, clear, _ = _sphere_clearances(checker, scene, q)
            close = centres[clear < near]
            if len(close):
                ax.scatter(close[:, 0], close[:, 1], close[:, 2], s=12, color="red", depthshade=False,
                           label=f"spheres within {near:g} mm" if not getattr(ax, "_ccplan_near", False) else None)
                ax._ccplan_near = True
    if trajectory is not None:
        tip = _tip_positions(trajectory)
        ax.plot(tip[:, 0], tip[:, 1], tip[:, 2], color="tab:orange", lw=1.5, label="tip path")
        pts.append(tip)
    allp = np.vstack(pts)
    z_range = (min(-20.0, allp[:, 2].min() - 20), max(robot.total_length, allp[:, 2].max()) + 20)
    _draw_chamber_3d(ax, scene, z_range)
    extent = [allp]
    if scene.cavity is not None:
        c, r = scene.cavity.center, scene.cavity.shell_radius
        extent.append(np.array([[c[0] - r, c[1] - r, z_range[0]], [c[0] + r, c[1] + r, z_range[1]]]))
    _set_equal_3d(ax, np.vstack(extent))
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_zlabel("z (mm)")
    ax.set_title(title or "the arm in the chamber (3-D)")
    ax.legend(loc="upper left", fontsize=7)
    return fig


def cspace_paths(results, robot=None, title=None):
    """The C-space paths of several planners side by side (the paper's Fig. 8), in true joint
    coordinates against the C-space arc length: theta as planned, phi in [0, 2 pi) with a
    break where it crosses 0 / 2 pi. results: a dict {label: PlanResult or (N, dof) path}, or a
    list (labelled by each result's planner)."""
    if not isinstance(results, dict):
        results = {PLANNER_NAMES.get(getattr(r, "planner", ""), getattr(r, "planner", f"path {k}")): r
                   for k, r in enumerate(results)}
    robot = robot or _context(next(iter(results.values())))[0]
    labels = joint_labels(robot)
    plt = _plt()
    fig, axes = plt.subplots(1, len(results), figsize=(5.2 * len(results), 4), sharey=True, constrained_layout=True,
                             squeeze=False)
    for ax, (name, r) in zip(axes[0], results.items()):
        path = _path_of(r)
        if path is None:
            ax.set_title(f"{name}: no path")
            continue
        s, q = wrap_path(path)
        _, wq = _break_wraps(np.zeros(len(path)), path)
        d = np.concatenate([[0.0], np.cumsum([_cc.config_distance(a, b) for a, b in zip(path[:-1], path[1:])])])
        for j in range(robot.dof):
            line, = ax.plot(s, q[:, j], lw=1.4, label=labels[j])
            ax.plot(d, np.mod(path[:, j], TWO_PI) if j % 2 else path[:, j], "o", ms=3.5, color=line.get_color())
        ax.axhline(TWO_PI, color="0.6", lw=0.6, ls="--")
        ax.axhline(0.0, color="0.6", lw=0.6, ls="--")
        iters = getattr(r, "metrics", {}).get("iterations") if hasattr(r, "metrics") else None
        ax.set_title(f"{name}: {len(path)} waypoints" + (f", {iters} iterations" if iters is not None else ""),
                     fontsize=10)
        ax.set_xlabel("C-space arc length (rad)")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel(r"joint value (rad), $\varphi \in [0, 2\pi)$")
    axes[0][0].legend(fontsize=8, loc="best")
    if title:
        fig.suptitle(title)
    return fig


def _joint_range(robot, j, n):
    seg = robot.segments[j // 2]
    if j % 2 == 0:
        return np.linspace(seg.theta_min, seg.theta_max, n)
    return (np.arange(n) + 0.5) * TWO_PI / n  # cell centres of [0, 2 pi)


def cspace_slice_data(checker, q_fixed, joints=(1, 3), resolution=64):
    """(xs, ys, clearance): joints[0] swept over xs, joints[1] over ys (theta over its limits,
    phi over [0, 2 pi)), the other joints at q_fixed; clearance[iy, ix] is the checker's signed
    clearance (mm) there (clearance_batch), < 0 inside the C-space obstacle region."""
    robot = checker.robot
    ja, jb = joints
    xs, ys = _joint_range(robot, ja, resolution), _joint_range(robot, jb, resolution)
    X, Y = np.meshgrid(xs, ys)
    qs = np.tile(np.asarray(q_fixed, float), (X.size, 1))
    qs[:, ja], qs[:, jb] = X.ravel(), Y.ravel()
    return xs, ys, np.asarray(checker.clearance_batch(qs)).reshape(X.shape)


def cspace_slice(checker, q_fixed, joints=(1, 3), resolution=64, path=None, ax=None, title=None, clip=60.0):
    """A 2-D slice of the C-space obstacle region (the paper's virtual joint-space obstacle
    map): two joints swept, the others fixed at q_fixed, each cell shaded by the checker's
    clearance (red: colliding, < 0; blue: free), the zero contour drawn, and the path (a
    PlanResult or (N, dof) array) projected onto the two joints."""
    from matplotlib.colors import TwoSlopeNorm

    robot = checker.robot
    xs, ys, c = cspace_slice_data(checker, q_fixed, joints, resolution)
    fig, ax = _new_axes(ax, figsize=(6.5, 5.2))
    shown = np.clip(np.where(np.isfinite(c), c, -clip), -clip, clip)
    dx, dy = (xs[1] - xs[0]) / 2, (ys[1] - ys[0]) / 2
    im = ax.imshow(shown, origin="lower", extent=(xs[0] - dx, xs[-1] + dx, ys[0] - dy, ys[-1] + dy), aspect="auto",
                   cmap="RdBu", norm=TwoSlopeNorm(0.0, -clip, clip), interpolation="nearest")
    ax.contour(xs, ys, c, levels=[0.0], colors="k", linewidths=0.8)
    fig.colorbar(im, ax=ax, label="clearance (mm), < 0 colliding")
    labels = joint_labels(robot)
    p = _path_of(path)
    if p is not None:
        _, q = wrap_path(p)
        ax.plot(q[:, joints[0]], q[:, joints[1]], color="k", lw=1.6, label="path (projected)")
        _, w = _break_wraps(np.zeros(len(p)), p)
        ax.plot(w[:, joints[0]], w[:, joints[1]], "o", color="yellow", mec="k", ms=4)
        ax.plot(*w[0, list(joints)], "s", color="tab:green", mec="k", ms=7, label="start")
        ax.plot(*w[-1, list(joints)], "*", color="tab:red", mec="k", ms=11, label="goal")
        ax.legend(fontsize=7, loc="upper right")
    fixed = [f"{labels[j]} = {q_fixed[j]:.2f}" for j in range(robot.dof) if j not in joints]
    ax.set_xlabel(labels[joints[0]] + " (rad)")
    ax.set_ylabel(labels[joints[1]] + " (rad)")
    ax.set_title(title or "C-space slice, " + ", ".join(fixed), fontsize=10)
    return fig


def _limits_of(trajectory):
    lim = trajectory.limits
    dof = trajectory.dof
    vel = np.asarray(lim.joint_velocity, float)
    acc = np.asarray(lim.joint_acceleration, float)
    if vel.size != dof:
        vel = np.array([lim.theta_velocity if j % 2 == 0 else lim.phi_velocity for j in range(dof)])
    if acc.size != dof:
        acc = np.array([lim.theta_acceleration if j % 2 == 0 else lim.phi_acceleration for j in range(dof)])
    return vel, acc, lim.cable_velocity, lim.cable_acceleration


def _states(trajectory, n=600):
    return trajectory.evaluate(np.linspace(0.0, trajectory.duration, n))


def joint_trajectories(trajectory, title=None):
    """q(t) (phi wrapped to [0, 2 pi) with breaks), dq/dt and d2q/dt2 with the velocity and
    acceleration limits as dashed lines (the paper's Fig. 9); waypoint times marked."""
    robot = trajectory.robot
    st = _states(trajectory)
    vel, acc, _, _ = _limits_of(trajectory)
    labels = joint_labels(robot)
    t, q = _break_wraps(st["t"], st["q"])
    fig, axes = _plt().subplots(3, 1, figsize=(7.5, 8), sharex=True, constrained_layout=True)
    for j in range(robot.dof):
        line, = axes[0].plot(t, q[:, j], label=labels[j])
        c = line.get_color()
        axes[1].plot(st["t"], st["qd"][:, j], color=c)
        axes[2].plot(st["t"], st["qdd"][:, j], color=c)
        for ax, lim in ((axes[1], vel[j]), (axes[2], acc[j])):
            ax.axhline(lim, color=c, ls="--", lw=0.7)
            ax.axhline(-lim, color=c, ls="--", lw=0.7)
    for ax in axes:
        for s in trajectory.pieces:
            ax.axvline(s.start_time, color="0.8", lw=0.6, zorder=0)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("q (rad)")
    axes[1].set_ylabel("dq/dt (rad/s)")
    axes[2].set_ylabel(r"d$^2$q/dt$^2$ (rad/s$^2$)")
    axes[2].set_xlabel("t (s)")
    axes[0].legend(fontsize=8, ncol=robot.dof)
    axes[0].set_title(title or f"joint trajectories (quintic pieces, {trajectory.duration:.2f} s); dashed: limits",
                      fontsize=10)
    return fig


def cable_trajectories(trajectory, title=None):
    """The cable length changes dl(t), their rates and accelerations with the cable limits
    (the paper's Fig. 16), one line per cable."""
    st = _states(trajectory)
    _, _, cv, ca = _limits_of(trajectory)
    names = trajectory.column_names[1 + trajectory.dof:]
    fig, axes = _plt().subplots(3, 1, figsize=(7.5, 8), sharex=True, constrained_layout=True)
    for c, name in enumerate(names):
        label = "$\\Delta l_{" + name[2:].replace("_", ",") + "}$"
        axes[0].plot(st["t"], st["cables"][:, c], label=label)
        axes[1].plot(st["t"], st["cable_velocity"][:, c])
        axes[2].plot(st["t"], st["cable_acceleration"][:, c])
    for ax, lim in ((axes[1], cv), (axes[2], ca)):
        ax.axhline(lim, color="k", ls="--", lw=0.8, label="limit")
        ax.axhline(-lim, color="k", ls="--", lw=0.8)
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("dl (mm)")
    axes[1].set_ylabel("d(dl)/dt (mm/s)")
    axes[2].set_ylabel(r"d$^2$(dl)/dt$^2$ (mm/s$^2$)")
    axes[2].set_xlabel("t (s)")
    axes[0].legend(fontsize=7, ncol=min(6, len(names)))
    axes[1].legend(fontsize=7)
    axes[0].set_title(title or f"{len(names)} cable-length trajectories (IK1 of the joint trajectory)", fontsize=10)
    return fig


def _tip_positions(trajectory, n=400):
    robot = trajectory.robot
    q = trajectory.evaluate(np.linspace(0.0, trajectory.duration, n))["q"]
    return np.array([_cc.tool_pose(x, robot)[:3, 3] for x in q])


def tip_trajectory(trajectory, title=None):
    """The tool tip's position against time and its path in 3-D (the paper's Fig. 12)."""
    n = 400
    t = np.linspace(0.0, trajectory.duration, n)
    tip = _tip_positions(trajectory, n)
    fig = _plt().figure(figsize=(10, 4.2), constrained_layout=True)
    ax = fig.add_subplot(1, 2, 1)
    for k, name in enumerate("xyz"):
        ax.plot(t, tip[:, k], label=name)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("tip position (mm)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax3 = fig.add_subplot(1, 2, 2, projection="3d")
    ax3.plot(tip[:, 0], tip[:, 1], tip[:, 2], color="tab:orange")
    ax3.scatter(*tip[0], color="tab:green", label="start")
    ax3.scatter(*tip[-1], color="tab:red", label="goal")
    ax3.set_xlabel("x (mm)")
    ax3.set_ylabel("y (mm)")
    ax3.set_zlabel("z (mm)")
    ax3.legend(fontsize=8)
    fig.suptitle(title or "tool-tip trajectory", fontsize=11)
    return fig


def overview(result, trajectory=None, others=(), scene=None, checker=None, title=None):
    """Four panels: cross-section, 3-D, the C-space paths (result and others), the cables."""
    robot, scene, checker = _context(result, scene, checker, trajectory=trajectory)
    trajectory = trajectory or result.trajectory()
    plt = _plt()
    fig = plt.figure(figsize=(13, 10), constrained_layout=True)
    cross_section(result, scene, checker, robot, ax=fig.add_subplot(2, 2, 1))
    arm_3d(result, trajectory, scene, checker, robot, ax=fig.add_subplot(2, 2, 2, projection="3d"))
    ax = fig.add_subplot(2, 2, 3)
    labels = joint_labels(robot)
    for k, r in enumerate((result, *others)):
        path = _path_of(r)
        if path is None:
            continue
        s, q = wrap_path(path)
        for j in range(robot.dof):
            ax.plot(s, q[:, j], color=f"C{j}", ls="-" if k == 0 else "--", lw=1.4 if k == 0 else 1,
                    label=labels[j] if k == 0 else None)
    ax.set_xlabel("C-space arc length (rad)")
    ax.set_ylabel("q (rad)")
    ax.set_title("C-space path" + (" (dashed: " + ", ".join(PLANNER_NAMES.get(o.planner, o.planner)
                                                            for o in others) + ")" if others else ""), fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    ax = fig.add_subplot(2, 2, 4)
    st = _states(trajectory)
    for c, name in enumerate(trajectory.column_names[1 + trajectory.dof:]):
        ax.plot(st["t"], st["cables"][:, c], label=name)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("dl (mm)")
    ax.set_title("cable commands", fontsize=10)
    ax.legend(fontsize=7, ncol=3)
    ax.grid(alpha=0.3)
    if title:
        fig.suptitle(title)
    return fig


# ---------------------------------------------------------------------------------------------
# Motion


def animation(trajectory, scene=None, checker=None, frames=40, interval_ms=None):
    """A matplotlib FuncAnimation of the arm (its bounding spheres and backbone) moving along
    the trajectory, in the cross-section (xy) and a side view (xz), with time and clearance."""
    from matplotlib.animation import FuncAnimation

    robot, scene, checker = _context(None, scene, checker, trajectory=trajectory)
    times = np.linspace(0.0, trajectory.duration, max(2, int(frames)))
    qs = trajectory.evaluate(times)["q"]
    plt = _plt()
    fig, (ax, side) = plt.subplots(1, 2, figsize=(11, 5.2), constrained_layout=True,
                                   gridspec_kw={"width_ratios": [1.15, 1]})
    _draw_chamber_xy(ax, scene, checker)
    tip = _tip_positions(trajectory)
    ax.plot(tip[:, 0], tip[:, 1], color="tab:orange", lw=1, label="tip path")
    bbs = [_cc.backbone(q, 4.0, robot) for q in qs]
    allp = np.vstack(bbs)
    _limits_xy(ax, scene, allp)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    side.plot(tip[:, 0], tip[:, 2], color="tab:orange", lw=1)
    cav = scene.cavity
    if cav is not None:
        for x in (cav.center[0] - cav.shell_radius, cav.center[0] + cav.shell_radius):
            side.axvline(x, color=SHELL_COLOR, lw=3)
        side.axvspan(cav.center[0] - cav.conductor_radius, cav.center[0] + cav.conductor_radius,
                     color=CONDUCTOR_COLOR)
    from matplotlib.collections import PolyCollection

    for _, v, f in _obstacle_surfaces(scene):
        side.add_collection(PolyCollection(v[f][:, :, [0, 2]], facecolor=OBSTACLE_COLOR, edgecolor="none",
                                           alpha=0.5))
    side.set_xlim(ax.get_xlim())
    side.set_ylim(min(-30.0, allp[:, 2].min() - 20), max(robot.total_length, allp[:, 2].max()) + 30)
    side.set_aspect("equal")
    side.set_xlabel("x (mm)")
    side.set_ylabel("z (mm)")
    rho = checker.body.sphere_radius
    from matplotlib.collections import EllipseCollection

    def spheres(a, c):
        return a.add_collection(EllipseCollection(np.full(len(c), 2 * rho), np.full(len(c), 2 * rho), 0.0,
                                                  units="xy", offsets=c, offset_transform=a.transData,
                                                  facecolor=ARM_COLOR, alpha=0.35, edgecolor="none"))

    c0 = checker.body.centres(qs[0])
    coll_xy, coll_xz = spheres(ax, c0[:, :2]), spheres(side, c0[:, [0, 2]])
    line_xy, = ax.plot(bbs[0][:, 0], bbs[0][:, 1], color=ARM_COLOR, lw=2, label="arm")
    line_xz, = side.plot(bbs[0][:, 0], bbs[0][:, 2], color=ARM_COLOR, lw=2)
    label = fig.suptitle("")
    ax.legend(loc="upper right", fontsize=7)

    def update(k):
        c = checker.body.centres(qs[k])
        coll_xy.set_offsets(c[:, :2])
        coll_xz.set_offsets(c[:, [0, 2]])
        line_xy.set_data(bbs[k][:, 0], bbs[k][:, 1])
        line_xz.set_data(bbs[k][:, 0], bbs[k][:, 2])
        label.set_text(f"t = {times[k]:.2f} s of {trajectory.duration:.2f} s, "
                       f"clearance {checker.clearance(qs[k]):.1f} mm ({checker.name} checker)")
        return coll_xy, coll_xz, line_xy, line_xz, label

    update(0)
    interval = interval_ms or max(20.0, 1000.0 * trajectory.duration / len(times))
    return FuncAnimation(fig, update, frames=len(times), interval=interval, blit=False)


def write_animation(path, trajectory, scene=None, checker=None, frames=40, fps=10, dpi=70):
    """Saves animation(...) as a GIF (matplotlib's PillowWriter) and returns the path."""
    from matplotlib.animation import PillowWriter

    anim = animation(trajectory, scene, checker, frames)
    anim.save(os.fspath(path), writer=PillowWriter(fps=fps), dpi=dpi)
    _plt().close(anim._fig)
    return path


# ---------------------------------------------------------------------------------------------
# The interactive view


def _plotly_js():
    try:
        from plotly.offline import get_plotlyjs
    except ImportError as e:
        raise ImportError("ccplan.viz.write_view needs the plotly package for plotly.js: "
                          "pip install 'ccplan[viz]' (or pip install plotly)") from e
    return get_plotlyjs()


def write_view(path, result, trajectory=None, scene=None, checker=None, title=None, subtitle=None,
               max_frames=120):
    """Writes the interactive 3-D view: one self-contained HTML file (plotly.js inline, no
    server, opens offline) with the chamber, the obstacles, the arm animated along the
    trajectory (time slider, play button, clearance per frame), the tip path and the joint and
    cable plots; the same file as ``ccplan plan --out DIR``'s view.html. result: a PlanResult
    (or an (N, dof) path); trajectory: default result.trajectory() (the plan's robot). Returns the path."""
    robot, scene, checker = _context(result, scene, checker, trajectory=trajectory)
    p = _path_of(result)
    if p is None:
        raise ValueError("write_view: the result has no path (status "
                         f"{getattr(result, 'status', 'unknown')!r})")
    if trajectory is None:
        trajectory = result.trajectory() if hasattr(result, "trajectory") else _cc.trajectory(p, robot)
    if subtitle is None:
        planner = getattr(result, "planner", "")
        subtitle = f"{PLANNER_NAMES.get(planner, planner)}, {checker.name} checker, {len(p)} waypoints, " \
                   f"{trajectory.duration:.2f} s" if planner else f"{checker.name} checker"
    html = _cc._view_html(scene, p, trajectory, _plotly_js(), checker, title or "ccplan plan", subtitle,
                          int(max_frames))
    with open(os.fspath(path), "w", encoding="utf-8") as f:
        f.write(html)
    return path
