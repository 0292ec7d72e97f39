"""Robot files, robot= as a path or dict, and ccplan.stream against the in-process emulator."""

import math

import numpy as np
import pytest

import ccplan
from conftest import EXAMPLE1_START, REPO

ROBOTS = REPO / "robots"


def test_load_robot_prototype_file_matches_the_prototype():
    d = ccplan.load_robot(str(ROBOTS / "prototype.json"))
    assert d.name == "prototype"
    np.testing.assert_allclose(ccplan.cable_changes(EXAMPLE1_START, robot=d.robot), ccplan.cable_changes(EXAMPLE1_START), atol=1e-12)


def test_robot_argument_takes_a_path_or_a_dict():
    by_path = ccplan.cable_changes(EXAMPLE1_START, robot=ROBOTS / "four_cable.json")
    assert by_path.shape == (8,)
    by_dict = ccplan.cable_changes(EXAMPLE1_START, robot={"cables_per_segment": 4, "segments": [
        {"bending_length": 173, "rigid_length": 18}, {"bending_length": 101, "rigid_length": 12}]})
    np.testing.assert_allclose(by_path, by_dict, atol=1e-12)
    # IK1 by hand for cable dl1_1 (hole at 0 deg, segment 1 only).
    assert by_path[0] == pytest.approx(-7.25 * EXAMPLE1_START[0] * math.cos(0 - EXAMPLE1_START[1]))
    with pytest.raises(TypeError):
        ccplan.cable_changes(EXAMPLE1_START, robot=42)


def test_bad_robot_file_names_the_json_path():
    with pytest.raises(ccplan.RobotFileError, match=r"segments\[1\]\.cable_radius: must be > 0 \(got 0\)"):
        ccplan.parse_robot({"segments": [{"bending_length": 1}, {"bending_length": 1, "cable_radius": 0}]})
    with pytest.raises(ValueError, match="cannot open the robot file"):
        ccplan.load_robot(str(ROBOTS / "no_such.json"))


def short_trajectory(period=0.01):
    return ccplan.trajectory(np.array([[0.4, 0.5, 0.4, 1.5], [0.45, 0.6, 0.45, 1.6]]), duration=0.8, period=period)


def test_stream_to_the_emulator_over_udp(tmp_path):
    traj = short_trajectory()
    log = tmp_path / "log.csv"
    with ccplan.Emulator(6, tau=0.02) as emulator:
        report = ccplan.stream(traj, udp=emulator.udp, log=str(log), handle_signals=False)
        emulator.stop()
        applied = emulator.frames_applied
    assert report.status == "completed", report.message
    rows = traj.sample().shape[0]
    assert report.rows_sent == rows and applied == rows + 1
    assert len(report.latencies) == rows + 1
    np.testing.assert_allclose(report.last_measured, traj.sample()[-1, 5:], atol=0.02)
    lines = log.read_text().splitlines()
    assert lines[-1] == "# stop,completed,all rows sent"
    assert sum(line.startswith("setpoint,") for line in lines) == rows


def test_stream_validates_before_sending(tmp_path):
    traj = short_trajectory(0.05)
    csv = tmp_path / "t.csv"
    traj.write_csv(str(csv))
    text = csv.read_text().splitlines()
    cells = text[3].split(",")
    cells[6] = "nan"
    text[3] = ",".join(cells)
    csv.write_text("\n".join(text) + "\n")
    with pytest.raises(ValueError, match="row 3, dl1_2: setpoint is not finite"):
        ccplan.stream(str(csv), dry_run=True)
    assert ccplan.stream(traj, dry_run=True) is None


def test_stream_bad_device_is_an_os_error():
    with pytest.raises(ccplan.LinkError, match="serial device /nonexistent/tty0: No such file"):
        ccplan.stream(short_trajectory(0.05), device="/nonexistent/tty0")
    with pytest.raises(OSError):
        ccplan.stream(short_trajectory(0.05), udp="127.0.0.1:99999")


def test_check_start_refuses_a_robot_away_from_the_first_row():
    traj = short_trajectory()
    first = traj.sample()[0, 5:]
    with ccplan.Emulator(6, initial_positions=[0.0] * 6) as emulator:
        report = ccplan.stream(traj, udp=emulator.udp, check_start=True, handle_signals=False)
    assert report.status == "setpoint_jump" and report.frames_sent == 0
    assert report.message.startswith("row 1, dl1_1: the controller is at 0.000000 mm")
    with ccplan.Emulator(6, initial_positions=list(first)) as emulator:
        report = ccplan.stream(traj, udp=emulator.udp, check_start=True, handle_signals=False)
    assert report.status == "completed", report.message
