"""Example 1 of the paper (Lang et al., Sensors 2025): plan the large configuration change
q_init = (1.57, 2.36, 1.10, 3.93) -> q_goal = (1.57, 3.93, 1.10, 2.36) in the default 550 kV
GIS chamber with IRRT-Connect and RRT-Connect, time the path with quintics (cables by IK1) and
save the figure set of ccplan.viz and the interactive view:

  example1_cross_section.png, example1_3d.png, example1_cspace.png (Fig. 8),
  example1_slice.png (C-space obstacle map), example1_joints.png (Fig. 9),
  example1_cables.png (Fig. 16), example1_tip.png (Fig. 12), example1_overview.png,
  example1.gif (the arm moving), example1_view.html (open it in a browser)

Usage: python examples/01_plan_example1.py [OUT_DIR]   (default out/; headless: MPLBACKEND=Agg)
"""

import pathlib
import sys

import ccplan
import ccplan.viz as viz

out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "out")
out.mkdir(parents=True, exist_ok=True)
scene = ccplan.Scene.default_scene()
checker = ccplan.make_checker(scene)
q_init, q_goal = [1.57, 2.36, 1.10, 3.93], [1.57, 3.93, 1.10, 2.36]
irrt, rrtc = (ccplan.plan(q_init, q_goal, scene=scene, planner=p, seed=0) for p in ("irrt", "rrtconnect"))
for r in (irrt, rrtc):
    if not r.solved:
        raise SystemExit(f"{r.planner}: {r.status}: {r.message}")
    m = r.metrics
    print(f"{r.planner:11s} iterations {m['iterations']:4d}  leaf nodes {m['leaf_nodes']:4d}  "
          f"path nodes {m['path_nodes']:2d}  time {m['plan_time_s'] * 1e3:.2f} ms")
traj = irrt.trajectory()
print(f"trajectory: {traj.duration:.2f} s, {traj.sample().shape[0]} cable commands at {traj.period} s")

figures = {
    "cross_section": viz.cross_section(irrt, scene, checker),
    "3d": viz.arm_3d(irrt, traj, scene, checker),
    "cspace": viz.cspace_paths({"IRRT-Connect": irrt, "RRT-Connect": rrtc}),
    "slice": viz.cspace_slice(checker, irrt.path[0], joints=(1, 3), path=irrt.path),
    "joints": viz.joint_trajectories(traj),
    "cables": viz.cable_trajectories(traj),
    "tip": viz.tip_trajectory(traj),
    "overview": viz.overview(irrt, traj, others=[rrtc], scene=scene, checker=checker),
}
for name, fig in figures.items():
    fig.savefig(out / f"example1_{name}.png", dpi=100)
viz.write_animation(out / "example1.gif", traj, scene, checker, frames=30)
viz.write_view(out / "example1_view.html", irrt, traj, scene, checker, title="Example 1 (IRRT-Connect)")
print(f"wrote {len(figures)} figures, example1.gif and example1_view.html to {out}/")
