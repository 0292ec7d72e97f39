"""Closing the loop (the paper's Section 6, Fig. 14 and 16) without the hardware: plan Example 1,
time it, and stream the six cable-length commands every 50 ms to the controller emulator, which
answers with the motors' measured positions; then plot target vs measured for every cable and
the send-to-ack latency. The emulated motors are first-order followers (tau 30 ms) with rate and
acceleration limits, 10 um of encoder noise, and cable dl1_3 stalls for one second (6.5 to 7.5 s), like the
intervals of the paper's Fig. 16.

  stream_cables.png    target vs measured, all six cables (Fig. 16 style)
  stream_latency.png   histogram of the send-to-ack latency, beside the paper's 35 ms
  stream_log.csv       the streamer's log

With the real controller the same stream is one command: ccplan plan --stream /dev/ttyUSB0.

Usage: python examples/03_stream_emulator.py [OUT_DIR]   (default out/; headless: MPLBACKEND=Agg)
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
PAPER_DELAY_MS = 35.0


def read_log(path):
    """The streamer's CSV log as a dict of columns (the trailer line starts with '#')."""
    data = np.genfromtxt(path, delimiter=",", names=True, comments="#", dtype=None, encoding="utf-8")
    return {name: data[name] for name in data.dtype.names}


def main(out):
    out.mkdir(parents=True, exist_ok=True)
    result = ccplan.plan(Q_INIT, Q_GOAL, seed=0)
    if not result.solved:
        sys.exit(f"planning failed: {result.message}")
    trajectory = result.trajectory()
    print(f"planned {result.path.shape[0]} waypoints; trajectory {trajectory.duration:.2f} s, "
          f"{trajectory.sample().shape[0]} commands every {trajectory.period} s")

    log = out / "stream_log.csv"
    with ccplan.Emulator(6, tau=0.03, noise=0.01, stall_cable=2, stall_from=6.5, stall_to=7.5) as emulator:
        report = ccplan.stream(trajectory, udp=emulator.udp, log=str(log), drain_periods=10)
    print(f"stream: {report.status}: {report.message}; acked {report.acked}, rejected {report.rejected_feedback}")
    jitter, latency = report.jitter, report.latency
    print(f"schedule jitter ms: median {jitter['median'] * 1e3:.3f}, p99 {jitter['p99'] * 1e3:.3f}, "
          f"max {jitter['max'] * 1e3:.3f}")
    print(f"send-to-ack latency ms: median {latency['median'] * 1e3:.3f}, p99 {latency['p99'] * 1e3:.3f}, "
          f"max {latency['max'] * 1e3:.3f} (the paper: under {PAPER_DELAY_MS:.0f} ms)")
    if not report.completed:
        sys.exit(1)

    columns = read_log(log)
    t = columns["t"]
    names = [n[len("target_"):] for n in columns if n.startswith("target_")]
    fig, axes = plt.subplots(2, 3, figsize=(13, 6.5), sharex=True)
    for ax, name in zip(axes.ravel(), names):
        ax.plot(t, columns["target_" + name], color="tab:blue", lw=1.6, label="target")
        ax.plot(t, columns["measured_" + name], color="tab:red", lw=1.0, ls="--", label="measured")
        segment, cable = name[2:].split("_")
        ax.set_title(rf"$\Delta l_{{{segment}}}^{{{cable}}}$")
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("t (s)")
    for ax in axes[:, 0]:
        ax.set_ylabel("cable length change (mm)")
    axes[0, 0].legend(loc="best")
    axes[0, 2].axvspan(6.5, 7.5, color="0.85", zorder=0)
    fig.suptitle("Example 1 streamed to the emulated controller every 50 ms: target vs measured (stall of dl1_3 shaded)")
    fig.tight_layout()
    fig.savefig(out / "stream_cables.png", dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.hist(np.asarray(report.latencies) * 1e3, bins=40, color="tab:blue")
    ax.axvline(PAPER_DELAY_MS, color="tab:red", ls="--", label=f"paper: < {PAPER_DELAY_MS:.0f} ms")
    ax.set_xlabel("send-to-ack latency (ms)")
    ax.set_ylabel("frames")
    ax.set_title(f"{len(report.latencies)} frames, median {latency['median'] * 1e3:.2f} ms, "
                 f"p99 {latency['p99'] * 1e3:.2f} ms")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "stream_latency.png", dpi=120)
    plt.close(fig)
    print(f"wrote {out}/stream_cables.png, {out}/stream_latency.png, {log}")


if __name__ == "__main__":
    main(pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "out"))
