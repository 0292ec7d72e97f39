"""Plan in the chamber with 3-D obstacles (scenes/gis550_insulators.json: a basin insulator and
a post insulator as meshes, a support post, a sensor bracket, a grading ring) with the 3-D FCL
checker, and save the cross-section, the 3-D view, a C-space slice, the animation and the
interactive view.

Usage: python examples/02_insulators.py [OUT_DIR]   (default out/; headless: MPLBACKEND=Agg)
"""

import pathlib
import sys

import ccplan
import ccplan.viz as viz

out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "out")
out.mkdir(parents=True, exist_ok=True)
scene = ccplan.load_scene(str(pathlib.Path(__file__).resolve().parents[1] / "scenes" / "gis550_insulators.json"))
checker = ccplan.make_checker(scene, "fcl")
r = ccplan.plan([1.57, 2.36, 1.10, 3.93], [1.57, 3.93, 1.10, 2.36], checker=checker, seed=0)  # the checker carries the scene
if not r.solved:
    raise SystemExit(f"{r.status}: {r.message}")
traj = r.trajectory()  # the plan's robot and checker
print(f"{r.planner}: {len(r.path)} waypoints, {r.metrics['plan_time_s'] * 1e3:.1f} ms, trajectory {traj.duration:.2f} s")

viz.cross_section(r, scene, checker).savefig(out / "insulators_cross_section.png", dpi=100)
viz.arm_3d(r, traj, scene, checker).savefig(out / "insulators_3d.png", dpi=100)
viz.cspace_slice(checker, r.path[0], joints=(1, 3), path=r.path).savefig(out / "insulators_slice.png", dpi=100)
viz.write_animation(out / "insulators.gif", traj, scene, checker, frames=30)
viz.write_view(out / "insulators_view.html", r, traj, scene, checker, title="Insulator scene (FCL checker)")
print(f"wrote insulators_*.png, insulators.gif and insulators_view.html to {out}/")
