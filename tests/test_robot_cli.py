"""``hri-sim robot`` as a user runs it, against a stand-in Reachy Mini daemon
(tests/reachy_standin.py): its files, and bad input (an unreachable or wrong robot, a
robot that answers with an error, a face out of the head's range) as one line and exit
2 with the head left in the neutral pose; Ctrl-C and SIGTERM send it there too. Real
time: the sessions are a second or two long."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess

import pytest

from hri_sim.recording.reader import read_recording
from tests.cli import in_process, run_cli
from tests.processes import start, wait_gone
from tests.reachy_standin import StandIn

pytestmark = pytest.mark.slow


@pytest.fixture
def standin():
    server = StandIn()
    yield server
    server.close()


def closed_port() -> int:
    """A port on 127.0.0.1 where nothing listens."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def one_error_line(run) -> str:
    lines = run.stderr.strip().splitlines()
    errors = [line for line in lines if ": error:" in line]
    assert len(errors) == 1 and "Traceback" not in run.stderr, run.stderr
    return errors[0]


def test_a_session_writes_its_summary_recording_and_figure(standin, tmp_path):
    out = tmp_path / "robot"
    run = in_process("robot", "--url", standin.url, "--seconds", "2", "--seed", "7",
                     "--out", out, "--json")
    assert run.returncode == 0, run.stderr
    summary = json.loads(run.stdout)
    assert json.loads((out / "summary.json").read_text()) == summary
    assert summary["robot"] == "reachy-mini" and summary["perception"] == "synthetic"
    assert summary["robot_samples"] == 6 * 5 and summary["ended_early"] is None
    assert summary["physics_hz"] is None and summary["eyelids"] is None
    assert {p.name for p in out.iterdir()} >= {"summary.json", "robot.rrd", "session.png",
                                               "session.svg", "manifest.json"}
    recording = read_recording(out / "robot.rrd")
    assert len(recording.series["robot/head/measured_yaw"].steps) == 30
    assert len(recording.scalar("robot/gaze_commanded")) == 6
    assert standin.gotos[-1][:2] == (0.0, 0.0)


def test_an_unreachable_robot_is_one_line_and_exit_2(tmp_path):
    run = run_cli("robot", "--url", f"http://127.0.0.1:{closed_port()}", "--seconds", "1",
                  "--out", tmp_path / "out")
    assert run.returncode == 2
    assert "connection refused" in one_error_line(run)
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("url", ["127.0.0.1:8000", "ftp://robot", "http://"])
def test_a_url_that_is_not_a_robots_address_is_one_line_and_exit_2(url, tmp_path):
    run = in_process("robot", "--url", url, "--out", tmp_path / "out")
    assert run.returncode == 2
    assert "--url" in one_error_line(run)


def test_a_server_that_is_not_a_reachy_mini_is_one_line_and_exit_2(tmp_path):
    server = StandIn(status=None)
    try:
        run = in_process("robot", "--url", server.url, "--seconds", "1", "--out", tmp_path / "o")
    finally:
        server.close()
    assert run.returncode == 2
    assert "answered 404" in one_error_line(run)
    assert not server.targets and not (tmp_path / "o").exists()


def test_a_robot_that_answers_with_an_error_is_one_line_exit_2_and_the_head_neutral(tmp_path):
    server = StandIn(after_targets={3: "error"})
    try:
        run = in_process("robot", "--url", server.url, "--seconds", "5", "--policy", "never",
                         "--out", tmp_path / "o")
    finally:
        server.close()
    assert run.returncode == 2
    assert "answered 500" in one_error_line(run)
    assert server.gotos[-1][:2] == (0.0, 0.0) and len(server.gotos) == 2
    assert not (tmp_path / "o").exists()


def test_a_face_out_of_the_heads_range_is_one_line_exit_2_before_the_robot_moves(standin,
                                                                                  tmp_path):
    run = in_process("robot", "--url", standin.url, "--person-position", "0.2,0.6,0",
                     "--out", tmp_path / "o")
    assert run.returncode == 2
    assert "outside its limits" in one_error_line(run)
    assert not standin.targets and not standin.gotos and standin.reads == 0


@pytest.mark.parametrize("flag, value", [("--person-position", "0.6,0"),
                                         ("--person-position", "0.6,nan,0"),
                                         ("--perception", "camera:left"),
                                         ("--perception", "telepathy"),
                                         ("--camera-fov-deg", "40")])
def test_bad_flags_are_one_line_and_exit_2(standin, flag, value, tmp_path):
    run = in_process("robot", "--url", standin.url, flag, value, "--out", tmp_path / "o")
    assert run.returncode == 2
    assert run.stderr.count("\n") == 1 and "Traceback" not in run.stderr
    assert not standin.gotos


def test_a_robot_that_stops_answering_ends_the_session_and_keeps_its_files(tmp_path):
    server = StandIn(after_reads={40: "stop"})
    try:
        run = in_process("robot", "--url", server.url, "--seconds", "30", "--out", tmp_path / "o",
                         "--json")
    finally:
        server.close()
    assert run.returncode == 1, run.stderr
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert "stopped answering" in summary["ended_early"]
    assert "could not be sent to the neutral pose" in run.stderr
    recording = read_recording(tmp_path / "o" / "robot.rrd")
    steps = len(recording.scalar("robot/gaze_commanded"))
    assert recording.properties["session"]["control_steps"] == steps < 90


@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_ctrl_c_and_sigterm_send_the_head_to_the_neutral_pose(sig, code, tmp_path):
    """The stand-in signals the process at its 10th pose read (a cue, not a time)."""
    process = {}
    server = StandIn(after_reads={10: lambda: os.kill(process["pid"], sig)})
    try:
        proc = start("robot", "--url", server.url, "--seconds", "30", "--policy", "never",
                     "--out", str(tmp_path / "o"))
        process["pid"] = proc.pid
        _, err = proc.communicate(timeout=300)
        wait_gone({proc.pid})
    finally:
        server.close()
    assert proc.returncode == code, err.decode()
    assert server.targets, "the session had started"
    assert server.gotos[-1][:2] == (0.0, 0.0) and len(server.gotos) == 2
    assert not (tmp_path / "o").exists()


def test_the_wizard_at_the_terminal_tells_the_robot_the_persons_gaze(tmp_path):
    """Space bar presses on the session's stdin, written when the stand-in has had its
    20th, 25th and 30th pose reads (steps 4-6): the person reads as looking from then,
    and not before; the presses are counted, and there is no truth to score against."""
    process = {}

    def space():
        process["proc"].stdin.write(b" ")
        process["proc"].stdin.flush()

    server = StandIn(after_reads={n: space for n in (20, 25, 30)})
    try:
        proc = start("robot", "--url", server.url, "--seconds", "5", "--perception", "wizard",
                     "--out", str(tmp_path / "o"), "--json", stdin=subprocess.PIPE)
        process["proc"] = proc
        proc.wait(timeout=300)          # stdin kept open for the presses (not communicate)
        err = proc.stderr.read()        # a few lines: no progress bar without a terminal
        proc.stdin.close()
        proc.stderr.close()
        wait_gone({proc.pid})
    finally:
        server.close()
    assert proc.returncode == 0, err.decode()
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["perception"] == "wizard" and summary["wizard_presses"] == 3
    assert summary["perception_accuracy_same_step"] is None
    gaze = read_recording(tmp_path / "o" / "robot.rrd").scalar("human/gaze")
    assert not gaze[:4].any() and gaze.any()


def test_bench_robot_times_the_round_trips_and_the_settling(standin):
    """``hri-sim bench robot`` against the stand-in (its head halves the error on every
    pose read): every change settles; the head is sent to the neutral pose at the end."""
    run = run_cli("bench", "robot", "--url", standin.url, "--changes", "2")
    assert run.returncode == 0, run.stderr
    lines = run.stdout.splitlines()
    assert any(line.startswith("set_target round trip") and "n=200" in line for line in lines)
    assert any(line.startswith("head pose round trip") and "n=200" in line for line in lines)
    settled = [line for line in lines if line.startswith("20 deg change")]
    assert len(settled) == 4 and all("0/2 not settled" in line for line in settled), run.stdout
    assert standin.gotos[-1][:2] == (0.0, 0.0)


def test_bench_robot_refuses_an_unreachable_robot_in_one_line():
    run = run_cli("bench", "robot", "--url", f"http://127.0.0.1:{closed_port()}")
    assert run.returncode == 2
    assert "no answer" in one_error_line(run) and "connection refused" in run.stderr
