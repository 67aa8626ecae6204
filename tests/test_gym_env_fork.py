"""Gymnasium's AsyncVectorEnv forks its workers (the default on Linux): once the parent
has rendered with EGL, a forked worker's render() blocked for ever, leaving orphaned
workers. It is refused in one line naming the "spawn" start method instead, and the
same vector environment started with spawn renders."""

import gymnasium
import numpy as np
import pytest

import hri_sim.envs.gym  # noqa: F401  (registers hri_sim/EyeContact-v1)
from hri_sim.infra.errors import SetupError

pytestmark = pytest.mark.slow     # worker processes with physics and rendering


def make_env():
    import hri_sim.envs.gym  # noqa: F401  (a spawned worker imports it afresh)
    return gymnasium.make("hri_sim/EyeContact-v1", seconds=2, render_mode="rgb_array",
                          width=64, height=48)


def render_in_workers(context: str):
    envs = gymnasium.vector.AsyncVectorEnv([make_env], context=context)
    try:
        envs.reset(seed=0)
        return envs.render()
    finally:
        envs.close(terminate=True)


def test_a_forked_worker_after_the_parent_rendered_is_refused_not_hung():
    parent = make_env()
    parent.reset(seed=0)
    parent.render()                                     # the parent has a GL context now
    with pytest.raises(SetupError, match='context="spawn"'):
        render_in_workers("fork")
    frames = render_in_workers("spawn")
    assert np.asarray(frames).shape[-3:] == (48, 64, 3)
    parent.close()
