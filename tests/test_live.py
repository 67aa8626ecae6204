"""Live viewing: a session streamed to a real Rerun gRPC receiver (the `rerun` binary
this environment installed, saving what arrives), Rerun's script flags, the pace of a
live session (an injected clock), and the bad input of the viewer flags."""

from __future__ import annotations

import contextlib
import json
import os
import re
import signal
import socket
import subprocess
import urllib.request
import warnings
from pathlib import Path

import numpy as np
import pytest
import rerun as rr
import rerun.chunk as rrc

from controllers.errors import InvalidInput
from hri_sim.commands.inspect import inspect_recording
from hri_sim.infra.progress import rerun_binary
from hri_sim.recording.pacing import Pacer
from hri_sim.recording.reader import read_recording, recording_ids
from tests import processes
from tests.cli import run_cli as hri_sim
from tests.file_events import FolderWatch
from tests.processes import read_until

#: Real processes, physics or long solves: left out by `make test-fast`.
pytestmark = pytest.mark.slow

#: The `rerun` binary itself, not the Python wrapper beside the venv's Python: a
#: receiver is stopped by its PID, and the wrapper would leave the binary running.
RERUN = rerun_binary()
#: A last-resort bound for a receiver that never writes the session's end (a broken
#: stream); a working one has it as soon as the session's process is done.
RECEIVER_TIMEOUT_S = 120
#: A last-resort bound for a run that must end by itself (one waiting out its viewer
#: takes CLOSE_TIMEOUT_S more): a guard against a hang, which then fails the test, not
#: a timing.
RUN_GUARD_S = 300


def free_port() -> int:
    """A port nothing listens on (the system's pick of a free one, released)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def free_ports(n: int) -> list[int]:
    """``n`` different ports nothing listens on (the system's picks, held together while
    picked, then released)."""
    with contextlib.ExitStack() as held:
        sockets = [held.enter_context(socket.socket()) for _ in range(n)]
        for s in sockets:
            s.bind(("127.0.0.1", 0))
        return [s.getsockname()[1] for s in sockets]


def listen_addresses(port: int) -> set[str]:
    """The IPv4 addresses something listens on at TCP ``port`` (/proc/net/tcp: the local
    address as little-endian hex, state 0A for LISTEN)."""
    found = set()
    for line in Path("/proc/net/tcp").read_text().splitlines()[1:]:
        local, state = line.split()[1], line.split()[3]
        address, hex_port = local.split(":")
        if state == "0A" and int(hex_port, 16) == port:
            found.add(socket.inet_ntoa(bytes.fromhex(address)[::-1]))
    return found


def command_line(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
    except OSError:
        return ""




@pytest.fixture
def receiver(tmp_path):
    """`rerun --port P --save FILE`: a headless gRPC server that writes what arrives;
    yields (URL, the file, a function that stops it and returns once the file is whole)."""
    port, saved = free_port(), tmp_path / "received.rrd"
    # It says when it listens in its log, which importing hri_sim turns off (RUST_LOG).
    proc = subprocess.Popen([RERUN, "--port", str(port), "--save", str(saved)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            start_new_session=True, env={**os.environ, "RUST_LOG": "info"})
    read_until(proc, r"Listening for gRPC connections")       # ready: it said so

    watch = FolderWatch(saved.parent)        # set before anything can be sent

    def stop(last: str = "complete", recordings: int = 1) -> Path:
        """Once the file holds ``recordings`` recordings, each with its run's last message
        (the property ``last``), stop the receiver (it closes the file and exits); the
        file is looked at each time the receiver writes to it."""
        while not holds_the_end(saved, last, recordings):
            assert proc.poll() is None, proc.stderr.read().decode(errors="replace")
            assert watch.wait(RECEIVER_TIMEOUT_S), "the receiver never got the session's end"
        proc.send_signal(signal.SIGTERM)     # SIGINT is ignored where a shell backgrounds the tests
        proc.wait(timeout=RECEIVER_TIMEOUT_S)
        return saved

    try:
        yield f"rerun+http://127.0.0.1:{port}/proxy", saved, stop
    finally:
        watch.close()
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def holds_the_end(saved: Path, last: str, recordings: int = 1) -> bool:
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ids = recording_ids(saved)
            return len(ids) >= recordings and all(
                last in read_recording(saved, require_complete=False, recording_id=rid).properties
                for rid in ids)
    except InvalidInput:                       # still being written: a message cut short
        return False


def received_recording(saved: Path):
    with warnings.catch_warnings():                 # a receiver's file has no footer
        warnings.simplefilter("ignore")
        return read_recording(saved), inspect_recording(saved)


def test_a_session_streams_to_a_live_receiver_and_still_saves_its_file(tmp_path, receiver):
    url, saved, stop = receiver
    out = tmp_path / "out"
    run = hri_sim("session", "--seconds", "3", "--no-render", "--out", str(out),
                  "--connect", url, "--as-fast-as-possible")
    assert run.returncode == 0, run.stderr
    assert f"streaming live to {url}" in run.stderr
    # The sender has closed its stream (flushed to the receiver) before it exited.
    contents, inspected = received_recording(stop())
    summary = json.loads((out / "summary.json").read_text())
    for key, value in inspected["summary"].items():
        if isinstance(value, float):
            assert value == pytest.approx(summary[key], abs=1e-9), key
    saved_file = read_recording(out / "session.rrd")
    assert contents.entities == saved_file.entities      # signals, poses, joints, scene
    for path in ("interaction/connection", "human/gaze", "robot/eye_contact", "mpc/cost",
                 "robot/joints/left_eye_pan/q"):
        steps, values = contents.steps_and_values(path)
        saved_steps, saved_values = saved_file.steps_and_values(path)
        np.testing.assert_array_equal(steps, saved_steps)
        np.testing.assert_array_equal(values, saved_values)
    assert contents.properties["complete"]


def test_an_assist_run_streams_to_a_live_receiver(tmp_path, receiver):
    from hri_sim.assist.inspect import read_scalars
    url, saved, stop = receiver
    out = tmp_path / "out"
    run = hri_sim("assist", "--case", "a", "--seconds", "2", "--out", str(out), "--connect", url,
                  "--as-fast-as-possible")
    assert run.returncode == 0, run.stderr
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        received = read_scalars(stop(last="summary"))
    kept = read_scalars(out / "assist.rrd")
    assert set(received) == set(kept)
    for entity in kept:
        np.testing.assert_array_equal(received[entity][0], kept[entity][0])
        np.testing.assert_array_equal(received[entity][1], kept[entity][1])


def _always_due(live_file, recording_id: str):
    """A live stream into live_file whose clock always says the next send is due (each
    reading a second later than the last): what leaves when shows in the file's chunks."""
    from hri_sim.recording.live import LiveStream
    stream = rr.RecordingStream("hri-sim", recording_id=recording_id)
    stream.set_sinks(rr.FileSink(str(live_file)))
    ticks = iter(range(10 ** 6))
    return LiveStream(rec=stream, where=["a file"], clock=lambda: float(next(ticks)),
                      interval_s=1.0)


def test_the_live_stream_gets_each_steps_rows_as_the_step_ends(tmp_path):
    """A clock that always says the send is due: every control step's signals leave
    in their own chunk, in step order, before the next step's frames."""
    from hri_sim.recording.recorder import RecordingOptions, SessionRecorder
    from hri_sim.session import SessionConfig, run_session
    live_file = tmp_path / "live.rrd"
    live = _always_due(live_file, "live-test")
    recorder = SessionRecorder(tmp_path / "session.rrd",
                               RecordingOptions(render=True, width=64, height=48,
                                                render_workers=0), live=live)
    config = SessionConfig(seconds=2.0)
    result = run_session(config, recorder=recorder)
    order = [(c.entity_path.lstrip("/"), c.to_record_batch())
             for c in rrc.RrdReader(live_file).stream()]
    rows = [batch.column("step").to_pylist() for path, batch in order      # not the
            if path == "interaction/connection" and "step" in batch.schema.names]  # style
    assert rows == [[k] for k in range(config.control_steps)]
    # Step k's signals are sent before the frames of the steps after it are logged.
    first = next(i for i, (p, b) in enumerate(order)
                 if p == "interaction/connection" and "step" in b.schema.names)
    later_frames = [i for i, (p, b) in enumerate(order) if p == "cameras/scene/video"
                    and "step" in b.schema.names and b.column("step").to_pylist()[0] >= 2]
    assert later_frames and first < min(later_frames)
    assert read_recording(live_file).scalar("interaction/connection") == pytest.approx(
        result.signals.x[:, 0], abs=0)


def test_the_camera_perceivers_frames_and_series_stream_as_each_step_ends(tmp_path):
    """A clock that always says the send is due: the frame the perceiver decided from at
    step k, and its series' row k, leave with step k's signals, before step k+1's; the
    file holds the same frames and series (logged at the end, as before)."""
    from hri_sim.recording.recorder import RecordingOptions, SessionRecorder
    from hri_sim.session import SessionConfig, run_session
    live_file = tmp_path / "live.rrd"
    live = _always_due(live_file, "live-camera-test")
    recorder = SessionRecorder(tmp_path / "session.rrd", RecordingOptions(render=False), live=live)
    config = SessionConfig(seconds=2.0, seed=2, perception="camera")
    result = run_session(config, recorder=recorder)
    K = config.control_steps
    order = [(c.entity_path.lstrip("/"), c.to_record_batch())
             for c in rrc.RrdReader(live_file).stream()]

    def chunks(path):
        """(position in the stream, steps) of each chunk of ``path`` with a step."""
        return [(i, b.column("step").to_pylist()) for i, (p, b) in enumerate(order)
                if p == path and "step" in b.schema.names]
    frames, found = chunks("cameras/perception/image"), chunks("perception/face_found")
    connection = chunks("interaction/connection")
    assert [steps for _, steps in frames] == [[k] for k in range(K)]
    assert [steps for _, steps in found] == [[k] for k in range(K)]
    for k in range(K - 1):       # step k's frame and row: before step k+1's signals
        assert frames[k][0] < connection[k + 1][0] and found[k][0] < connection[k + 1][0]
    end = next(i for i, (p, _) in enumerate(order) if p == "__properties/complete")
    assert frames[-1][0] < end
    live_contents, saved = read_recording(live_file), read_recording(tmp_path / "session.rrd")
    assert live_contents.images == saved.images == {"perception": K}
    for path in ("perception/face_found", "perception/facing_deg", "interaction/connection"):
        np.testing.assert_array_equal(live_contents.scalar(path), saved.scalar(path))
    assert live_contents.properties["perception"] == saved.properties["perception"]
    summary = result.summary()
    for key, value in inspect_recording(tmp_path / "session.rrd")["summary"].items():
        if isinstance(value, float):
            assert value == pytest.approx(summary[key], abs=1e-9, nan_ok=True), key


def test_a_studys_recorded_sessions_stream_live_each_its_own_recording(tmp_path, receiver):
    """Two participants on two workers, both recorded: each session reaches the one
    receiver as a recording of its own, named, with the content of its file in
    DIR/recordings; --save gathers the same recordings into one file."""
    url, saved, stop = receiver
    out, gathered = tmp_path / "study", tmp_path / "all.rrd"
    run = hri_sim("study", "--participants", "2", "--seconds", "3-3", "--workers", "2",
                  "--quiet", "--record", "all", "--out", str(out), "--connect", url,
                  "--save", str(gathered))
    assert run.returncode == 0, run.stderr
    assert f"streaming the recorded sessions live to {url}" in run.stderr
    received = stop(recordings=2)
    files = sorted((out / "recordings").glob("*.rrd"))
    assert len(files) == 2 and len(recording_ids(received)) == 2
    rows = {json.loads(p.read_text())["participant"]: json.loads(p.read_text())
            for p in (out / "participants").glob("*.json")}
    for f in files:
        kept = read_recording(f)
        participant, condition = f.stem.split("-", 1)
        assert kept.name == f"{participant} {condition}, policy mpc, perception truth"
        for copy in (received, gathered):
            with warnings.catch_warnings():             # a receiver's file has no footer
                warnings.simplefilter("ignore")
                other = read_recording(copy, recording_id=kept.recording_id)
            assert other.name == kept.name and other.entities == kept.entities
            assert other.images == kept.images and other.images["scene"] > 0
            assert set(other.series) == set(kept.series)
            for path in kept.series:
                steps, values = other.series[path].ordered()
                kept_steps, kept_values = kept.series[path].ordered()
                np.testing.assert_array_equal(steps, kept_steps)
                np.testing.assert_array_equal(np.array(values, dtype=float),
                                              np.array(kept_values, dtype=float))
            assert other.properties == kept.properties
        # The statistics recomputed from the gathered file: the participant's row.
        summary = inspect_recording(gathered, recording_id=kept.recording_id)["summary"]
        compared = [key for key, value in summary.items()
                    if isinstance(value, float) and key in rows[participant]]
        assert {"final_connection", "robot_eye_contact_realised", "realised_cost"} <= set(compared)
        for key in compared:
            assert summary[key] == pytest.approx(rows[participant][key], abs=1e-9), key
    # inspect asks which of the gathered recordings, and reads the one it is given.
    ambiguous = hri_sim("inspect", str(gathered))
    # Two sessions and the study's overview (tests/test_study_overview.py).
    assert ambiguous.returncode == 2 and "holds 3 recordings" in ambiguous.stderr
    assert "--recording ID" in ambiguous.stderr and len(ambiguous.stderr.splitlines()) == 1
    named = hri_sim("inspect", str(gathered), "--recording", kept.recording_id, "--json")
    assert named.returncode == 0, named.stderr
    assert json.loads(named.stdout)["summary"] == inspect_recording(f)["summary"]


def test_a_study_with_connect_to_nothing_listening_says_so_once_and_records(tmp_path):
    url = f"rerun+http://127.0.0.1:{free_port()}/proxy"
    out = tmp_path / "study"
    run = hri_sim("study", "--participants", "2", "--seconds", "1-1", "--workers", "2",
                  "--kinematic", "--quiet", "--record", "all", "--out", str(out), "--connect", url)
    assert run.returncode == 0, run.stderr
    lines = [line for line in run.stderr.splitlines() if "nothing listens" in line]
    assert len(lines) == 1 and url in lines[0], run.stderr
    assert "Traceback" not in run.stderr
    assert len(list((out / "recordings").glob("*.rrd"))) == 2


@pytest.mark.parametrize("flags, message", [
    (["--connect"], "--connect: acts on the study's recorded sessions; add --record"),
    (["--spawn"], "--spawn: acts on the study's recorded sessions"),
    (["--save", "all.rrd"], "--save: acts on the study's recorded sessions"),
    (["--realtime"], "--realtime: acts on the study's recorded sessions"),
    (["--record", "all", "--save", "all.txt"], "expected a .rrd file name"),
    (["--record", "all", "--save", "missing/all.rrd"], "does not exist"),
    (["--record", "all", "--spawn", "--headless"], "--headless"),
    (["--record", "all", "--connect", "http://127.0.0.1:9876"], "expected a Rerun URL"),
    (["--port", "9000"], "--port: acts on the study's recorded sessions"),
    (["--web-port", "9000"], "--web-port: acts on the study's recorded sessions"),
    (["--bind", "0.0.0.0"], "--bind: acts on the study's recorded sessions"),
    (["--record", "all", "--bind", "0.0.0.0"], "--bind: sets where --serve's server"),
])
def test_a_studys_viewer_flags_are_checked_before_any_work(tmp_path, flags, message):
    flags = [str(tmp_path / f) if f.endswith((".rrd", ".txt")) else f for f in flags]
    out = tmp_path / "study"
    run = hri_sim("study", "--participants", "2", "--seconds", "1-1", "--kinematic",
                  "--quiet", "--out", str(out), *flags)
    assert run.returncode == 2
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], run.stderr
    assert not out.exists() and run.stdout == ""


def test_connect_to_nothing_listening_says_so_once_and_still_saves(tmp_path):
    url = f"rerun+http://127.0.0.1:{free_port()}/proxy"
    out = tmp_path / "out"
    run = hri_sim("session", "--seconds", "1", "--kinematic", "--out", str(out), "--connect", url)
    assert run.returncode == 0, run.stderr
    warnings_ = [line for line in run.stderr.splitlines() if "nothing listens" in line]
    assert len(warnings_) == 1 and url in warnings_[0]
    assert "Traceback" not in run.stderr and "ERROR" not in run.stderr
    assert inspect_recording(out / "session.rrd")["summary"]["seconds"] == 1.0


@pytest.fixture
def silent_listener():
    """An address that takes TCP connections (the kernel completes them into a listening
    socket the test holds) and never answers them: not a Rerun viewer. Yields its URL."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen(64)
        yield f"rerun+http://127.0.0.1:{s.getsockname()[1]}/proxy"


@pytest.fixture
def hung_viewer():
    """An address that answers HTTP/2's opening handshake (its SETTINGS frame, a gRPC
    server's first answer, so it passes for a viewer) and then nothing, never reading what
    is sent: a viewer that hung once it had taken the connection. A thread of the test
    serves it; closing the socket ends it. Yields its URL."""
    import threading
    server, taken = socket.socket(), []
    server.bind(("127.0.0.1", 0))
    server.listen(64)

    def serve():
        while True:
            try:
                conn, _ = server.accept()
            except OSError:                 # closed: the test is over
                return
            taken.append(conn)
            conn.recv(65536)                # the client's preface
            conn.sendall(bytes([0, 0, 0, 4, 0, 0, 0, 0, 0]))   # SETTINGS, then silence

    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    try:
        yield f"rerun+http://127.0.0.1:{server.getsockname()[1]}/proxy"
    finally:
        server.shutdown(socket.SHUT_RDWR)
        server.close()
        thread.join()
        for conn in taken:
            conn.close()


@contextlib.contextmanager
def running(*args: str):
    """``hri-sim ARGS`` started in its own process group (tests.processes.start); if the
    test leaves it running (an assertion failed first), the group is killed by its PID."""
    proc = processes.start(*args)
    try:
        yield proc
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


def ended(proc: subprocess.Popen, seen: str = "") -> tuple[int, str]:
    """Wait on the process itself until it exits, then read the rest of its stderr up to
    its end (both guarded: a process still running after RUN_GUARD_S is killed by its
    PID, and a stderr that some process below it keeps open fails the test); its exit
    code and stderr (``seen``: what was read of it before)."""
    import select
    if processes.wait_gone({proc.pid}, RUN_GUARD_S):
        pytest.fail(f"still running after {RUN_GUARD_S} s: {seen}")     # (killed by running)
    code, rest, fd = proc.wait(), b"", proc.stderr.fileno()
    while True:
        ready, _, _ = select.select([fd], [], [], RUN_GUARD_S)
        assert ready, f"a process it started still holds its stderr: {seen}{rest.decode()}"
        chunk = os.read(fd, 65536)
        if not chunk:
            return code, seen + rest.decode(errors="replace")
        rest += chunk


def leftovers(folder: Path) -> list[str]:
    """Temporary names below ``folder``: staging folders and partial recordings."""
    return [str(p.relative_to(folder)) for p in folder.rglob("*")
            if ".staging-" in p.name or p.name.endswith(".partial")]


def test_connect_to_a_listener_that_never_answers_says_so_once_and_saves(tmp_path,
                                                                         silent_listener):
    url, out = silent_listener, tmp_path / "out"
    with running("session", "--seconds", "1", "--kinematic", "--out", str(out),
                 "--connect", url) as proc:
        code, err = ended(proc)
    assert code == 0, err
    said = [line for line in err.splitlines() if url in line]
    assert len(said) == 1 and "is not a Rerun viewer or server" in said[0], err
    assert "does not answer" in said[0] and "streaming live" not in err
    assert inspect_recording(out / "session.rrd")["summary"]["seconds"] == 1.0
    assert (out / "summary.json").is_file() and leftovers(tmp_path) == []


def test_a_study_with_connect_to_a_listener_that_never_answers_records_every_session(
        tmp_path, silent_listener):
    url, out = silent_listener, tmp_path / "study"
    with running("study", "--participants", "2", "--seconds", "1-1", "--workers", "2",
                 "--kinematic", "--quiet", "--record", "all", "--out", str(out),
                 "--connect", url) as proc:
        code, err = ended(proc)
    assert code == 0, err
    said = [line for line in err.splitlines() if url in line]
    assert len(said) == 1 and "is not a Rerun viewer or server" in said[0], err
    assert len(list((out / "recordings").glob("*.rrd"))) == 2
    assert len(list((out / "participants").glob("*.json"))) == 2 and leftovers(tmp_path) == []


def test_a_viewer_that_stops_answering_is_waited_for_a_bounded_time_and_the_session_saves(
        tmp_path, hung_viewer):
    from hri_sim.recording.live import CLOSE_TIMEOUT_S
    out = tmp_path / "out"
    with running("session", "--seconds", "1", "--kinematic", "--out", str(out),
                 "--connect", hung_viewer, "--as-fast-as-possible") as proc:
        code, err = ended(proc)
    assert code == 0, err
    assert f"streaming live to {hung_viewer}" in err
    assert f"waiting for it at most {CLOSE_TIMEOUT_S:g} s" in err
    assert (f"did not take the whole session (it had not taken the rest after "
            f"{CLOSE_TIMEOUT_S:g} s)") in err
    assert "Traceback" not in err
    assert inspect_recording(out / "session.rrd")["summary"]["seconds"] == 1.0
    assert (out / "summary.json").is_file() and leftovers(tmp_path) == []


def test_sigterm_while_a_session_waits_for_a_hung_viewer_stops_it_cleanly(tmp_path, hung_viewer):
    out = tmp_path / "out"
    with running("session", "--seconds", "1", "--kinematic", "--out", str(out),
                 "--connect", hung_viewer, "--as-fast-as-possible") as proc:
        seen = read_until(proc, r"waiting for it at most", guard_s=RUN_GUARD_S)
        os.kill(proc.pid, signal.SIGTERM)
        code, err = ended(proc, seen)
    assert code == 143, err
    assert err.endswith("hri-sim session: terminated\n"), err
    assert list(tmp_path.iterdir()) == []          # no staging, no partial, no output


def test_a_studys_workers_wait_for_a_hung_viewer_a_bounded_time_and_record(tmp_path,
                                                                        hung_viewer):
    from hri_sim.recording.live import CLOSE_TIMEOUT_S
    out = tmp_path / "study"
    with running("study", "--participants", "2", "--seconds", "1-1", "--workers", "2",
                 "--kinematic", "--quiet", "--record", "all", "--out", str(out),
                 "--connect", hung_viewer) as proc:
        code, err = ended(proc)
    assert code == 0, err
    gave_up = [line for line in err.splitlines()
               if f"it had not taken the rest after {CLOSE_TIMEOUT_S:g} s" in line]
    assert len(gave_up) == 2 and "Traceback" not in err, err      # one a session
    assert len(list((out / "recordings").glob("*.rrd"))) == 2
    assert len(list((out / "participants").glob("*.json"))) == 2 and leftovers(tmp_path) == []


def test_sigterm_while_a_studys_workers_wait_for_a_hung_viewer_stops_it_cleanly(tmp_path,
                                                                             hung_viewer):
    out = tmp_path / "study"
    with running("study", "--participants", "2", "--seconds", "1-1", "--workers", "2",
                 "--kinematic", "--quiet", "--record", "all", "--out", str(out),
                 "--connect", hung_viewer) as proc:
        seen = read_until(proc, r"waiting for it at most", guard_s=RUN_GUARD_S)
        workers = processes.descendants(proc.pid)
        os.kill(proc.pid, signal.SIGTERM)
        code, err = ended(proc, seen)
    assert code == 143, err
    assert err.endswith("hri-sim study: terminated\n"), err
    assert processes.wait_gone(workers, RUN_GUARD_S) == set(), "workers outlived the study"
    assert leftovers(tmp_path) == []
    # A session stopped while it waited saved nothing: each row has its recording.
    rows = {p.stem for p in (out / "participants").glob("*.json")}
    recorded = {p.stem.split("-", 1)[0] for p in (out / "recordings").glob("*.rrd")}
    assert rows == recorded


#: The shortest runs of the commands that serve (a study records its sessions).
SERVING_RUNS = {
    "session": ["session", "--seconds", "1", "--kinematic"],
    "study": ["study", "--participants", "2", "--seconds", "1-1", "--kinematic", "--quiet",
              "--record", "all"],
}


@pytest.mark.parametrize("command", sorted(SERVING_RUNS))
@pytest.mark.parametrize("taken", ["port", "web-port"])
def test_serve_on_a_taken_port_is_one_line_and_exit_2_before_any_work(tmp_path, command, taken):
    """A port another process listens on (a socket the test holds: a second --serve, say)
    is said in one line, exit 2, before anything starts or is written."""
    out = tmp_path / "out"
    with socket.socket() as held:
        held.bind(("127.0.0.1", 0))
        held.listen(4)
        ports = dict(zip(("port", "web-port"), free_ports(2)))
        ports[taken] = held.getsockname()[1]
        with running(*SERVING_RUNS[command], "--out", str(out), "--serve", "--headless",
                     "--port", str(ports["port"]), "--web-port", str(ports["web-port"])) as proc:
            code, err = ended(proc)
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert f"port {ports[taken]} on 127.0.0.1 is taken" in lines[0], err
    assert f"give another with --{taken} N" in lines[0], err
    assert not out.exists() and leftovers(tmp_path) == []


@pytest.mark.parametrize("bind, listening_on", [(None, "127.0.0.1"), ("0.0.0.0", "0.0.0.0")],
                         ids=["default", "every-interface"])
def test_serve_listens_on_this_machine_only_unless_bind_opens_it(tmp_path, bind, listening_on):
    """The gRPC server and its web viewer listen on 127.0.0.1 (--bind ADDR: on ADDR), on
    the ports asked for; the server answers as a gRPC server, the web viewer serves its
    page, whose address (connecting to the server) the run names; SIGTERM ends the
    serving (exit 0: the run was done) and its web viewer process with it."""
    from hri_sim.recording.live import answers_http2
    grpc, web = free_ports(2)
    out = tmp_path / "out"
    with running(*SERVING_RUNS["session"], "--out", str(out), "--serve", "--headless",
                 "--port", str(grpc), "--web-port", str(web),
                 *(["--bind", bind] if bind else [])) as proc:
        seen = read_until(proc, r"Ctrl-C to stop", guard_s=RUN_GUARD_S)
        assert listen_addresses(grpc) == {listening_on}, seen
        assert listen_addresses(web) == {listening_on}, seen
        assert answers_http2("127.0.0.1", grpc) is None
        page = re.search(r"serving the recording at \S+, in a browser at (\S+);", seen)[1]
        assert page.startswith(f"http://127.0.0.1:{web}")
        assert f"url=rerun%2Bhttp%3A%2F%2F127%2E0%2E0%2E1%3A{grpc}%2Fproxy" in page
        with urllib.request.urlopen(f"http://127.0.0.1:{web}/") as response:
            assert response.status == 200 and b"Rerun" in response.read()
        below = processes.descendants(proc.pid)
        assert len([pid for pid in below if "--serve-web" in command_line(pid)]) == 1
        os.kill(proc.pid, signal.SIGTERM)
        code, err = ended(proc, seen)
    assert code == 0, err
    assert processes.wait_gone(below, RUN_GUARD_S) == set(), "the web viewer outlived the run"
    assert listen_addresses(grpc) == listen_addresses(web) == set()
    assert inspect_recording(out / "session.rrd")["summary"]["seconds"] == 1.0


@pytest.mark.parametrize("save, message", [
    ("missing/folder/session.rrd", "does not exist"),
    ("/sys/session.rrd", "cannot be written"),       # read-only, even for root
])
def test_save_into_a_folder_that_cannot_take_it_fails_before_any_work(tmp_path, save, message):
    out = tmp_path / "out"
    target = save if save.startswith("/") else str(tmp_path / save)
    run = hri_sim("session", "--seconds", "1", "--kinematic", "--out", str(out), "--save", target)
    assert run.returncode == 2
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0] and "--save" in lines[0], run.stderr
    assert not out.exists() and run.stdout == ""


def test_save_puts_the_recording_where_it_is_asked(tmp_path):
    out, elsewhere = tmp_path / "out", tmp_path / "recordings" / "mine.rrd"
    elsewhere.parent.mkdir()
    run = hri_sim("session", "--seconds", "1", "--kinematic", "--out", str(out),
                  "--save", str(elsewhere))
    assert run.returncode == 0, run.stderr
    assert not (out / "session.rrd").exists() and str(elsewhere) in run.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert inspect_recording(elsewhere)["summary"]["final_connection"] == pytest.approx(
        summary["final_connection"], abs=1e-9)
    assert [p.name for p in elsewhere.parent.iterdir()] == ["mine.rrd"]   # no leftovers


def test_session_takes_rerun_s_standard_script_flags():
    """Every flag rr.script_add_args gives a Rerun script (bar --stdout: stdout carries
    the result here) asks session, assist and study --record for what it asks a Rerun
    script, and so do the `rerun` viewer's spellings: the request has exactly the fields
    they set, the others at their defaults."""
    import argparse

    from hri_sim.cli import build_parser
    from hri_sim.commands.viewer_options import viewer_request
    from hri_sim.recording.live import DEFAULT_URL, ViewerRequest
    theirs = argparse.ArgumentParser()
    rr.script_add_args(theirs)
    flags = {s for a in theirs._actions for s in a.option_strings} - {"-h", "--help", "--stdout"}
    url = "rerun+http://h:1/proxy"
    asks = {                                # flag: (its value, the request it makes)
        "--headless": ([], ViewerRequest(headless=True)),
        "--connect": ([], ViewerRequest(connect=DEFAULT_URL)),
        "--serve": ([], ViewerRequest(serve=True)),
        "--url": ([url], ViewerRequest(connect=url)),
        "--save": (["x.rrd"], ViewerRequest()),          # the file: args.save, below
    }
    assert flags == set(asks), "rerun's script flags changed: say what each asks for"
    for command in (["session"], ["assist", "--case", "a"], ["study", "--record", "all"]):
        parser = build_parser(command[0])
        for flag, (value, request) in asks.items():
            args = parser.parse_args([*command, flag, *value])
            assert viewer_request(args) == request, (command, flag)
        assert parser.parse_args([*command, "--save", "x.rrd"]).save == Path("x.rrd")
    theirs_too = [                          # the viewer's spellings, the pace, the ports
        (["--spawn"], ViewerRequest(spawn=True)),
        (["--serve-web"], ViewerRequest(serve=True)),
        (["--connect", url], ViewerRequest(connect=url)),
        (["--connect", "--url", url], ViewerRequest(connect=url)),
        (["--realtime"], ViewerRequest(realtime=True)),
        (["--as-fast-as-possible"], ViewerRequest(realtime=False)),
        (["--spawn", "--port", "9000"], ViewerRequest(spawn=True, port=9000)),
        (["--serve", "--port", "9000", "--web-viewer-port", "9001", "--bind", "0.0.0.0"],
         ViewerRequest(serve=True, port=9000, web_port=9001, bind="0.0.0.0")),
        (["--serve", "--headless", "--web-port", "9002", "--bind", "::1"],
         ViewerRequest(serve=True, headless=True, web_port=9002, bind="::1")),
    ]
    for flags_given, request in theirs_too:
        assert viewer_request(build_parser("session").parse_args(["session", *flags_given])) \
            == request, flags_given


@pytest.mark.parametrize("flags, attached, paced", [
    (["--connect"], True, True),                      # a viewer: paced by default
    (["--connect", "--as-fast-as-possible"], True, False),
    ([], False, False),                               # no viewer: as fast as possible
    (["--realtime"], False, True),
])
def test_a_live_session_is_paced_by_default_and_not_when_asked(flags, attached, paced):
    """The pacer the flags ask for really holds the session to the clock it is given (a
    clock that moves only when the pacer sleeps): each control step then waits its dt,
    and the run takes its simulated seconds of that clock; unpaced, nothing waits."""
    from hri_sim.cli import build_parser
    from hri_sim.commands.viewer_options import pacer_for, viewer_request
    from hri_sim.session import SessionConfig, run_session
    now, slept = [100.0], []

    def sleep(seconds: float) -> None:
        slept.append(seconds)
        now[0] += seconds
    request = viewer_request(build_parser("session").parse_args(["session", *flags]))
    pacer = pacer_for(request, object() if attached else None, clock=lambda: now[0], sleep=sleep)
    assert (pacer is not None) == paced
    config = SessionConfig(seconds=2.0, kinematic=True)
    result = run_session(config, pacer=pacer)
    if paced:
        assert slept == pytest.approx([result.signals.dt] * config.control_steps)
        assert now[0] - 100.0 == pytest.approx(config.seconds)
    else:
        assert slept == [] and now[0] == 100.0


def test_the_pacer_holds_each_step_to_its_simulated_time():
    now, slept = [100.0], []

    def sleep(s):
        slept.append(s)
        now[0] += s
    pacer = Pacer(clock=lambda: now[0], sleep=sleep)
    pacer.wait_until(0.0)
    now[0] += 0.1                                     # the step took 0.1 s of wall time
    assert pacer.wait_until(1 / 3) == pytest.approx(1 / 3 - 0.1)
    now[0] += 0.5                                     # a slow step: late by 1/6 s
    assert pacer.wait_until(2 / 3) == 0.0
    now[0] += 0.1                                     # re-anchored at the late step
    assert pacer.wait_until(1.0) == pytest.approx(1 / 3 - 0.1)
    assert len(slept) == 2


@pytest.mark.parametrize("flags, message", [
    (["--connect", "http://127.0.0.1:9876"], "expected a Rerun URL"),
    (["--spawn", "--headless"], "--headless"),
    (["--connect", "rerun+http://a:1/proxy", "--url", "rerun+http://b:2/proxy"], "two addresses"),
    (["--realtime", "--as-fast-as-possible"], "not allowed with"),
    (["--bind", "0.0.0.0"], "--bind: sets where --serve's server and web viewer listen; add --serve"),
    (["--web-port", "9000"], "--web-port: the port of --serve's web viewer; add --serve"),
    (["--port", "9000"], "--port: the port of --serve's server or --spawn's viewer; add one"),
    (["--serve", "--bind", "localhost"], "--bind localhost: expected an IP address"),
    (["--serve", "--port", "70000"], "expected 1..65535, got 70000"),
    (["--serve", "--port", "9000", "--web-port", "9000"], "cannot share port 9000"),
])
def test_viewer_flags_that_contradict_or_do_not_parse_are_one_line(tmp_path, flags, message):
    run = hri_sim("session", "--seconds", "1", "--kinematic", "--out", str(tmp_path / "o"), *flags)
    assert run.returncode == 2
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], run.stderr
    assert not (tmp_path / "o").exists()
