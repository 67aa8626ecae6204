"""Camera perception: the person's gaze from the robot's own rendered frames alone."""

from __future__ import annotations

import gc
import shutil

import mujoco
import numpy as np
import pytest

from hri_sim.perception.camera.camera import WorldCamera
from hri_sim.perception.camera.face import MODELS_DIR, MODELS_ENV, FaceFinder
from hri_sim.perception.camera.perceiver import CameraPerceiver
from hri_sim.perception.camera.poses import pose
from hri_sim.perception.camera.poses import (
    single_frame_accuracy as single_frame_accuracy_ms,
)
from hri_sim.physics import appearance
from hri_sim.physics.world import World
from hri_sim.session import SessionConfig, run_session
from hri_sim.session.statistics import TIMING_FIELDS
from tests.cli import run_cli as hri_sim
from tests.conftest import REPO

#: Real processes, physics or long solves: left out by `make test-fast`.
pytestmark = pytest.mark.slow

POSES = 100          # per camera and condition: half looking (within 5 deg), half away (25-45 deg)
CAMERAS = ("left_eye", "shoulder")


@pytest.fixture(scope="module")
def finder():
    return FaceFinder()


def single_frame_accuracy(finder, camera: str, preset: str = "default", distance_m: float = 1.2,
                          seed: int = 0) -> float:
    return single_frame_accuracy_ms(camera, preset, distance_m, seed, POSES, finder)[0]


@pytest.mark.parametrize("camera", CAMERAS)
def test_single_frames_of_the_default_mannequin_are_perceived_at_97_percent(finder, camera):
    assert single_frame_accuracy(finder, camera) >= 0.97


@pytest.mark.parametrize("camera", CAMERAS)
@pytest.mark.parametrize("preset", [p.name for p in appearance.PRESETS[1:]])
def test_single_frames_are_perceived_at_95_percent_in_every_appearance(finder, camera, preset):
    assert single_frame_accuracy(finder, camera, preset=preset, seed=1) >= 0.95


@pytest.mark.parametrize("camera", CAMERAS)
@pytest.mark.parametrize("distance_m", [0.8, 2.0])
def test_single_frames_are_perceived_from_near_and_far(finder, camera, distance_m):
    assert single_frame_accuracy(finder, camera, distance_m=distance_m, seed=2) >= 0.95


def _face_widths(finder, camera: str, distance_m: float, poses: int = 10) -> list[float]:
    from hri_sim.perception.camera.poses import place_person
    world = World()
    place_person(world, distance_m)
    frames = WorldCamera(world, camera, 320, 240)
    perceiver = CameraPerceiver(frames, frames.calibration, finder=finder)
    rng = np.random.default_rng(3)
    widths = []
    for _ in range(poses):
        pose(world, rng, looking=True)
        face = perceiver.see(frames()).face
        widths.append(face.box[2] - face.box[0])
    frames.close()
    return widths


def test_a_far_face_is_boxed_as_tightly_as_a_near_one(finder):
    # The box scales with the face (inversely with distance) when the detector looks at
    # the face at its own scale; seen small in the detector's input, it came out 15-25 %
    # too wide at 2.0 m, and so did the landmark crop.
    near, far = (np.median(_face_widths(finder, "left_eye", d)) * d for d in (1.2, 2.0))
    assert 0.92 < far / near < 1.08, (near, far)


def test_the_head_pose_correction_undoes_the_calibrated_model():
    from hri_sim.perception.camera.head_pose import (
        ReferenceFace,
        corrected,
        deviation,
        fitted_deviation,
        ray_frame,
    )
    reference = ReferenceFace.load()
    assert reference.turn_nod > 0 and np.all(reference.gain > 0)
    position = np.array([0.05, -0.1, 1.5])
    for true in ([0.0, 0.0], [0.3, -0.1], [-0.5, 0.4], [0.1, 0.6]):
        raw = fitted_deviation(np.array(true), reference)
        facing = ray_frame(position) @ np.array([*raw, -np.sqrt(1 - raw @ raw)])
        np.testing.assert_allclose(deviation(corrected(facing, position, reference), position), true,
                                   atol=1e-9)


def test_the_perceiver_decides_from_frames_alone_and_keeps_its_answer_without_a_face(finder):
    world = World()
    camera = WorldCamera(world, "shoulder", 320, 240)
    calibration = camera.calibration
    rng = np.random.default_rng(5)
    truth, frames = [], []
    for looking in (1, 0, 1, 1, 0):
        pose(world, rng, looking=bool(looking))
        truth.append(looking)
        frames.append(camera().copy())
    camera.close()
    del camera, world
    gc.collect()
    # The simulator is gone: the perceiver has only the frames (a closed lid: black).
    frames.insert(3, np.zeros_like(frames[0]))
    queue = iter(frames)
    perceiver = CameraPerceiver(lambda: next(queue), calibration, finder=finder)
    assert not any(isinstance(o, (mujoco.MjData, mujoco.MjModel, World))
                   for o in gc.get_referents(*vars(perceiver).values()))
    # It is told a wrong truth every step; its answers come from the frames.
    seen = [perceiver.observe(true_gaze=None, step=k) for k in range(len(frames))]
    assert seen == [1, 0, 1, 1, 1, 0]            # the blank frame keeps the last answer
    assert perceiver.no_face_steps == 1
    assert len(perceiver.frame_ms) == len(frames)


def test_a_face_cut_off_by_the_frame_edge_is_not_seen_and_keeps_the_last_answer(finder):
    from hri_sim.perception.camera.plausibility import cut_off
    from hri_sim.physics import world as world_module
    world = World()
    camera = WorldCamera(world, "left_eye", 320, 240)
    perceiver = CameraPerceiver(camera, camera.calibration, finder=finder)
    pose(world, np.random.default_rng(5), looking=True)
    assert perceiver.see(camera()).looking == 1
    # The robot turns its head 0.44 rad further: the face slides to the frame's right
    # edge and its box runs about 10 px off (at 0.46 rad no face is found).
    world.data.qpos[world.qpos_idx[world_module.NECK[0]]] += 0.44
    mujoco.mj_kinematics(world.model, world.data)
    mujoco.mj_camlight(world.model, world.data)
    sighting = perceiver.see(camera())
    camera.close()
    assert sighting.face is not None and cut_off(sighting.face, sighting.frame.shape)
    assert sighting.pose is None and sighting.doubt == "cut off"
    assert sighting.looking == 1 and perceiver.no_face_steps == 1


def test_a_turned_head_whose_mesh_came_out_frontal_is_read_as_away(finder):
    from hri_sim.perception.camera.head_pose import LOOKING_THRESHOLD_DEG
    world = World()
    appearance.apply(world.model, appearance.preset("dark"))
    camera = WorldCamera(world, "shoulder", 320, 240)
    perceiver = CameraPerceiver(camera, camera.calibration, finder=finder, initial=1)
    # The dark preset's first pose of seed 1: turned 44 deg away; FaceMesh returned a
    # frontal face over it and the pose fitted to that read 12 deg (looking), while the
    # detector's nose sat a full eye distance to the side of its eyes.
    pose(world, np.random.default_rng(1), looking=False)
    sighting = perceiver.see(camera())
    camera.close()
    assert sighting.pose is not None and sighting.looking == 0
    if sighting.pose.angle_deg <= LOOKING_THRESHOLD_DEG:
        assert sighting.doubt == "turned"


def test_a_closed_lid_blinds_the_eye_camera(finder):
    world = World()
    camera = WorldCamera(world, "left_eye", 320, 240)
    assert finder.find(camera()) is not None
    world.data.qpos[world.qpos_idx[world.index("left_upper_lid")]] = 1.2    # the lid's upper limit: shut
    mujoco.mj_kinematics(world.model, world.data)
    mujoco.mj_camlight(world.model, world.data)
    assert finder.find(camera()) is None


# -- sessions ------------------------------------------------------------------------
SESSION_SEEDS = (0, 1, 2, 3)
# (camera, mean over the sessions, the worst session), scored against the previous
# step's truth (what the frame at the start of a step shows).
SESSION_TARGETS = [("shoulder", 0.93, 0.88), ("eye", 0.90, 0.85)]


@pytest.mark.parametrize("motion", ["step", "human"])
@pytest.mark.parametrize("camera, mean_target, worst_target", SESSION_TARGETS)
def test_camera_perception_in_90_s_physics_sessions(camera, mean_target, worst_target, motion):
    # The same floors with the human motion (docs/motion.md): the eye camera moves
    # with the eyes' saccades and the head's turns.
    accuracy = []
    for seed in SESSION_SEEDS:
        summary = run_session(SessionConfig(seconds=90, seed=seed, perception="camera",
                                            perception_camera=camera, motion=motion)).summary()
        accuracy.append(summary["perception_accuracy_previous_step"])
        cells = [summary[f"perception_previous_step_{c}"] for c in ("tp", "fp", "tn", "fn")]
        assert sum(cells) == 269                 # 270 steps, the first has no previous step
    assert np.mean(accuracy) >= mean_target, accuracy
    assert min(accuracy) >= worst_target, accuracy


def test_a_camera_session_is_the_same_for_the_same_seed_and_its_perceiver_is_late():
    config = SessionConfig(seconds=20, seed=7, perception="camera", appearance="varied")
    first, again = run_session(config), run_session(config)
    strip = lambda d: {k: v for k, v in d.items() if k not in TIMING_FIELDS}  # noqa: E731
    assert strip(first.summary()) == strip(again.summary())
    s = first.summary()
    # A frame shows the person as they were: the previous step's truth fits better.
    assert s["perception_accuracy_previous_step"] > s["perception_accuracy_same_step"]
    assert s["perception_frame_ms_median"] > 0


def test_varied_appearance_draws_one_preset_per_seed():
    drawn = {appearance.choose("varied", np.random.default_rng(seed)).name for seed in range(40)}
    assert drawn == {p.name for p in appearance.PRESETS}
    world = World()
    appearance.apply(world.model, appearance.preset("dark"))
    np.testing.assert_allclose(world.model.material("human_skin").rgba[:3], appearance.preset("dark").skin,
                               atol=1e-6)


# -- bad input -----------------------------------------------------------------------


def _models(tmp_path, broken: str):
    folder = tmp_path / "models"
    shutil.copytree(MODELS_DIR, folder)
    target = folder / "face_landmark.tflite"
    if broken == "missing":
        target.unlink()
    else:
        target.write_bytes(target.read_bytes()[:5000])     # truncated
    return folder


def _scene_without_shoulder(tmp_path):
    mjcf = tmp_path / "mjcf"
    shutil.copytree(REPO / "mjcf", mjcf)
    head = mjcf / "head" / "head.xml"
    head.write_text(head.read_text().replace('camera name="shoulder"', 'camera name="elsewhere"'))
    return mjcf / "scene.xml"


@pytest.mark.parametrize("case, expected", [
    ("missing model", "no such file"), ("corrupt model", "cannot be"),
    ("camera not in scene", "not in the scene"), ("frame too small", "too small")])
def test_bad_camera_perception_input_is_one_line_exit_2_and_writes_nothing(tmp_path, case, expected):
    out = tmp_path / "out"
    args = ["session", "--perception", "camera", "--seconds", "3", "--out", str(out)]
    env = None
    if case == "missing model":
        env = {MODELS_ENV: str(_models(tmp_path, "missing"))}
    elif case == "corrupt model":
        env = {MODELS_ENV: str(_models(tmp_path, "corrupt"))}
    elif case == "camera not in scene":
        args += ["--scene", str(_scene_without_shoulder(tmp_path))]
    else:
        args += ["--perception-size", "120x90"]
    run = hri_sim(*args, env=env)
    assert run.returncode == 2, run.stderr
    assert expected in run.stderr and len(run.stderr.strip().splitlines()) == 1, run.stderr
    assert "Traceback" not in run.stderr
    assert not out.exists()


def test_the_environment_perceives_through_the_camera():
    from hri_sim.envs.dm import EyeContactEnv
    env = EyeContactEnv(SessionConfig(seconds=3, seed=4, perception="camera"))
    env.reset()
    steps = [env.step(1) for _ in range(9)]
    assert steps[-1].last()
    assert type(env._interaction.perceiver).__name__ == "CameraPerceiver"
    assert len(env._interaction.perceiver.frame_ms) == 9


def test_the_recording_shows_the_frames_the_perceiver_decided_from(tmp_path):
    import cv2
    import rerun.chunk as rrc

    from hri_sim.commands.inspect import inspect_recording
    from hri_sim.recording.recorder import RecordingOptions, SessionRecorder
    path = tmp_path / "seen.rrd"
    result = run_session(SessionConfig(seconds=4, seed=2, perception="camera"),
                         recorder=SessionRecorder(path, RecordingOptions(render=False)))
    steps, images = [], []
    for chunk in rrc.RrdReader(path).stream():
        if chunk.entity_path == "/cameras/perception/image":
            batch = chunk.to_record_batch()
            steps += batch.column("step").to_pylist()
            images += [cv2.imdecode(np.frombuffer(bytes(b[0]), np.uint8), cv2.IMREAD_COLOR)
                       for b in batch.column("EncodedImage:blob").to_pylist()]
    assert sorted(steps) == list(range(12))
    # The decision is written in its colour (green looking, red away) over the grey
    # room: strongly coloured pixels in the top strip; the face box and landmarks too.
    assert all(image.shape == (240, 320, 3) for image in images)
    strip = np.stack([image[:18, :120].astype(int) for image in images])
    coloured = (strip.max(axis=3) - strip.min(axis=3)) > 100
    assert coloured.any(axis=(1, 2)).all()
    # Landmarks: yellow dots (BGR: red and green well above blue; skin is not).
    landmark_yellow = [np.sum(np.minimum(im[:, :, 1], im[:, :, 2]).astype(int) - im[:, :, 0] > 90)
                       for im in images]
    assert min(landmark_yellow) > 5         # an undrawn frame of this scene has none
    # The stored layout shows them, and the perceiver's signals.
    from tests.stored_layout import stored_blueprint
    views = stored_blueprint(path)["views"]
    assert views["perception"] == ("2D", "cameras/perception")
    assert views["perception signals"][0] == "TimeSeries"
    summary = inspect_recording(path)["summary"]
    assert summary["perception_accuracy_previous_step"] == result.summary()["perception_accuracy_previous_step"]
