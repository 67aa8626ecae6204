"""The kinematic eye-contact task for N people at once: a Gymnasium ``VectorEnv`` in numpy.

``EyeContactBatchEnv(num_envs, ...)`` is N copies of ``hri_sim/EyeContact-v1`` with
``kinematic=True`` and ground-truth perception, stepped as arrays instead of one
session object each: the same person (``hri_sim.session.kinematic_batch.PeopleBatch``,
any built-in participant model), the same plant step
(``kinematic_batch.batch_plant_step``, the arithmetic of
``controllers.eye_contact.plant.plant_step`` to the bit), the same observation
(``controllers.policies.observation``: the same entries, bounds and scales) and the
same reward. Environment i, reset with seed s_i, gives exactly the observations and
rewards of one ``EyeContact-v1`` reset with s_i and fed the same actions, episode after
episode (tests/test_batch_env.py checks it bit for bit).

Every episode is one session of the same length, so the N sessions start and end
together: the whole batch is reset at once. Autoreset is Gymnasium's ``SAME_STEP``:
the step that ends the sessions returns the next episode's first observations, the
last ones in ``infos["final_obs"]`` (as ``SyncVectorEnv`` in that mode). A later
episode's session seed is drawn from the environment's own ``np_random``, as
``EyeContact-v1``'s is when reset without a seed.

``draw_person(i)``, when given, chooses environment i's person at every reset
(a population's draw, in training), as ``reset(options={"human": ...})`` does for
one environment.

Stable-Baselines3 does not take a Gymnasium ``VectorEnv`` (its ``VecEnv`` is its own
interface); hri_sim.learning.vector adapts this one to it.
"""

from __future__ import annotations

from dataclasses import fields, replace
from typing import Any, Callable

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv

from controllers.errors import InvalidInput
from controllers.eye_contact.plant import initial_state
from controllers.policies.observation import KINDS, observation_space
from hri_sim.participants.base import model_hazard
from hri_sim.participants.hazard import MODELS
from hri_sim.participants.markov import HumanTraits
from hri_sim.session.kinematic_batch import PeopleBatch, batch_plant_step

ENV_ID = "hri_sim/EyeContact-v1"
#: The largest batch: beyond it a step's arrays outgrow the caches for no gain (and the
#: per-episode draws grow with it).
MAX_ENVS = 4096


class EyeContactBatchEnv(VectorEnv):
    """N kinematic sessions of the eye-contact task, stepped together (numpy)."""

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}

    def __init__(self, num_envs: int, observation: str = "raw",
                 draw_person: Callable[[int], HumanTraits] | None = None,
                 **session_options: Any):
        from hri_sim.session import SessionConfig
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) \
                or not 1 <= num_envs <= MAX_ENVS:
            raise InvalidInput(f"{ENV_ID} batch: num_envs: expected 1..{MAX_ENVS}, "
                               f"got {num_envs!r}")
        known = sorted(f.name for f in fields(SessionConfig))
        for name in session_options:
            if name not in known:
                raise InvalidInput(f"{ENV_ID} batch: unknown argument {name!r}; expected one "
                                   f"of {known + ['observation', 'draw_person']}")
        if observation not in KINDS:
            raise InvalidInput(f"{ENV_ID} batch: observation: expected one of "
                               f"{', '.join(KINDS)}, got {observation!r}")
        config = SessionConfig(**{"kinematic": True, **session_options})
        if not config.kinematic:
            raise InvalidInput(f"{ENV_ID} batch: kinematic only (the physics steps one "
                               f"MuJoCo scene a session: use EyeContact-v1 environments)")
        if config.perception != "truth":
            raise InvalidInput(f"{ENV_ID} batch: perception 'truth' only, got "
                               f"{config.perception!r} (use EyeContact-v1 environments)")
        if config.participant not in MODELS:
            raise InvalidInput(f"{ENV_ID} batch: a built-in participant model "
                               f"({', '.join(MODELS)}), got {config.participant!r}")
        self.config = config
        self.num_envs = int(num_envs)
        self.model = model = config.model()
        self.steps = config.control_steps
        self.space = observation_space(model, self.steps, observation)
        err = np.asarray(initial_state(model).x) - model.y_ref
        # The stage cost where a session starts (80^2 for both goals), as EyeContact-v1's.
        self.reward_scale = float(err @ model.Q @ err) or 1.0
        self._draw_person = draw_person
        self._Q, self._y_ref = model.Q, model.y_ref         # made once: properties build them
        self._all = np.ones(self.num_envs, dtype=bool)      # every environment's info is set
        self._all.flags.writeable = False
        low, high = self.space.bounds()
        self.single_observation_space = spaces.Box(low, high, dtype=np.float64)
        self.single_action_space = spaces.Discrete(2)
        self.observation_space = spaces.Box(np.tile(low, (self.num_envs, 1)),
                                            np.tile(high, (self.num_envs, 1)), dtype=np.float64)
        self.action_space = spaces.MultiDiscrete(np.full(self.num_envs, 2))
        self._rngs: list[np.random.Generator] | None = None
        self._k = None                   # control steps done in the current sessions

    # -- Gymnasium -----------------------------------------------------------------
    def reset(self, *, seed: int | list[int | None] | None = None, options: dict | None = None):
        """seed: an int s seeds environment i with s + i (Gymnasium's convention), a list
        one seed each. None: on the first reset the config's seed + i (one environment
        takes the config's seed; n copies of it would all run the same session), later
        each session seed drawn from the environment's own ``np_random``, as one
        environment draws it. options: ``{"human": [HumanTraits, ...]}`` one person each."""
        n = self.num_envs
        if seed is None or isinstance(seed, (int, np.integer)):
            seeds = [None if seed is None else int(seed) + i for i in range(n)]
        else:
            seeds = list(seed)
            if len(seeds) != n:
                raise InvalidInput(f"{ENV_ID} batch: reset: expected {n} seeds, got {len(seeds)}")
        unknown = sorted(set(options or {}) - {"human"})
        if unknown:
            raise InvalidInput(f"{ENV_ID} batch: reset options: unknown {unknown[0]!r}; "
                               f"expected 'human'")
        humans = (options or {}).get("human")
        if humans is not None and len(humans) != n:
            raise InvalidInput(f"{ENV_ID} batch: reset: expected {n} people, got {len(humans)}")
        first = self._rngs is None
        if first:
            self._rngs = [None] * n
        session_seeds = []
        for i, s in enumerate(seeds):
            if s is not None:
                self._rngs[i], _ = seeding.np_random(int(s))
            elif self._rngs[i] is None:
                self._rngs[i], _ = seeding.np_random(self.config.seed + i)
            if s is None and first:
                s = self.config.seed + i
            session_seeds.append(int(s) if s is not None
                                 else int(self._rngs[i].integers(2**31)))
        self._start(session_seeds, humans)
        return self._observation(), {"session_seed": np.array(session_seeds)}

    def step(self, actions):
        if self._k is None:
            raise gymnasium.error.ResetNeeded(f"{ENV_ID} batch: step() before reset()")
        g = np.asarray(actions)
        if g.shape != (self.num_envs,) or not ((g == 0) | (g == 1)).all():
            raise InvalidInput(f"{ENV_ID} batch: actions: expected {self.num_envs} decisions "
                               f"0 or 1, got {actions!r}")
        g = g.astype(np.int64)
        k = self._k
        h = self.people.looking if k == 0 else self.people.step(k, self._seen)
        self.x, self.u, self.d, self.z = batch_plant_step(self.model, self.x, self.u, self.d, g, h)
        self._seen = g                      # a kinematic person sees the decision itself
        self._k = k + 1
        err = self.x - self._y_ref
        reward = -((err @ self._Q) * err).sum(axis=1) / self.reward_scale
        infos = {"human_gaze": h.copy(), "connection": self.x[:, 0].copy(),
                 "awkwardness": self.x[:, 1].copy()}
        infos.update({f"_{name}": self._all for name in list(infos)})
        obs = self._observation()
        truncated = np.full(self.num_envs, self._k >= self.steps)
        if self._k >= self.steps:
            infos["final_obs"], infos["_final_obs"] = obs, truncated.copy()
            seeds = [int(rng.integers(2**31)) for rng in self._rngs]
            self._start(seeds, None)
            obs = self._observation()
        return obs, reward, np.zeros(self.num_envs, dtype=bool), truncated, infos

    def close_extras(self, **kwargs) -> None:
        """Nothing to release: no renderer, no processes."""

    # -- the sessions ----------------------------------------------------------------
    def _start(self, session_seeds: list[int], humans) -> None:
        """Start N sessions, each as EyeContact-v1's reset_with(independent_streams(seed))."""
        n, model, config = self.num_envs, self.model, self.config
        if humans is None and self._draw_person is not None:
            humans = [self._draw_person(i) for i in range(n)]
        configs = [config if humans is None else replace(config, human=humans[i])
                   for i in range(n)]
        hazards = [model_hazard(c.participant, c.human, dict(c.participant_parameters), model.dt)
                   for c in configs]
        self.people = PeopleBatch(hazards, [c.human.p_initially_looking for c in configs],
                                  session_seeds, self.steps)
        start = initial_state(model)
        self.x = np.tile(np.asarray(start.x, dtype=float), (n, 1))
        self.u = np.zeros((n, 5), dtype=np.int64)
        self.d = np.full(n, start.d)
        self.z = np.full(n, start.z)
        self._seen = np.zeros(n, dtype=np.int64)
        self._k = 0

    def _observation(self) -> np.ndarray:
        """(N, 9) the one observation (controllers.policies.observation.values, in order)."""
        n = self.num_envs
        v = np.empty((n, 9))
        v[:, 0], v[:, 1], v[:, 2], v[:, 3] = self.x[:, 0], self.x[:, 1], self.d, self.z
        v[:, 4], v[:, 5], v[:, 6] = self.u[:, 1], self.u[:, 4], self.u[:, 0]
        v[:, 7] = self.u[:, 0]              # eye contact: the decision itself, kinematic
        v[:, 8] = (self.steps - self._k) * self.model.dt
        if self.space.kind == "normalised":
            v = (v - self.space.offset) / self.space.scale
        return v


__all__ = ["EyeContactBatchEnv", "MAX_ENVS"]
