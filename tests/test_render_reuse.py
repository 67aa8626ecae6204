"""Cheaper frames, the same pictures: the offscreen buffer at the frame size, and render
workers started once a process and reused by its later sessions."""

import mujoco
import numpy as np
import pytest

from hri_sim.commands.inspect import inspect_recording
from hri_sim.physics import render_pool
from hri_sim.physics.rendering import CAMERAS, CameraRenderer
from hri_sim.physics.world import World, load_model
from hri_sim.recording.recorder import RecordingOptions, SessionRecorder
from hri_sim.session import SessionConfig, run_session


@pytest.fixture(scope="module")
def looking_away():
    """A pose with every joint off its home position (lids half closed)."""
    world = World()
    world.set_targets(neck_pan=0.3, left_eye_pan=0.1, right_eye_pan=0.1, human_neck_pan=-0.2,
                      left_upper_lid=0.4, right_upper_lid=0.4)
    world.step(300)
    return world.data.qpos.copy()


@pytest.mark.parametrize("size", [(320, 240), (160, 120)])
def test_frames_from_a_buffer_of_the_frame_size_equal_those_from_the_scenes_640x480(
        looking_away, size):
    width, height = size
    model = load_model()
    assert (model.vis.global_.offwidth, model.vis.global_.offheight) == (640, 480)
    data = mujoco.MjData(model)
    data.qpos[:] = looking_away
    mujoco.mj_forward(model, data)
    large = mujoco.Renderer(model, height=height, width=width)     # in the MJCF's buffer
    reference = {}
    for camera in CAMERAS:
        large.update_scene(data, camera=camera)
        reference[camera] = large.render().copy()
    large.close()
    renderer = CameraRenderer(model, width, height)
    assert (model.vis.global_.offwidth, model.vis.global_.offheight) == size
    for camera in CAMERAS:
        frame = renderer.render(data, camera)
        assert frame.shape == (height, width, 3) and frame.std() > 5    # a picture, not a blank
        assert np.array_equal(frame, reference[camera]), camera
    renderer.close()


def test_consecutive_sessions_of_a_process_share_one_set_of_render_workers(tmp_path):
    def recorded(name: str) -> tuple[dict, list[int]]:
        path = tmp_path / f"{name}.rrd"
        run_session(SessionConfig(seconds=2, seed=5),
                    recorder=SessionRecorder(path, RecordingOptions(fps=5, render_workers=2)))
        (pool,) = render_pool._shared.values()
        return inspect_recording(path)["contents"]["frames"], [w.pid for w in pool._workers]

    first, first_pids = recorded("first")
    second, second_pids = recorded("second")
    assert first == second == {camera: 10 for camera in CAMERAS}
    assert second_pids == first_pids


def test_a_failed_session_does_not_hand_its_render_workers_on(tmp_path):
    recorder = SessionRecorder(tmp_path / "r.rrd", RecordingOptions(fps=5, render_workers=1))
    with pytest.raises(KeyboardInterrupt):
        run_session(SessionConfig(seconds=2, seed=5), body=_Interrupted(), recorder=recorder)
    assert all(pool.settings[3] != 1 for pool in render_pool._shared.values())   # closed
    assert not (tmp_path / "r.rrd").exists()


class _Interrupted:
    """A body whose first step is interrupted, after the recorder started rendering."""

    def __init__(self):
        from hri_sim.physics.embodiment import PhysicalBody
        self._body = PhysicalBody.from_config(SessionConfig(seconds=2, seed=5),
                                              np.random.default_rng(0))
        self.world = self._body.world

    def attach_recorder(self, recorder, physics_hz):
        self._body.attach_recorder(recorder, physics_hz)

    def advance(self, robot_looks, human_looks):
        self._body.advance(robot_looks, human_looks)
        raise KeyboardInterrupt


def test_render_workers_draw_the_appearance_the_session_gave_its_model(looking_away):
    """A session with another appearance (hri_sim.physics.appearance) records the person as it
    looks in that session, not as the scene file colours them."""
    from hri_sim.physics import appearance
    world = World()
    appearance.apply(world.model, appearance.preset("dark"))
    world.data.qpos[:] = looking_away
    mujoco.mj_kinematics(world.model, world.data)
    mujoco.mj_camlight(world.model, world.data)
    local = CameraRenderer(world.model, 160, 120)
    expected = {name: local.render(world.data, name) for name in CAMERAS}
    local.close()
    default = World()
    default.data.qpos[:] = looking_away
    mujoco.mj_kinematics(default.model, default.data)
    mujoco.mj_camlight(default.model, default.data)
    plain = CameraRenderer(default.model, 160, 120)
    as_in_the_file = plain.render(default.data, "left_eye")
    plain.close()

    pool = render_pool.RenderPool(world.scene_path, 160, 120, CAMERAS, 1)
    try:
        pool.submit("frame", looking_away, (world.model.mat_rgba, world.model.light_diffuse))
        [(key, index, jpegs)] = pool.finished(wait=True)
    finally:
        pool.close()
    import cv2
    for name in CAMERAS:
        drawn = cv2.cvtColor(cv2.imdecode(np.frombuffer(jpegs[name], np.uint8), cv2.IMREAD_COLOR),
                             cv2.COLOR_BGR2RGB).astype(float)
        # JPEG moves pixels by a few levels; another skin, hair and shirt by far more.
        assert np.abs(drawn - expected[name]).mean() < 3, name
    drawn_eye = cv2.cvtColor(cv2.imdecode(np.frombuffer(jpegs["left_eye"], np.uint8),
                                          cv2.IMREAD_COLOR), cv2.COLOR_BGR2RGB).astype(float)
    assert np.abs(drawn_eye - as_in_the_file).mean() > 3 * np.abs(drawn_eye - expected["left_eye"]).mean()
