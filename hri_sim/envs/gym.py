"""The eye-contact task as a Gymnasium environment: ``hri_sim/EyeContact-v1``.

A thin adapter over the dm_env environment (``hri_sim.envs.dm.EyeContactEnv``): the same
session step underneath, one environment step per control step (1/3 s), the action
the robot's gaze decision (0 look away, 1 look at the person). ``reset(seed=s)``
starts exactly the session ``hri-sim session --seed s`` runs (same random streams),
so the same seed and the same decisions give the same session.

    import gymnasium, hri_sim.envs.gym
    env = gymnasium.make("hri_sim/EyeContact-v1", goal="connection", kinematic=False)

## Observation

A ``Box`` of nine float64 entries, the task's one observation
(controllers.policies.observation, ``OBSERVATION_VERSION``): the robot's belief, what
its body measured, and the time left, the same vector a learned policy's ``decide()``
encodes from its belief. ``observation="normalised"`` divides each entry by a fixed
scale (PPO then needs no VecNormalize).

| index | entry | bounds (raw) | normalised |
|---|---|---|---|
| 0 | connection x_c | 0 .. 125 | x_c / 100 |
| 1 | awkwardness x_a | 0 .. 175 (-25 .. 175 under the awkward goal) | x_a / 100 |
| 2 | d: how long the robot has been looking, s | 0 .. the session | d / z_max |
| 3 | z: the staring threshold of the last step, s | 3 .. z_max = 13.4 | (z - 3) / (z_max - 3) |
| 4 | the person's gaze in the last step, as perceived | 0, 1 | as is |
| 5 | the robot switched its gaze in the last step | 0, 1 | as is |
| 6 | the robot's decision in the last step | 0, 1 | as is |
| 7 | eye contact the body realised in the last step | 0 .. 1 | as is |
| 8 | time left in the session, s | 0 .. the session | / 90 s |

## Action

``Discrete(2)``: 0 look away, 1 look at the person, for one control step.

## Reward

Minus the goal's stage cost (x - y_ref)^T Q (x - y_ref) divided by that cost at the
session's initial state (80^2 for both goals): -1 where a session starts, 0 at the
goal; order one.

## Episode end

An episode is one session: it ends truncated (the session's length, not a terminal
state) after ``seconds``; ``spec.max_episode_steps`` is that length in steps.
``step()`` after the end is an error (``gymnasium.error.ResetNeeded``): call
``reset()``.

## Arguments

The session's options (``hri_sim.session.config.SessionConfig`` fields: goal,
seconds, seed, kinematic, physics_hz, eyelids, eye_contact_tolerance_deg, perception,
wizard_delay_steps, wizard_error, scene, ...), ``observation`` ("raw" or
"normalised"), and ``render_mode`` ("rgb_array": a frame of ``camera``, ``width`` x
``height``, checked when the environment is made).

## Version history

- v1: one flat observation (the belief, eye contact, time left; finite bounds, a
  normalised variant); truncation at the session's length named in the spec.
- v0: a dict observation (interaction, human_gaze, eye_contact), unbounded.
"""

from __future__ import annotations

from dataclasses import fields
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from controllers.eye_contact.plant import initial_state
from controllers.errors import InvalidInput
from controllers.policies.observation import KINDS
from hri_sim.envs.dm import STREAMS, EyeContactEnv
from hri_sim.infra.randomness import independent_streams

ENV_ID = "hri_sim/EyeContact-v1"
RENDER_OPTIONS = ("render_mode", "camera", "width", "height")
ENV_OPTIONS = ("observation",) + RENDER_OPTIONS


class EyeContactGymEnv(gymnasium.Env):
    """The session loop with the MPC replaced by the agent (Gymnasium API)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 3}

    def __init__(self, render_mode: str | None = None, camera: str = "scene", width: int = 320,
                 height: int = 240, observation: str = "raw", **session_options: Any):
        from hri_sim.session import SessionConfig
        known = sorted(f.name for f in fields(SessionConfig))
        for name in session_options:
            if name not in known:
                raise InvalidInput(f"{ENV_ID}: unknown argument {name!r}; expected one of "
                                f"{known + list(ENV_OPTIONS)}")
        if render_mode not in (None, "rgb_array"):
            raise InvalidInput(f"{ENV_ID}: render_mode: expected None or 'rgb_array', "
                            f"got {render_mode!r}")
        if observation not in KINDS:
            raise InvalidInput(f"{ENV_ID}: observation: expected one of {', '.join(KINDS)}, "
                               f"got {observation!r}")
        config = SessionConfig(**session_options)
        if config.kinematic:   # no MuJoCo scene to render
            self.metadata = {**self.metadata, "render_modes": []}
            if render_mode is not None:
                raise InvalidInput(f"{ENV_ID}: render_mode 'rgb_array' needs the MuJoCo body "
                                f"(kinematic=False)")
        if render_mode is not None:
            _check_render_options(config, camera, width, height)
        self.render_mode = render_mode
        self._camera, self._size = camera, (int(width), int(height))
        self._renderer = None
        self._env = EyeContactEnv(config, observation=observation)
        self._first_reset = True
        self._ended = False
        model = self._env.model
        err = np.asarray(initial_state(model).x) - model.y_ref
        # The stage cost where a session starts (80^2 for both goals) scales the reward.
        self.reward_scale = float(err @ model.Q @ err) or 1.0
        self.action_space = spaces.Discrete(2)
        low, high = self._env.space.bounds()
        self.observation_space = spaces.Box(low, high, dtype=np.float64)
        self._spec = None

    # Gymnasium's make() sets ``spec`` once the environment is built; the episode's length
    # is the session's, which the keyword arguments decide, so it is filled in here.
    @property
    def spec(self):
        return self._spec

    @spec.setter
    def spec(self, value) -> None:
        from dataclasses import replace
        self._spec = None if value is None else replace(
            value, max_episode_steps=self.config.control_steps)

    @property
    def config(self):
        return self._env.config

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """options: ``{"human": HumanTraits(...)}`` meets another person from this
        episode on (a population's draw, in training)."""
        super().reset(seed=seed)
        unknown = sorted(set(options or {}) - {"human"})
        if unknown:
            raise InvalidInput(f"{ENV_ID}: reset options: unknown {unknown[0]!r}; expected 'human'")
        if options and "human" in options:
            from hri_sim.session import SessionConfig
            self._env.config = SessionConfig(**{**{f.name: getattr(self.config, f.name)
                                                   for f in fields(self.config)},
                                                "human": options["human"]})
        if seed is None:   # the config's seed first, then seeds drawn from np_random
            seed = self.config.seed if self._first_reset else int(self.np_random.integers(2**31))
        self._first_reset = False
        timestep = self._env.reset_with(independent_streams(int(seed), STREAMS))
        self._ended = False
        return timestep.observation, {"session_seed": int(seed)}

    def step(self, action):
        if not self.action_space.contains(action):
            raise InvalidInput(f"{ENV_ID}: action: expected 0 or 1, got {action!r}")
        if self._first_reset or self._ended:
            raise gymnasium.error.ResetNeeded(
                f"{ENV_ID}: step() " + ("before reset()" if self._first_reset else
                                        "after the episode was truncated") + "; call reset()")
        timestep = self._env.step(int(action))
        self._ended = timestep.last()
        last = self._env._last
        info = {"human_gaze": int(last.human_gaze), "perceived_gaze": int(last.perceived_gaze),
                "eye_contact": float(last.outcome.eye_contact),
                "mutual_gaze": float(last.outcome.mutual_gaze),
                "connection": float(last.truth.x[0]), "awkwardness": float(last.truth.x[1])}
        reward = float(timestep.reward) / self.reward_scale
        return timestep.observation, reward, False, timestep.last(), info

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        if self._first_reset:
            raise gymnasium.error.ResetNeeded(f"{ENV_ID}: render() before reset()")
        world = self._env.body.world
        if self._renderer is None:
            from hri_sim.physics.rendering import CameraRenderer
            self._renderer = CameraRenderer(world.model, *self._size, cameras=(self._camera,))
        return self._renderer.render(world.data, self._camera)

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        self._env.close()



def _check_render_options(config, camera, width, height) -> None:
    """Before any episode: a camera the scene has and a frame size that can be rendered
    (the offscreen buffer is made the frame's size, up to MuJoCo's limit)."""
    for name, value in (("width", width), ("height", height)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) \
                or not 1 <= value <= MAX_FRAME:
            raise InvalidInput(f"{ENV_ID}: {name}: expected a whole number of pixels "
                               f"1..{MAX_FRAME}, got {value!r}")
    from hri_sim.physics.world import scene_cameras
    cameras = scene_cameras(config.scene)
    if camera not in cameras:
        raise InvalidInput(f"{ENV_ID}: camera: expected one of the scene's cameras "
                           f"({', '.join(cameras)}), got {camera!r}")


#: The largest frame side rendered: 4096 px (a 4K frame's width; MuJoCo's EGL buffer
#: is allocated at the frame's size, hri_sim.physics.rendering).
MAX_FRAME = 4096


def register_envs() -> None:
    """Register hri_sim/EyeContact-v1 with Gymnasium (done on importing this module)."""
    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point="hri_sim.envs.gym:EyeContactGymEnv",
                           disable_env_checker=False)


register_envs()
