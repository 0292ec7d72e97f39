"""Runs the numbered Python examples headless (as CI does) and checks their images."""

import os
import subprocess
import sys

import pytest

from conftest import REPO

EXAMPLES = sorted((REPO / "examples").glob("[0-9][0-9]_*.py"))
EXPECTED = {
    "01_plan_example1.py": ["example1_cross_section.png", "example1_3d.png", "example1_cspace.png",
                            "example1_slice.png", "example1_joints.png", "example1_cables.png",
                            "example1_tip.png", "example1_overview.png", "example1.gif", "example1_view.html"],
    "02_insulators.py": ["insulators_cross_section.png", "insulators_3d.png", "insulators_slice.png",
                         "insulators.gif", "insulators_view.html"],
    "03_stream_emulator.py": ["stream_cables.png", "stream_latency.png"],
    "04_cosim_example1.py": ["cosim_overview.png", "cosim_frames.png", "cosim_g0_overview.png"],
}
REQUIRES = {"04_cosim_example1.py": ["mujoco"]}


@pytest.mark.parametrize("example", EXAMPLES, ids=[e.name for e in EXAMPLES])
def test_example_runs_and_writes_non_empty_pngs(example, tmp_path):
    pytest.importorskip("matplotlib")
    pytest.importorskip("plotly")  # the examples write the HTML view too
    for module in REQUIRES.get(example.name, []):
        pytest.importorskip(module)  # an optional extra (pip install '.[sim]')
    env = dict(os.environ, MPLBACKEND="Agg")
    run = subprocess.run([sys.executable, str(example), str(tmp_path)], env=env, capture_output=True, text=True,
                         timeout=600)
    assert run.returncode == 0, run.stdout + run.stderr
    pngs = sorted(tmp_path.glob("*.png"))
    assert pngs, run.stdout
    for name in EXPECTED.get(example.name, []):
        assert (tmp_path / name).exists(), name
    for png in pngs:
        data = png.read_bytes()
        assert len(data) > 10_000 and data[:8] == b"\x89PNG\r\n\x1a\n", png.name
