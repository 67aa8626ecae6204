"""``hri-sim bench session``: wall time of whole sessions (median of several runs).

Without ``--render`` a session runs without a recorder (physics, control, MPC);
with it, the session records as ``hri-sim session`` does (three cameras, the 3D
scene, all signals) and the recording's size and ``inspect`` time are reported.

Physics sessions run with the compiled PD and, interleaved seed by seed so that
both see the same machine load, with the Python PD, the reference (``--pd both``,
the default without ``--render``); the ratio of the medians is reported. Besides
the wall time, each session's CPU time in this process is reported: on a shared
machine it varies far less with the other work running; with ``--render``, also
the render workers' CPU time (Linux: from /proc), so that the wall time on an idle
machine can be told: at least the session's CPU, and at least the sum over the
cores.

With ``--motion both``, each seed runs with the step and the human motion
(controllers.motion), interleaved, with one PD (compiled unless ``--pd python``),
and the human motion's cost is reported as the ratio of the medians; ``--motion
human`` runs every session with it.

With ``--connect`` (and ``--render``), each seed runs twice, interleaved: recorded
only, and recorded while streaming live (hri_sim.recording.live) to a Rerun gRPC receiver the
benchmark starts itself (the `rerun` this environment installed, ``--save``-ing what
arrives, as a viewer would take it in); both run as fast as possible (no pacing), and
the streamed session's realtime factor is reported against the recorded one's, with
the receiver's CPU time.
"""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path

import numpy as np

from hri_sim.bench.machine import describe_machine


PD_MODES = {"both": ("compiled", "python"), "compiled": ("compiled",), "python": ("python",)}


def run(seconds: float = 90.0, runs: int = 5, kinematic: bool = False, goal: str = "connection",
        render: bool = False, pd: str | None = None, out=print, perception: str = "truth",
        perception_camera: str = "shoulder", connect: bool = False, motion: str = "step",
        video: bool = True) -> dict:
    """pd: "both" (default without rendering), "compiled" (default with it) or "python";
    motion: "step", "human" or "both" (the two side by side).
    video: with ``render``, each camera an H.264 stream (the default), else JPEG images;
    the camera frames' own size is reported besides the file's."""
    from hri_sim.recording.recorder import RecordingOptions, SessionRecorder
    from hri_sim.commands.inspect import inspect_recording
    from hri_sim.session import SessionConfig, run_session
    out(f"machine: {describe_machine()}")
    mode = "kinematic" if kinematic else "physics"
    what = (f"recorded, 3 cameras at 10 fps 320x240 as {'H.264 video' if video else 'JPEG images'}"
            if render else "no recording")
    motions = motion == "both"
    if motions and (pd == "both" or kinematic):
        from hri_sim.commands.errors import UserError
        raise UserError("--motion both: compares the motions of the physics with one PD; "
                        + ("not with --kinematic" if kinematic else "give --pd compiled or --pd python"))
    pd = pd or ("compiled" if render or perception == "camera" or motions else "both")
    modes = ("python",) if kinematic else ("step", "human") if motions else PD_MODES[pd]
    if connect:
        if not render:
            from hri_sim.commands.errors import UserError
            raise UserError("--connect: streams a recording; give --render too")
        modes = ("recorded", "streamed")
    seen = perception if perception != "camera" else f"camera ({perception_camera})"
    pds = pd if connect or motions else ' and '.join(modes)
    out(f"{runs} sessions of {seconds:g} s simulated, goal {goal}, {mode}, {what}, "
        f"perception {seen}, seeds 0..{runs - 1}"
        + ("" if kinematic else f", PD {pds}, motion {' and '.join(modes) if motions else motion}"))
    walls: dict[str, list[float]] = {m: [] for m in modes}
    cpus: dict[str, list[float]] = {m: [] for m in modes}
    render_cpus: list[float] = []
    sizes, frame_sizes, inspects, accuracy, frame_ms = [], [], [], [], []
    # A short session in each mode first, untimed: loading the compiled PD and
    # starting the render workers happen once a process (as in a study's worker).
    if render:
        out("render workers started once, before the timed sessions")
    receiver = None
    with tempfile.TemporaryDirectory() as tmp:
        if connect:
            receiver = _Receiver(Path(tmp) / "received.rrd")
            out(f"streaming to a receiver at {receiver.url} (pid {receiver.proc.pid})")

        def recorder_for(path: Path, m: str):
            if not render:
                return None
            live = receiver.stream(path.stem) if m == "streamed" else None
            return SessionRecorder(path, RecordingOptions(render=not kinematic,
                                                          video=video or kinematic), live=live)

        def config_for(seconds: float, seed: int, m: str) -> SessionConfig:
            # The PD and the camera act only on the physics and the camera's perception.
            pd_of = {} if kinematic else {"pd": pd if connect or motions else m,
                                          "motion": m if motions else motion}
            camera = {"perception_camera": perception_camera} if perception == "camera" else {}
            return SessionConfig(goal=goal, seconds=seconds, seed=seed, kinematic=kinematic,
                                 perception=perception, **pd_of, **camera)

        for m in modes:
            run_session(config_for(1.0, 0, m),
                        recorder=recorder_for(Path(tmp) / f"warm-{m}.rrd", m))
        for seed, m in [(seed, m) for seed in range(runs) for m in modes]:
            config = config_for(seconds, seed, m)
            path = Path(tmp) / f"s{seed}-{m}.rrd"
            recorder = recorder_for(path, m)
            r0 = _render_workers_cpu_s()
            t0, c0 = time.perf_counter(), time.process_time()
            session = run_session(config, recorder=recorder)
            walls[m].append(time.perf_counter() - t0)
            cpus[m].append(time.process_time() - c0)
            wall = walls[m][-1]
            label = f", {m}" if connect else "" if kinematic else f", {session.pd} PD" + (
                f" (fell back: {session.pd_fallback})" if session.pd_fallback else "") + (
                f", {m} motion" if motions else "")
            line = (f"  seed {seed}{label}: {wall:.3f} s wall, {seconds / wall:.1f}x real time, "
                    f"{cpus[m][-1]:.3f} s CPU")
            if perception == "camera":
                summary = session.summary()
                accuracy.append(summary["perception_accuracy_previous_step"])
                frame_ms.append(summary["perception_frame_ms_median"])
                line += (f", perception {accuracy[-1]:.1%} right (previous step's truth), "
                         f"{frame_ms[-1]:.1f} ms a frame, {summary['perception_no_face_steps']} "
                         f"steps without a face")
            if render and r0 is not None and (r1 := _render_workers_cpu_s()) is not None:
                render_cpus.append(r1 - r0)
                line += f" + {render_cpus[-1]:.2f} s CPU rendering"
            if render:
                sizes.append(path.stat().st_size / 1e6)
                frame_sizes.append(sum(recorder.frame_bytes.values()) / 1e6)
                t1 = time.perf_counter()
                inspect_recording(path)
                inspects.append(time.perf_counter() - t1)
                line += (f", {sizes[-1]:.1f} MB ({sizes[-1] * 60 / seconds:.1f} MB per simulated "
                         f"minute; its camera frames {frame_sizes[-1] * 60 / seconds:.2f} MB per "
                         f"minute), inspect {inspects[-1]:.2f} s")
            out(line)
        if receiver is not None:
            receiver_cpu = receiver.stop()
    medians = {m: float(np.median(w)) for m, w in walls.items()}
    cpu = {m: float(np.median(c)) for m, c in cpus.items()}
    for m, median in medians.items():
        label = f" ({m})" if connect else "" if kinematic else f" ({m} motion)" if motions \
            else f" ({m} PD)"
        out(f"median{label}: {median:.3f} s wall for {seconds:g} s simulated = "
            f"{seconds / median:.1f}x real time; {cpu[m]:.3f} s CPU = {seconds / cpu[m]:.1f}x "
            f"real time a core")
    first = modes[0]
    result = {"median_wall_s": medians[first], "realtime_factor": seconds / medians[first],
              "by_pd": {m: {"median_wall_s": v, "realtime_factor": seconds / v,
                            "median_cpu_s": cpu[m]} for m, v in medians.items()}}
    if connect:
        cost = 1 - medians["recorded"] / medians["streamed"]
        result.update(streamed_realtime_factor=seconds / medians["streamed"],
                      recorded_realtime_factor=seconds / medians["recorded"],
                      streaming_cost=cost, receiver_cpu_s=receiver_cpu)
        out(f"streaming live costs {cost:.1%} of the recorded session's realtime factor "
            f"({seconds / medians['recorded']:.2f}x -> {seconds / medians['streamed']:.2f}x; "
            f"median CPU {cpu['recorded']:.2f} s -> {cpu['streamed']:.2f} s); the receiver "
            f"used {receiver_cpu:.2f} s CPU in all")
    elif motions:
        result["motion_cost"] = medians["human"] / medians["step"] - 1
        result["motion_cpu_cost"] = cpu["human"] / cpu["step"] - 1
        out(f"human motion / step motion: {result['motion_cost']:+.1%} wall time, "
            f"{result['motion_cpu_cost']:+.1%} CPU time (ratios of the medians)")
    elif len(medians) == 2:
        result["speedup"] = medians["python"] / medians["compiled"]
        result["cpu_speedup"] = cpu["python"] / cpu["compiled"]
        out(f"compiled PD / Python PD: {result['speedup']:.2f}x faster in wall time, "
            f"{result['cpu_speedup']:.2f}x in CPU time (ratios of the medians)")
    if render_cpus:
        result["render_cpu_s"] = float(np.median(render_cpus))
        out(f"median render workers' CPU: {result['render_cpu_s']:.2f} s")
    if accuracy:
        result.update(perception_accuracy=float(np.median(accuracy)),
                      perception_frame_ms=float(np.median(frame_ms)))
        out(f"median perception: {result['perception_accuracy']:.1%} of steps right, "
            f"{result['perception_frame_ms']:.1f} ms a frame (face and pose, without rendering)")
    if render:
        result.update(mb_per_minute=float(np.median(sizes)) * 60 / seconds,
                      frames_mb_per_minute=float(np.median(frame_sizes)) * 60 / seconds,
                      inspect_s=float(np.median(inspects)))
        out(f"median recording: {result['mb_per_minute']:.1f} MB per simulated minute, of "
            f"which the camera frames {result['frames_mb_per_minute']:.2f} MB; "
            f"median inspect: {result['inspect_s']:.2f} s")
    return result


def _render_workers_cpu_s() -> float | None:
    """CPU seconds used so far by this process's render workers (None where unknown)."""
    from hri_sim.physics import render_pool
    pools = list(render_pool._shared.values())
    if len(pools) != 1:
        return None
    seconds = [_process_cpu_s(worker.pid) for worker in pools[0]._workers]
    return None if None in seconds else sum(seconds)


def _process_cpu_s(pid: int) -> float | None:
    """CPU seconds a process has used (Linux /proc: utime + stime), None where unknown."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return None
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


class _Receiver:
    """`rerun --port P --save FILE`: a headless Rerun gRPC server taking live streams."""

    def __init__(self, saved: Path):
        import socket
        import subprocess

        from hri_sim.recording.live import listening
        from hri_sim.infra.progress import rerun_binary
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            port = s.getsockname()[1]
        self.url = f"rerun+http://127.0.0.1:{port}/proxy"
        self.proc = subprocess.Popen([rerun_binary(), "--port", str(port), "--save", str(saved)],
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                     start_new_session=True)
        deadline = time.monotonic() + 60        # a receiver starts within a second or two
        while listening("127.0.0.1", port) is not None:
            if self.proc.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError(f"the rerun receiver did not start ({rerun_binary()})")
            time.sleep(0.05)

    def stream(self, name: str):
        import rerun as rr

        from hri_sim.recording.live import LiveStream
        from hri_sim.recording.recorder import APPLICATION_ID
        rec = rr.RecordingStream(APPLICATION_ID, recording_id=f"bench-{name}-{os.getpid()}")
        rec.set_sinks(rr.GrpcSink(self.url))
        return LiveStream(rec=rec, where=[self.url])

    def stop(self) -> float:
        """Stop it; the CPU seconds it used (its process and any below it)."""
        import signal
        cpu = _tree_cpu_s(self.proc.pid)
        self.proc.send_signal(signal.SIGTERM)      # (SIGINT: ignored where started in the background)
        try:
            self.proc.wait(timeout=60)
        except Exception:  # noqa: BLE001 - a receiver that hangs is killed
            self.proc.kill()
            self.proc.wait()
        return cpu


def _tree_cpu_s(pid: int) -> float:
    """CPU seconds of a process and its children (Linux /proc; 0 where unknown)."""
    pids = [pid]
    try:
        children = Path(f"/proc/{pid}/task/{pid}/children").read_text().split()
        pids += [int(c) for c in children]
    except OSError:
        pass
    return sum(s for s in map(_process_cpu_s, pids) if s is not None)
