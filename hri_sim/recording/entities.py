"""The entity writers of a session recording: per-step signals, the MPC's solves, the
static scene, the camera perceiver's frames and series, the recording's properties.
The entity paths are listed in hri_sim.recording.recorder's docstring."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import rerun as rr

from hri_sim.policies.planning import SOURCES
from hri_sim.recording.layout import floor_box, send_layout

if TYPE_CHECKING:
    from hri_sim.recording.recorder import RecordingOptions

STEP, SIM_TIME = "step", "sim_time"
#: mpc/status: where each step's plan came from (hri_sim.policies.planning.SOURCES).
PLAN_SOURCE_CODES = {source: code for code, source in enumerate(SOURCES)}


def quat_wxyz_to_xyzw(q: np.ndarray) -> np.ndarray:
    """MuJoCo quaternions are w-x-y-z, Rerun's x-y-z-w (any leading shape)."""
    q = np.asarray(q)
    return np.concatenate([q[..., 1:], q[..., :1]], axis=-1)


def log_steps(rec, v: dict, steps: np.ndarray, dt: float) -> None:
    """The per-step signals of control steps ``steps`` (``v``: their rows)."""
    index = step_index(steps, dt)
    per_step = {"interaction/connection": v["x"][:, 0], "interaction/awkwardness": v["x"][:, 1],
                "interaction/d": v["d"], "interaction/z": v["z"],
                **{f"interaction/u{i}": v["u"][:, i] for i in range(5)},
                "human/gaze": v["human_gaze"], "human/perceived_gaze": v["perceived_gaze"],
                "robot/gaze_commanded": v["robot_gaze"], "robot/eye_contact": v["eye_contact"],
                "robot/mutual_gaze": v["mutual_gaze"], "robot/blinks": v["blinks"]}
    for path, values in per_step.items():
        rec.send_columns(path, indexes=index,
                         columns=rr.Scalars.columns(scalars=np.asarray(values, dtype=float)))


def step_index(steps: np.ndarray, dt: float) -> list:
    """The time columns of rows stamped at control steps ``steps``: step and sim_time."""
    return [rr.TimeColumn(STEP, sequence=steps), rr.TimeColumn(SIM_TIME, duration=steps * dt)]


def log_solves(rec, solves: list, dt: float) -> None:
    """The plans of ``solves`` (hri_sim.policies.planning.SolveRecord), stamped at their steps."""
    if not solves:
        return
    solve_steps = np.array([r.step for r in solves])
    per_solve = {
        "mpc/cost": [r.plan.cost for r in solves],
        "mpc/status": [PLAN_SOURCE_CODES[r.source] for r in solves],
        "mpc/solver_failure": [int(r.failure_kind == "solver") for r in solves],
        "mpc/deadline_miss": [int(r.failure_kind == "deadline") for r in solves],
    }
    for path, values in per_solve.items():
        rec.send_columns(path, indexes=step_index(solve_steps, dt),
                         columns=rr.Scalars.columns(scalars=np.asarray(values, dtype=float)))
    timed = [r for r in solves if r.mpc_ms is not None]
    if timed:
        rec.send_columns("mpc/solve_ms", indexes=step_index(np.array([r.step for r in timed]), dt),
                         columns=rr.Scalars.columns(scalars=[r.mpc_ms for r in timed]))
    predicted = [r for r in solves if r.plan.predicted is not None]
    if predicted:
        p_steps = np.array([r.step for r in predicted])
        horizon = np.stack([r.plan.predicted for r in predicted])      # (S, P, 2)
        for j, name in enumerate(("connection", "awkwardness")):
            rec.send_columns(f"mpc/prediction/{name}", indexes=step_index(p_steps, dt),
                             columns=rr.Scalars.columns(scalars=horizon[:, :, j].ravel())
                             .partition([horizon.shape[1]] * len(p_steps)))


def body_path(model, body_id: int) -> str:
    import mujoco
    name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, body_id) or f"body_{body_id}"
    return f"world/{name}"


def _rgba(model, g: int) -> np.ndarray:
    mat = model.geom_matid[g]
    rgba = model.mat_rgba[mat] if mat >= 0 else model.geom_rgba[g]
    return (np.clip(rgba, 0, 1) * 255).astype(np.uint8)


def log_static_scene(rec, model, options: RecordingOptions) -> None:
    """Every visual geom as a static primitive under its body; cameras as pinholes."""
    import mujoco
    G = mujoco.mjtGeom
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    for g in range(model.ngeom):
        if model.geom_group[g] >= 3 or model.geom_rgba[g, 3] == 0:   # collision-only geoms
            continue
        body = model.geom_bodyid[g]
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom_{g}"
        path = f"{body_path(model, body)}/{name}" if body else f"world/{name}"
        rec.log(path, rr.Transform3D(translation=model.geom_pos[g],
                                     quaternion=quat_wxyz_to_xyzw(model.geom_quat[g])), static=True)
        size, colour, kind = model.geom_size[g], _rgba(model, g), model.geom_type[g]
        if kind == G.mjGEOM_PLANE:
            shape = floor_box(model, g)
        elif kind == G.mjGEOM_SPHERE:
            shape = rr.Ellipsoids3D(half_sizes=[[size[0]] * 3], colors=[colour], fill_mode="solid")
        elif kind == G.mjGEOM_ELLIPSOID:
            shape = rr.Ellipsoids3D(half_sizes=[size[:3]], colors=[colour], fill_mode="solid")
        elif kind == G.mjGEOM_BOX:
            shape = rr.Boxes3D(half_sizes=[size[:3]], colors=[colour], fill_mode="solid")
        elif kind == G.mjGEOM_CAPSULE:
            shape = rr.Capsules3D(lengths=[2 * size[1]], radii=[size[0]],
                                  translations=[[0, 0, -size[1]]], colors=[colour])
        elif kind == G.mjGEOM_CYLINDER:
            shape = rr.Cylinders3D(lengths=[2 * size[1]], radii=[size[0]], colors=[colour],
                                   fill_mode="solid")
        elif kind == G.mjGEOM_MESH:
            mesh = model.geom_dataid[g]
            v0, nv = model.mesh_vertadr[mesh], model.mesh_vertnum[mesh]
            f0, nf = model.mesh_faceadr[mesh], model.mesh_facenum[mesh]
            shape = rr.Mesh3D(vertex_positions=model.mesh_vert[v0:v0 + nv],
                              triangle_indices=model.mesh_face[f0:f0 + nf],
                              albedo_factor=colour)
        else:
            continue
        rec.log(path, shape, static=True)
    for c in range(model.ncam):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_CAMERA, c)
        path = f"{body_path(model, model.cam_bodyid[c])}/{name}"
        rec.log(path, rr.Transform3D(translation=model.cam_pos[c],
                                     quaternion=quat_wxyz_to_xyzw(model.cam_quat[c])), static=True)
        rec.log(path, rr.Pinhole(fov_y=math.radians(model.cam_fovy[c]),
                                 aspect_ratio=options.width / options.height,
                                 camera_xyz=rr.ViewCoordinates.RUB, image_plane_distance=0.1),
                static=True)


def camera_entity(camera: str, video: bool) -> str:
    """Where a camera's frames go: its H.264 stream, or its JPEG images."""
    return f"cameras/{camera}/{'video' if video else 'image'}"


def log_video_codecs(rec, cameras) -> None:
    """Each camera's stream codec, H.264, once (static: it never changes)."""
    for camera in cameras:
        rec.log(camera_entity(camera, video=True), rr.VideoStream(codec=rr.VideoCodec.H264),
                static=True)


def camera_frame(payload: bytes, video: bool, keyframe: bool):
    """One camera frame as Rerun takes it: a sample of its stream (stamped with the
    current time: its presentation time), or a JPEG image."""
    if video:
        return rr.VideoStream.from_fields(sample=payload, is_keyframe=keyframe)
    return rr.EncodedImage(contents=payload, media_type="image/jpeg")


def log_perception(rec, result, dt: float) -> None:
    """The camera perceiver's frames and its statistics (nothing for other perceivers)."""
    series = getattr(result, "perception_series", {})
    log_perception_series(rec, series, 0, min(map(len, series.values()), default=0), dt)
    frames = getattr(result, "perception_frames", None)
    if not frames:
        return
    log_perception_frames(rec, frames, dt)
    log_perception_statistics(rec, result)


def log_perception_series(rec, series: dict, lo: int, hi: int, dt: float) -> None:
    """Rows ``lo:hi`` of the perceiver's per-step series (one row a control step)."""
    if hi <= lo:
        return
    steps = np.arange(lo, hi)
    for path, values in series.items():
        rec.send_columns(path, indexes=step_index(steps, dt),
                         columns=rr.Scalars.columns(scalars=np.asarray(values[lo:hi], dtype=float)))


def log_perception_frames(rec, frames: list, dt: float) -> None:
    """The frames the perceiver decided from, [(step, jpeg)], each at its step's start."""
    for step, jpeg in frames:
        rec.set_time(STEP, sequence=step)
        rec.set_time(SIM_TIME, duration=step * dt)
        rec.log("cameras/perception/image", rr.EncodedImage(contents=jpeg, media_type="image/jpeg"))


def send_perception_frames(rec, frames: list, dt: float) -> None:
    """Those frames as one chunk, sent now (the live stream: like the signals, they leave
    with the send, not at the SDK's next batching tick)."""
    if not frames:
        return
    steps = np.array([step for step, _ in frames])
    rec.send_columns("cameras/perception/image", indexes=step_index(steps, dt),
                     columns=rr.EncodedImage.columns(blob=[jpeg for _, jpeg in frames],
                                                     media_type=["image/jpeg"] * len(frames)))


def log_perception_statistics(rec, result) -> None:
    """The camera perceiver's accuracy, counts and time per frame (a recording property)."""
    if not getattr(result, "perception_frames", None):
        return
    summary = result.summary()
    rec.send_property("perception", rr.AnyValues(
        **{k: v for k, v in summary.items() if k.startswith("perception_")}))


def log_properties(rec, result, options: RecordingOptions, frames: dict,
                   one_of_many: bool = False) -> None:
    """The session's configuration, the versions, the layout (one_of_many: a study's
    session, hri_sim.recording.layout.make_blueprint) and, last, the 'complete' mark."""
    from importlib.metadata import version

    import mujoco

    import hri_sim
    c = result.config
    described = {**c.describe(), **options.describe()}
    if not -2 ** 63 <= described["seed"] < 2 ** 63:
        described["seed"] = str(described["seed"])    # Arrow integers are 64-bit: as text
    # A setting that did not act on the session (None) is left out: the reader takes a
    # missing one as null (hri_sim.session.statistics.session_fields).
    rec.send_property("session", rr.AnyValues(
        **{k: v for k, v in described.items() if v is not None},
        dt=float(result.signals.dt), control_steps=len(result.signals.robot_gaze)))
    rec.send_property("versions", rr.AnyValues(
        hri_sim=hri_sim.__version__, mujoco=mujoco.__version__, cvxpy=version("cvxpy"),
        rerun_sdk=rr.__version__, numpy=np.__version__))
    send_layout(rec, result, options.describe(), one_of_many=one_of_many)
    rec.send_property("complete", rr.AnyValues(frames=int(sum(frames.values()))))


def log_body_series(rec, result) -> None:
    """A body's own per-sample signals (``result.body_series``: a robot's, from
    hri_sim.robots.body.RobotBody.series), each sample at its time since the session's
    start: scalars, 3D arrows from the origin (the head's commanded and measured gaze)
    and static points (the person's face); and the per-step series."""
    series = getattr(result, "body_series", None)
    if not series or not len(series["t"]):
        return
    index = [rr.TimeColumn(STEP, sequence=np.asarray(series["step"])),
             rr.TimeColumn(SIM_TIME, duration=np.asarray(series["t"], dtype=float))]
    for path, values in series["values"].items():
        rec.send_columns(path, indexes=index,
                         columns=rr.Scalars.columns(scalars=np.asarray(values, dtype=float)))
    for path, (vectors, colour) in series.get("arrows", {}).items():
        vectors = np.asarray(vectors, dtype=float)
        rec.send_columns(path, indexes=index,
                         columns=[*rr.Arrows3D.columns(vectors=vectors).partition(
                             [1] * len(vectors)),
                                  *rr.Arrows3D.columns(colors=[colour] * len(vectors))])
    for path, (point, colour) in series.get("points", {}).items():
        rec.log(path, rr.Points3D([point], colors=[colour], radii=[0.03]), static=True)
    for path, values in series.get("per_step", {}).items():
        values = np.asarray(values, dtype=float)
        rec.send_columns(path, indexes=step_index(np.arange(len(values)), result.signals.dt),
                         columns=rr.Scalars.columns(scalars=values))
