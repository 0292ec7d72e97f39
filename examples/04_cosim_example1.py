"""Co-simulation of the paper's Example 1 (Lang et al., Sensors 2025, Section 5.3): plan
q_init = (1.57, 2.36, 1.10, 3.93) -> q_goal = (1.57, 3.93, 1.10, 2.36) in the default GIS
chamber with IRRT-Connect, drive a MuJoCo model of the tendon-driven arm with the six cable
commands (sampled every 50 ms), with gravity off and on, and compare the simulated arm with
the PCC plan. Then sweep random configurations with gravity on for the worst deviation of the
simulated body from the PCC body, re-plan with that body margin and simulate again.

Writes (OUT_DIR, default out/):
  cosim_overview.png     main figure, gravity on: tip path top view and coordinates, tip error
                         and body deviation, clearance of planned vs simulated body
  cosim_tip.png, cosim_cables.png, cosim_tip_error.png, cosim_clearance.png, cosim_frames.png
                         the panels one by one (frames: MuJoCo offscreen rendering, or a
                         matplotlib view of the backbone without OpenGL)
  cosim_g0_*.png         the same with gravity off
  cosim_margin_*.png     gravity on, planned with the recommended body margin
  cosim_summary.json     the numbers

Usage: python examples/04_cosim_example1.py [OUT_DIR] [SWEEP_COUNT]   (needs pip install .[sim];
headless: MUJOCO_GL=egl, set here unless a display exists)
"""

import json
import os
import pathlib
import sys
import time

if not os.environ.get("DISPLAY"):
    os.environ.setdefault("MUJOCO_GL", "egl")
    os.environ.setdefault("MPLBACKEND", "Agg")

import numpy as np  # noqa: E402

import ccplan  # noqa: E402

try:
    import ccplan.sim as sim  # noqa: E402
    from ccplan import sim_report  # noqa: E402
except ImportError as e:
    raise SystemExit(f"this example needs the [sim] extra (MuJoCo): pip install '.[sim]' ({e})")

Q_INIT = np.array([1.57, 2.36, 1.10, 3.93])
Q_GOAL = np.array([1.57, 3.93, 1.10, 2.36])


def rounded(d):
    return {k: round(v, 3) if isinstance(v, float) else v for k, v in d.items()}


def main(out, sweep_count=60):
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    params = sim.SimParams()
    print("model:", {k: v for k, v in vars(params).items()})
    plan = ccplan.plan(Q_INIT, Q_GOAL, seed=0)
    if plan.status != "solved":
        raise SystemExit(f"plan: {plan.status}: {plan.message}")
    traj = plan.trajectory()
    print(f"plan: {len(plan.path)} waypoints, trajectory {traj.duration:.2f} s, {len(traj.sample())} cable commands")

    summary = {"params": {k: (list(v) if isinstance(v, tuple) else v) for k, v in vars(params).items()}}
    t0 = time.perf_counter()
    off = sim.run(traj, gravity=0.0, params=params)
    on = sim.run(traj, params=params)
    summary["gravity_off"], summary["gravity_on"] = off.summary(), on.summary()
    print(f"simulated twice in {time.perf_counter() - t0:.1f} s")
    print("gravity off:", rounded(off.summary()))
    print("gravity on: ", rounded(on.summary()))

    t0 = time.perf_counter()
    sweep = sim.margin_sweep(count=sweep_count, seed=0, params=params)
    summary["sweep"] = {"count": sweep_count, "seed": 0, "gravity_m_s2": sweep.gravity,
                        "worst_body_deviation_mm": sweep.worst_deviation,
                        "median_body_deviation_mm": float(np.median(sweep.body_deviation)),
                        "worst_tip_error_mm": float(sweep.tip_error.max()),
                        "worst_q": sweep.worst_q.tolist(), "recommended_body_margin_mm": sweep.recommended_margin}
    print(f"margin sweep ({sweep_count} random configurations, gravity on, {time.perf_counter() - t0:.1f} s): "
          f"worst body deviation {sweep.worst_deviation:.2f} mm (median {np.median(sweep.body_deviation):.2f}), "
          f"-> body_margin {sweep.recommended_margin:g} mm")

    # Re-plan with the recommended margin; if start or goal cannot carry it (their clearance at
    # margin 0 is smaller), with the largest margin they can (0.5 mm steps, 0.5 mm to spare).
    checker = ccplan.make_checker()
    room = min(checker.clearance(Q_INIT), checker.clearance(Q_GOAL)) - 0.5
    margin = min(sweep.recommended_margin, float(np.floor(room * 2.0) / 2.0))
    summary["sweep"]["replan_body_margin_mm"] = margin
    if margin < sweep.recommended_margin:
        print(f"start/goal clearance allows at most {room:.2f} mm of margin: re-planning with {margin:g} mm, "
              f"below the recommended {sweep.recommended_margin:g} mm")
    opts = ccplan.PlanOptions()
    opts.body_margin = margin
    safe = ccplan.plan(Q_INIT, Q_GOAL, seed=0, options=opts)
    written = []
    written += sim_report.write_report(on, out, sweep=sweep, prefix="cosim")
    written += sim_report.write_report(off, out, prefix="cosim_g0")
    if safe.status == "solved":
        safe_run = sim.run(safe.trajectory(), params=params)
        summary["gravity_on_with_margin"] = dict(safe_run.summary(), body_margin_mm=margin)
        print(f"re-planned with body_margin {margin:g} mm, gravity on:", rounded(safe_run.summary()))
        written += sim_report.write_report(safe_run, out, prefix="cosim_margin", title=(
            f"Co-simulation, gravity on, planned with body_margin {margin:g} mm"))
    else:
        summary["gravity_on_with_margin"] = {"status": safe.status, "message": safe.message}
        print(f"re-plan with body_margin {margin:g} mm: {safe.status}: {safe.message}")
    (out / "cosim_summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    for p in written:
        print("wrote", p)
    print("wrote", out / "cosim_summary.json")
    return written


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "out", int(sys.argv[2]) if len(sys.argv) > 2 else 60)
