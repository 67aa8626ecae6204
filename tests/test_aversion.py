"""A listener's look-aways (controllers.aversion.ListenerAversion): the documented
directions, the cone rule kept, one target an aversion held with small drift."""

import math

import numpy as np
import pytest

from controllers.aversion import LISTENER_DIRECTIONS, ListenerAversion
from controllers.errors import InvalidInput
from controllers.gaze import LookAway

ORIGIN, FACE = np.zeros(3), np.array([1.2, 0.0, 0.0])


def _angle_deg(point):
    a, b = point - ORIGIN, FACE - ORIGIN
    return math.degrees(math.acos(np.clip(a @ b / np.linalg.norm(a) / np.linalg.norm(b), -1, 1)))


def test_directions_follow_the_listener_statistics():
    # Andrist et al. 2014: 70 % to the side, 20 % down, 10 % up.
    look = ListenerAversion(np.random.default_rng(0), step_s=1 / 3)
    n = 20_000
    side = down = up = 0
    for _ in range(n):
        look.draw()
        d, _ = look._offset
        y = math.sin(d)
        if abs(y) < 1e-9:
            side += 1
        elif y < 0:
            down += 1
        else:
            up += 1
    assert sum(p for _, p in LISTENER_DIRECTIONS) == pytest.approx(1.0)
    assert side / n == pytest.approx(0.70, abs=0.015)
    assert down / n == pytest.approx(0.20, abs=0.015)
    assert up / n == pytest.approx(0.10, abs=0.01)


def test_an_aversion_is_held_with_small_drift_inside_the_cone_rule():
    look = ListenerAversion(np.random.default_rng(1), step_s=1 / 3)
    targets = [look.step(True, ORIGIN, FACE) for _ in range(90)]      # 30 s away
    moves = [math.degrees(math.acos(np.clip(
        (a / np.linalg.norm(a)) @ (b / np.linalg.norm(b)), -1, 1))) for a, b in zip(targets, targets[1:])]
    assert max(moves) < 1.0                   # drift, never a re-draw (22.5 deg or more)
    assert 0.0 < np.median(moves)             # it does drift
    for t in targets:
        assert 22.5 - 1e-6 <= _angle_deg(t) <= 33.75 + 1e-6
    # The original robot re-draws: with the same settings its targets jump.
    old = LookAway(np.random.default_rng(1))
    old_targets = [old.step(True, ORIGIN, FACE) for _ in range(90)]
    assert max(np.linalg.norm(a - b) for a, b in zip(old_targets, old_targets[1:])) > 0.1


def test_looking_back_and_away_again_draws_a_new_aversion_and_the_same_seed_the_same():
    def run(seed):
        look = ListenerAversion(np.random.default_rng(seed), step_s=1 / 3)
        out = []
        for k in range(60):
            p = look.step(k % 10 < 5, ORIGIN, FACE)
            out.append(None if p is None else tuple(np.round(p, 12)))
        return out
    a = run(5)
    assert a == run(5) and a != run(6)
    assert a[0] != a[10]


@pytest.mark.parametrize("kwargs", [dict(step_s=0.0), dict(step_s=1 / 3, drift_time_s=0.0),
                                    dict(step_s=1 / 3, drift_sd=-1.0)])
def test_bad_settings_are_refused(kwargs):
    with pytest.raises(InvalidInput):
        ListenerAversion(np.random.default_rng(0), **kwargs)
