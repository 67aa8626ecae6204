"""Session recordings in Rerun's .rrd format: the recorder and the entity paths.

Entity paths (one list, here):

- ``world/<body>``: each MuJoCo body's pose over time (Transform3D, world frame);
  ``world/<body>/<geom>``: its visual geoms, logged once (static) as Rerun
  primitives with their local pose; ``world/<body>/<camera>``: the cameras, as
  static pinholes with their local pose (MuJoCo cameras look along -z, y up: RUB).
- ``cameras/<camera>/video``: offscreen renders of ``left_eye`` (what the robot
  sees), ``human_view`` (what the participant sees) and ``scene``, each camera one
  H.264 ``VideoStream`` (its codec static, one sample a frame, stamped at the frame's
  time, a keyframe every second: hri_sim.physics.video); ``cameras/<camera>/image``
  instead with ``video=False``: each frame a JPEG image.
- ``interaction/{connection, awkwardness, d, z, u0 .. u4}``: the plant, per step.
- ``human/gaze`` (true), ``human/perceived_gaze`` (what the MPC was told).
- ``cameras/perception/image``: with ``--perception camera``, the frame the
  perceiver decided from each control step, its face box, landmarks, facing angle
  and decision drawn (stamped at the step's start); ``perception/face_found`` and
  ``perception/facing_deg`` (the head's angle off the robot's eyes), per step (both
  streamed live with their step's signals, written to the file at the end); the
  recording property
  ``perception`` holds its accuracy, confusion counts, steps without a face and
  time per frame.
- ``robot/gaze_commanded``, ``robot/eye_contact`` and ``robot/mutual_gaze`` (the
  fraction of the step's physics steps), ``robot/blinks`` (blinks started).
- ``robot/joints/<joint>/{q, target, torque}``: sampled at ``sample_hz``.
- ``mpc/{cost, solve_ms, status, solver_failure, deadline_miss}``, per solve
  (status: where the plan came from, 0 mpc, 1 previous_plan, 2 late_plan,
  3 incumbent, 4 exact_fallback, 5 policy: a decision of a policy other than the
  paper's MPC, its cost NaN and solve_ms the time it took to decide);
  ``mpc/prediction/{connection, awkwardness}``: the horizon's prediction at each
  solve (one series per step ahead).

- A robot session's (``hri-sim robot``; hri_sim.robots.body), per sample of the head
  (15 a second, stamped at their wall-clock time since the start):
  ``robot/head/{goal,target,measured}_{yaw,pitch}`` (degrees: the goal the decision
  gave, the rate-limited target sent, the pose read back), ``robot/head/goal_error_deg``
  and ``robot/head/face_error_deg`` (the pose read back against the goal and against
  the face), ``world/robot/gaze/{commanded,measured}`` (arrows from the head's origin)
  and ``world/person`` (the face, static); per step ``robot/command_late_ms`` (how
  late the step's first command left). Its ``robot/eye_contact`` is measured on the
  pose read back.

- ``about``: a markdown text document (static): the session's configuration and
  headline statistics, for the viewer's text panel.

Every plotted series has a human name, colour and width (static ``SeriesLines`` on
its path), and the recording stores its blueprint: both in
``hri_sim.recording.layout``. The floor is drawn as a square of the scene's extent.

Timelines: ``step`` (the control step, a sequence) and ``sim_time`` (a duration;
a control step's signals are stamped at its start, k * dt; the default timeline).
Recording properties:
``session`` (the configuration), ``versions``, and ``complete`` (written last,
so a truncated file is told from a finished one).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import secrets
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import rerun as rr


from controllers.errors import InvalidInput
from hri_sim.physics.render_pool import default_render_workers, release_pool, shared_pool
from hri_sim.physics.rendering import CAMERAS, CameraRenderer
from hri_sim.physics.video import DEFAULT_CRF, FrameEncoding, check_crf, check_video_size
from hri_sim.recording.entities import (SIM_TIME, STEP, body_path, camera_entity, camera_frame,
                                        log_body_series, log_perception, log_perception_series,
                                        log_perception_statistics, log_properties, log_solves,
                                        log_static_scene, log_steps, log_video_codecs,
                                        quat_wxyz_to_xyzw, send_perception_frames)
from hri_sim.recording.layout import (default_horizon, log_joint_styles, log_series_styles,
                                      make_blueprint)
from hri_sim.recording.rrd_file import (CHECK_WRITES_EVERY, check_file_complete, close_file,
                                        flush_file, save_to)

#: The application id of a session's recording (an assistive run's is
#: hri_sim.assist.recording.APPLICATION_ID).
APPLICATION_ID = "hri-sim"


@dataclass(frozen=True)
class RecordingOptions:
    render: bool = True              # False: no camera images (everything else stays)
    width: int = 320
    height: int = 240
    fps: float = 10.0
    sample_hz: float = 30.0          # body poses and joint signals
    render_workers: int | None = None  # processes rendering frames; None: one per core
                                       # (up to 4); 0: render in the session's process
    video: bool = True               # each camera an H.264 stream; False: JPEG images
    video_crf: int = DEFAULT_CRF     # the streams' quality (x264's CRF: lower is better)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.fps) and self.fps > 0):
            raise InvalidInput(f"fps: expected a positive rate, got {self.fps!r}")
        if not (math.isfinite(self.sample_hz) and self.sample_hz > 0):
            raise InvalidInput(f"sample_hz: expected a positive rate, got {self.sample_hz!r}")
        if self.width <= 0 or self.height <= 0:
            raise InvalidInput(f"frame size: expected positive, got {self.width}x{self.height}")
        if self.render_workers is not None and self.render_workers < 0:
            raise InvalidInput(f"render_workers: expected >= 0, got {self.render_workers}")
        check_crf(self.video_crf)
        if self.render and self.video:
            check_video_size(self.width, self.height)
        if not self.video and self.video_crf != DEFAULT_CRF:
            raise InvalidInput("video_crf (--video-crf): acts only on video frames (not with "
                               "--no-video)")
        if not self.render:
            # The frames' settings act only on rendered frames: one that differs from its
            # default would be taken for one that acted (as SessionConfig's settings).
            for name, flag in (("fps", "--fps"), ("width", "--size"), ("height", "--size"),
                               ("render_workers", "--render-workers"), ("video", "--no-video"),
                               ("video_crf", "--video-crf")):
                if getattr(self, name) != RecordingOptions.__dataclass_fields__[name].default:
                    raise InvalidInput(f"{name} ({flag}): acts only on rendered frames (not with "
                                    f"--kinematic or --no-render)")

    def describe(self) -> dict:
        """The settings that change what is recorded, as plain values; the frames' size,
        rate and encoding are None when no frames are rendered (the video's quality, too,
        when they are images)."""
        frames = {"width": int(self.width), "height": int(self.height), "fps": float(self.fps),
                  "video": bool(self.video)}
        return {"render": bool(self.render),
                **(frames if self.render else dict.fromkeys(frames)),
                "video_crf": int(self.video_crf) if self.render and self.video else None,
                "sample_hz": float(self.sample_hz)}

    @property
    def video_settings(self) -> tuple[float, int] | None:
        """(fps, crf) of the cameras' H.264 streams, or None (no frames, or images)."""
        return (float(self.fps), int(self.video_crf)) if self.render and self.video else None


def recording_id_for(config, options: RecordingOptions) -> str:
    """A session recording's id: its configuration and seed (a digest of both), and a
    nonce of this run, so that two runs are never taken for one recording."""
    described = {**config.describe(), "recording": options.describe()}
    digest = hashlib.sha256(json.dumps(described, sort_keys=True, default=str).encode()).hexdigest()
    return f"session-{config.goal}-seed{config.seed}-{digest[:12]}-{secrets.token_hex(4)}"


def check_rate(physics_hz: int, rate_hz: float, name: str) -> None:
    """A rate must be the physics rate divided by a whole number; else an InvalidInput that
    names the nearest rates that are."""
    n = physics_hz / rate_hz
    if abs(n - round(n)) < 1e-9 and round(n) >= 1:
        return
    below, above = physics_hz / math.ceil(n), physics_hz / max(1, math.floor(n))
    nearest = sorted({f"{v:g}" for v in (below, above) if v <= physics_hz}, key=float)
    raise InvalidInput(f"{name}: {rate_hz:g} does not divide the physics rate {physics_hz} Hz "
                    f"(nearest that do: {' or '.join(nearest)})")


def _every(physics_hz: float, rate_hz: float) -> int:
    return max(1, int(round(physics_hz / rate_hz)))


class SessionRecorder:
    """Streams a session into ``path`` under a temporary name; ``finish`` renames it."""

    def __init__(self, path: str | Path, options: RecordingOptions = RecordingOptions(),
                 recording_id: str | None = None, live=None, name: str | None = None):
        """live: a hri_sim.recording.live.LiveStream (same recording id) that gets every signal,
        pose and frame while the session runs; the file gets the signals at the end,
        in one chunk an entity, so its size and content do not depend on streaming.
        name: the recording's name in a viewer's list (a study names the participant,
        condition, policy and perception); none: the viewer shows the id."""
        self.path = Path(path)
        self.options = options
        self._tmp = self.partial_path(self.path)
        self.recording_id = recording_id or f"{self.path.stem}-{secrets.token_hex(8)}"
        self.rec = rr.RecordingStream(APPLICATION_ID, recording_id=self.recording_id)
        self._dir_fd = save_to(self.rec, self._tmp)
        self._renderer: CameraRenderer | None = None
        self._encoding: FrameEncoding | None = None     # the frames' encoding, in process
        self._pool = None
        self._world = None
        self.frames = {name: 0 for name in CAMERAS}
        self.frame_bytes = {name: 0 for name in CAMERAS}   # the encoded frames' size
        self._submitted = 0                 # frames asked for (the next frame's index)
        self._arrived: dict[int, tuple] = {}    # frames rendered ahead of one still missing
        self._logged = 0                    # frames logged (the next one to log)
        self._gop = 1
        self._sample_t: list[float] = []
        self._sample_step: list[int] = []
        self._poses: list[np.ndarray] = []
        self._quats: list[np.ndarray] = []
        self._joints: list[np.ndarray] = []
        self.sample_every = 1
        self.frame_every = 1
        self.live = live
        self.name = name
        self._streams = [self.rec] + ([live.rec] if live is not None else [])
        for rec in self._streams:
            if name is not None:
                rec.send_recording_name(name)
            log_series_styles(rec, default_horizon())
        # Rows already streamed live: control steps, solves, samples, and the camera
        # perceiver's frames and per-step series.
        self._sent = {"steps": 0, "solves": 0, "samples": 0, "seen": 0, "seen_series": 0}
        self._steps = None                  # the session's per-step arrays (on_step)
        self._solves: list = []
        self._seen_frames: list = []        # the camera perceiver's [(step, jpeg)] so far
        self._seen_series = None            # () -> its per-step series so far

    @staticmethod
    def partial_path(path: str | Path) -> Path:
        """Where this process writes the recording for ``path`` until it is finished."""
        path = Path(path)
        return path.with_name(f".{path.name}.{os.getpid()}.partial")

    # -- during the session --------------------------------------------------------
    def attach(self, world, physics_hz: float) -> None:
        """Called by the body once: log the static scene, set the sampling intervals."""
        self._world = world
        self.sample_every = _every(physics_hz, self.options.sample_hz)
        self.frame_every = _every(physics_hz, self.options.fps)
        o = self.options
        if o.render:
            workers = default_render_workers() if o.render_workers is None else o.render_workers
            video = o.video_settings
            if workers:
                self._pool = shared_pool(world.scene_path, o.width, o.height, CAMERAS, workers,
                                         video)
                self._gop = self._pool.gop
            else:
                self._renderer = CameraRenderer(world.model, o.width, o.height)
                self._encoding = FrameEncoding(CAMERAS, o.width, o.height, *(video or ()))
                self._gop = self._encoding.gop
        for rec in self._streams:
            log_static_scene(rec, world.model, o)
            log_joint_styles(rec, world.joint_names)
            if o.video_settings is not None:
                log_video_codecs(rec, CAMERAS)
        if self.live is not None:       # the layout from the start (resent at the end)
            self.live.rec.send_blueprint(make_blueprint(render=o.render,
                                                        one_of_many=self.name is not None))

    def watch_perceiver(self, perceiver) -> None:
        """Called by the session once its perceiver exists: a camera perceiver's frames
        and series then go to the live viewer as they are made, like the other per-step
        signals (the file gets them at the end, from the result)."""
        if not perceiver.keep_frames:
            return
        self._seen_frames, self._seen_series = perceiver.frames_kept, perceiver.series
        if self.live is not None:       # the layout with the perceiver's view, from the start
            self.live.rec.send_blueprint(make_blueprint(render=self.options.render,
                                                        perception_frames=True,
                                                        one_of_many=self.name is not None))

    def on_step(self, steps_done: int, steps: dict, solves: list) -> None:
        """Called by the session loop after each control step with its per-step arrays
        (hri_sim.session.loop._StepLog.values) and its solve records so far: the new rows go
        to the live viewer, at most every LiveStream.interval_s; nothing without one."""
        if self.live is None:
            return
        self._steps, self._solves = steps, solves
        if self.live.due():
            self._send_live(steps_done)

    def _send_live(self, steps_done: int) -> None:
        rec, sent = self.live.rec, self._sent
        lo = sent["steps"]
        if steps_done > lo and self._steps is not None:
            dt = self._steps["dt"]
            log_steps(rec, {k: v[lo:steps_done] for k, v in self._steps.items() if k != "dt"},
                       np.arange(lo, steps_done), dt)
            log_solves(rec, self._solves[sent["solves"]:], dt)
            sent.update(steps=steps_done, solves=len(self._solves))
        if len(self._sample_t) > sent["samples"]:
            self._log_samples(rec, sent["samples"])
            sent["samples"] = len(self._sample_t)
        if self._seen_series is not None and self._steps is not None:
            dt = self._steps["dt"]
            send_perception_frames(rec, self._seen_frames[sent["seen"]:], dt)
            sent["seen"] = len(self._seen_frames)
            series = self._seen_series()
            rows = min(map(len, series.values()), default=0)
            log_perception_series(rec, series, sent["seen_series"], rows, dt)
            sent["seen_series"] = rows

    def on_sample(self, physics_step: int, t: float, control_step: int) -> None:
        """Called by the body every ``sample_every`` physics steps."""
        import mujoco
        m, d = self._world.model, self._world.data
        # After a physics step the positions are new but the kinematics (body and
        # camera frames) are still those the step started from: bring them up to
        # date for the poses and frames of time t. The next step recomputes them
        # from the positions anyway, so the physics is not touched.
        mujoco.mj_kinematics(m, d)
        mujoco.mj_camlight(m, d)
        self._sample_t.append(t)
        self._sample_step.append(control_step)
        self._poses.append(d.xpos[1:].copy())
        self._quats.append(d.xquat[1:].copy())
        w = self._world
        self._joints.append(np.stack([w.data.qpos[w.qpos_idx], w.targets, w.torque]))
        if len(self._sample_t) % CHECK_WRITES_EVERY == 0:
            self._flush()               # a full disk ends the session now, not at its end
        rendering = self._pool is not None or self._renderer is not None
        if rendering and physics_step % self.frame_every == 0:
            index, key = self._submitted, (control_step, t)
            self._submitted += 1
            if self._pool is not None:
                self._pool.submit(key, d.qpos, (m.mat_rgba, m.light_diffuse), index)
                for frame in self._pool.finished():
                    self._frame_arrived(*frame)
            else:
                self._frame_arrived(key, index, self._encoding.encode(
                    index, {name: self._renderer.render(d, name) for name in CAMERAS}))

    def _frame_arrived(self, key: tuple[int, float], index: int, encoded: dict) -> None:
        """Frames are logged in their order (a video stream's samples must come in it; the
        workers return them in any): each as soon as the ones before it are in."""
        self._arrived[index] = (key, encoded)
        while self._logged in self._arrived:
            key, encoded = self._arrived.pop(self._logged)
            self._log_frame(key, encoded, keyframe=self._logged % self._gop == 0)
            self._logged += 1

    def _log_frame(self, key: tuple[int, float], encoded: dict[str, bytes],
                   keyframe: bool) -> None:
        control_step, t = key
        video = self.options.video
        for rec in self._streams:
            rec.set_time(STEP, sequence=control_step)
            rec.set_time(SIM_TIME, duration=t)
        for name, payload in encoded.items():
            frame = camera_frame(payload, video, keyframe)
            for rec in self._streams:
                rec.log(camera_entity(name, video), frame)
            self.frames[name] += 1
            self.frame_bytes[name] += len(payload)

    # -- at the end ----------------------------------------------------------------
    def drain(self) -> None:
        """Wait for the frames still being rendered and log them (the session's last
        work; its wall time is taken after this)."""
        if self._pool is not None:
            for frame in self._pool.finished(wait=True):
                self._frame_arrived(*frame)
        if self._arrived:
            raise RuntimeError(f"camera frames {sorted(self._arrived)} arrived, frame "
                               f"{self._logged} never did")

    def finish(self, result) -> Path:
        """Log the session's signals from its result (its summary computed once, its
        wall time set), then close and rename the file (only once every byte is written:
        a failed write raises OSError instead, and a failed or stopped finish leaves no
        partial file)."""
        try:
            try:
                self.drain()
                self._log_result(result)
                self._flush()
                if self.live is not None:
                    self._finish_live(result)
            finally:
                self._disconnect()
                self._close_renderers(reuse=True)
                if self._dir_fd is not None:
                    os.close(self._dir_fd)
                    self._dir_fd = None
            check_file_complete(self._tmp, self.path)
            os.replace(self._tmp, self.path)
        except BaseException:
            self._tmp.unlink(missing_ok=True)
            raise
        return self.path

    def _finish_live(self, result) -> None:
        """The rows not streamed yet, then what only the end knows (the perception's
        statistics, the properties); a viewer that went away is said in one line, the
        session and its file stand."""
        import sys
        self._steps = result.step_arrays
        self._solves = result.solves
        if result.perception_series:            # the perceiver's, as it ended
            self._seen_frames = result.perception_frames
            self._seen_series = lambda: result.perception_series
        self._send_live(len(result.signals.robot_gaze))
        log_perception_statistics(self.live.rec, result)
        log_properties(self.live.rec, result, self.options, self.frames,
                       one_of_many=self.name is not None)
        problem = self.live.close()
        if problem is not None:
            text = f"the live viewer did not take the whole session ({problem})"
            if self.live.warn is not None:
                self.live.warn(text)
            else:
                print(f"hri-sim: warning: {text}", file=sys.stderr)

    def _flush(self) -> None:
        flush_file(self.rec, self.path, self._tmp)

    def _disconnect(self) -> None:
        close_file(self.rec, self._tmp)

    def _close_renderers(self, reuse: bool = False) -> None:
        if self._renderer is not None:
            self._renderer.close()
        if self._pool is not None:
            # Idle after a finished session: kept for the process's next session.
            release_pool(self._pool, self._world.scene_path, reuse=reuse)
            self._pool = None

    def abort(self) -> None:
        """Drop the partial file (an interrupted session leaves no recording)."""
        try:
            if self._pool is not None:
                self._pool.abort()
                self._pool = None
            self._disconnect()
            if self.live is not None:
                self.live.drop()            # bounded: the viewer may have stopped answering
            self._close_renderers()
        except RuntimeError:
            pass                        # the file writer had failed: the file goes anyway
        finally:
            self._tmp.unlink(missing_ok=True)
            if self._dir_fd is not None:
                os.close(self._dir_fd)
                self._dir_fd = None

    def _log_result(self, result) -> None:
        rec, dt = self.rec, result.signals.dt
        log_steps(rec, {k: v for k, v in result.step_arrays.items() if k != "dt"},
                   np.arange(len(result.signals.robot_gaze)), dt)
        log_solves(rec, result.solves, dt)
        if self._sample_t:
            self._log_samples(rec)
        log_perception(rec, result, dt)
        log_body_series(rec, result)
        log_properties(rec, result, self.options, self.frames,
                       one_of_many=self.name is not None)

    def _log_samples(self, rec, lo: int = 0) -> None:
        """Body poses and joint signals from sample ``lo`` on."""
        w = self._world
        t = np.array(self._sample_t[lo:])
        index = [rr.TimeColumn(STEP, sequence=np.array(self._sample_step[lo:])),
                 rr.TimeColumn(SIM_TIME, duration=t)]
        poses, quats = np.stack(self._poses[lo:]), quat_wxyz_to_xyzw(np.stack(self._quats[lo:]))
        for b in range(poses.shape[1]):
            name = body_path(w.model, b + 1)
            rec.send_columns(name, indexes=index,
                             columns=rr.Transform3D.columns(translation=poses[:, b],
                                                            quaternion=quats[:, b]))
        joints = np.stack(self._joints[lo:])                # (T, 3, n_joints)
        for j, joint in enumerate(w.joint_names):
            for k, what in enumerate(("q", "target", "torque")):
                rec.send_columns(f"robot/joints/{joint}/{what}", indexes=index,
                                 columns=rr.Scalars.columns(scalars=joints[:, k, j]))
