"""Blink scheduling and lid targets (no simulator)."""

import numpy as np
import pytest

from controllers.errors import InvalidInput
from controllers.eyelids import LID_CLOSED, Eyelids

HOUR = 3600.0


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_blink_rate_over_a_long_run_is_10_to_30_per_minute(seed):
    lids = Eyelids(seed)
    blinks = lids.blinks(HOUR)
    rate = len(blinks) / (HOUR / 60.0)
    assert 10.0 <= rate <= 30.0
    assert rate == pytest.approx(lids.rate_per_min, rel=0.05)


@pytest.mark.parametrize("rate", [10.0, 30.0])
def test_blink_rate_holds_at_the_ends_of_the_range(rate):
    blinks = Eyelids(7, rate_per_min=rate).blinks(HOUR)
    assert len(blinks) / 60.0 == pytest.approx(rate, rel=0.05)


def test_blinks_last_100_to_400_ms_and_never_overlap():
    blinks = Eyelids(3).blinks(HOUR)
    durations = np.array([b.duration for b in blinks])
    assert durations.min() >= 0.1 and durations.max() <= 0.4
    onsets = np.array([b.onset for b in blinks])
    assert np.all(onsets[1:] >= onsets[:-1] + durations[:-1])


def test_same_seed_gives_the_same_blinks_however_they_are_queried():
    a = Eyelids(11)
    a.blinks(600.0)
    b = Eyelids(11)
    for t in np.arange(0.0, 600.0, 1 / 3):   # queried control step by control step
        b.closure(np.linspace(t, t + 1 / 3, 167))
    assert a.blinks(600.0) == b.blinks(600.0)
    assert Eyelids(12).blinks(600.0) != a.blinks(600.0)


def test_a_blink_closes_the_lids_fully_and_reopens_them():
    lids = Eyelids(5)
    blink = lids.blinks(60.0)[0]
    t = np.linspace(blink.onset - 0.05, blink.onset + blink.duration + 0.05, 400)
    angle = lids.targets(t, 0.0)
    assert angle[:, 0].max() == pytest.approx(LID_CLOSED)
    assert angle[0, 0] == 0.0 and angle[-1, 0] == 0.0
    assert lids.is_blinking(blink.onset + 0.4 * blink.duration)


def test_open_lids_follow_the_eyes_tilt():
    lids = Eyelids(5)
    first = lids.blinks(60.0)[0].onset
    t = np.array([first - 0.01])          # between blinks
    up, down = lids.targets(t, [0.3, 0.3]), lids.targets(t, [-0.2, -0.2])
    np.testing.assert_allclose(up, [[-0.3, -0.3]])
    np.testing.assert_allclose(down, [[0.2, 0.2]])


def test_disabled_lids_hold_their_rest_angle_without_blinks():
    lids = Eyelids(5, enabled=False, rest=0.1)
    assert lids.blinks(HOUR) == []
    np.testing.assert_array_equal(lids.targets(np.linspace(0, 100, 1000), 0.4), 0.1)


@pytest.mark.parametrize("kwargs", [dict(rate_per_min=40.0), dict(duration_range=(0.3, 0.1)),
                                    dict(interval_shape=0.0)])
def test_bad_blink_settings_are_refused(kwargs):
    with pytest.raises(InvalidInput):
        Eyelids(0, **kwargs)
