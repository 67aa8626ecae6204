"""The eye-contact task as a ``dm_env`` environment, so other policies can drive the head.

One environment step is one control step (1/3 s). The action is the robot's gaze
decision (0 look away, 1 look at the person), exactly what the MPC decides in a
session; the same synthetic person, plant and body (physics, or kinematic) run
behind it. The observation is the task's one observation
(controllers.policies.observation: the robot's belief, what its body measured, the
time left; raw or normalised), the same vector the Gymnasium environment gives and
a learned policy's ``decide()`` encodes; the reward is minus the goal's stage cost
(x - y_ref)^T Q (x - y_ref), so a policy that maximises return pursues the same goal
as the MPC. A session ends at its length, not in a terminal state, so its last step
is a truncation (dm_env's convention: discount 1, the value beyond not zero); the
step after it starts the next episode, as dm_env's environments do.

``run_policy(env, policy)`` drives an episode with any controllers.policies
GazePolicy (the paper's MPC, a heuristic, a user's own), through the same
interface the session loop uses.

``named_physics(world)`` gives dm_control's named read-outs over the same MuJoCo
data (``physics.named.data.qpos["neck_pan"]``): for analysis and policies, never
for the physics loop, which stays on raw arrays.
"""

from __future__ import annotations

import dm_env
import numpy as np
from dm_env import specs

from controllers.policies import Belief, GazePolicy, checked_decisions, decision_steps
from controllers.policies.observation import encode, observation_space
from hri_sim.infra.randomness import SESSION_STREAMS as STREAMS, independent_streams


class EyeContactEnv(dm_env.Environment):
    """The session loop with the MPC replaced by whoever calls ``step``."""

    def __init__(self, config, perceiver=None, observation: str = "raw"):
        """config: a hri_sim.session.loop.SessionConfig (goal, seconds, seed, body, ...);
        observation: "raw" or "normalised" (controllers.policies.observation)."""
        self.config = config
        self.model = config.model()
        self.space = observation_space(self.model, config.control_steps, observation)
        self.perceiver = perceiver          # None: the config's perception, per episode
        self._episode = 0
        self._reset_next = True
        self._own_perceiver = None          # one this environment built (closed with it)

    # -- dm_env ------------------------------------------------------------------
    def reset(self) -> dm_env.TimeStep:
        # Episode e of seed s is reproducible: its own streams from (s, e).
        streams = independent_streams(np.random.SeedSequence([self.config.seed, self._episode]),
                                      STREAMS)
        self._episode += 1
        return self.reset_with(streams)

    def reset_with(self, streams: dict) -> dm_env.TimeStep:
        """Start an episode from given random streams (``independent_streams(seed, STREAMS)``
        gives exactly the session ``hri-sim session --seed seed`` runs)."""
        from hri_sim.session.builder import build_session
        self._close_perceiver()
        parts = build_session(self.config, streams, perceiver=self.perceiver, with_policy=False)
        self.body = parts.body
        self._own_perceiver = parts.perceiver if parts.owns_perceiver else None
        self._interaction = parts.interaction()
        self._last = None
        self._reset_next = False
        return dm_env.restart(self._observation())

    def step(self, action) -> dm_env.TimeStep:
        if self._reset_next:
            return self.reset()
        g = int(np.asarray(action).item())
        if g not in (0, 1):
            raise ValueError(f"action: expected 0 or 1, got {action!r}")
        self._last = self._interaction.step(g)
        err = np.asarray(self._last.truth.x) - self.model.y_ref
        reward = -float(err @ self.model.Q @ err)
        if self._interaction.k >= self.config.control_steps:
            self._reset_next = True
            return dm_env.truncation(reward, self._observation())
        return dm_env.transition(reward, self._observation())

    def close(self) -> None:
        """Release what the current episode holds (a camera perceiver's renderer)."""
        self._close_perceiver()

    def _close_perceiver(self) -> None:
        if self._own_perceiver is not None:
            self._own_perceiver.close()
            self._own_perceiver = None

    def belief(self) -> Belief:
        """What a policy is given for the coming step: the robot's belief, what its body
        measured, the step and the session's length (what the observation encodes)."""
        return self._interaction.policy_belief()

    def action_spec(self):
        return specs.DiscreteArray(num_values=2, name="look_at_person")

    def observation_spec(self):
        low, high = self.space.bounds()
        return specs.BoundedArray(low.shape, np.float64, low, high, name="observation")

    def _observation(self) -> np.ndarray:
        """The one observation (controllers.policies.observation) of the coming step."""
        return encode(self.belief(), self.space, self.model)


def named_physics(world):
    """dm_control's Physics over a World's own MjData: named read-outs, shared memory."""
    from dm_control import mujoco as dm_mujoco
    from dm_control.mujoco import wrapper
    return dm_mujoco.Physics(wrapper.MjData(world.data))


def run_policy(env: EyeContactEnv, policy: GazePolicy) -> list[dm_env.TimeStep]:
    """One episode with the policy deciding (every ``decision_steps`` steps, as in a
    session); returns its time steps, the first from reset."""
    timesteps = [env.reset()]
    n = decision_steps(policy, env.model)
    decisions: tuple[int, ...] = ()
    k = 0
    while not timesteps[-1].last():
        if k % n == 0:
            decisions = checked_decisions(policy, env.belief(), n)
        timesteps.append(env.step(decisions[k % n]))
        k += 1
    return timesteps
