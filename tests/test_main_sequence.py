"""The human main sequence (controllers.main_sequence) against the cited curves, and the
motion layer's trajectories (controllers.motion) on it: pure maths, no physics."""

import math

import numpy as np
import pytest

from controllers import main_sequence as ms
from controllers.errors import InvalidInput
from controllers.motion import HumanMotion, check_motion
from controllers.tracking import TrackingReference

AMPLITUDES = np.arange(5.0, 40.5, 2.5)


def test_duration_is_carpenters_line():
    # Carpenter 1988: 2.2 ms/deg * A + 21 ms.
    for a, d_ms in ((0.0, 21.0), (10.0, 43.0), (40.0, 109.0)):
        assert ms.saccade_duration_s(a) * 1e3 == pytest.approx(d_ms)


def test_peak_velocity_grows_and_saturates_within_500_to_700_deg_s():
    v = np.array([ms.saccade_peak_velocity_deg_s(a) for a in AMPLITUDES])
    assert np.all(np.diff(v) > 0)
    assert 500.0 <= v[-1] <= 700.0            # Baloh et al. 1975's saturation
    assert ms.saccade_peak_velocity_deg_s(1e4) == pytest.approx(ms.PEAK_VELOCITY_MAX_DEG_S)


@pytest.mark.parametrize("amplitude", AMPLITUDES)
def test_a_profile_has_the_main_sequence_duration_peak_and_amplitude(amplitude):
    p = ms.SaccadeProfile.human(amplitude)
    assert p.duration_s == pytest.approx(ms.saccade_duration_s(amplitude))
    assert p.peak_velocity_deg_s == pytest.approx(ms.saccade_peak_velocity_deg_s(amplitude), rel=1e-3)
    tau = np.linspace(0.0, 1.0, 20001)
    s, v, acc = p.evaluate(tau)
    assert s[0] == 0.0 and s[-1] == pytest.approx(1.0)
    assert np.all(np.diff(s) >= -1e-12)
    # The velocity integrates to the whole shift, starts and ends at rest, and its
    # peak (in deg/s) is the main sequence's.
    assert np.trapezoid(v, tau * p.duration_s) == pytest.approx(1.0, rel=1e-4)
    assert v[0] == 0.0 and v[-1] == pytest.approx(0.0, abs=1e-9)
    assert v.max() * amplitude == pytest.approx(p.peak_velocity_deg_s, rel=1e-3)
    # The acceleration is the velocity's derivative.
    dv = np.gradient(v, tau * p.duration_s)
    assert np.max(np.abs(dv - acc)[100:-100]) < 1e-3 * np.max(np.abs(acc))


def test_large_saccades_decelerate_longer_than_they_accelerate():
    small, large = ms.SaccadeProfile.human(5.0), ms.SaccadeProfile.human(40.0)
    assert small.skew == pytest.approx(0.5, abs=0.05)
    assert large.skew < 0.45                   # the peak comes early: a long deceleration
    assert large.skew < small.skew


def test_the_head_turns_only_beyond_the_eyes_range_and_within_the_band():
    assert ms.head_amplitude_band_deg(10.0) == (0.0, 0.0)
    low, high = ms.head_amplitude_band_deg(40.0)
    assert (low, high) == (20.0, 25.0)
    for a in AMPLITUDES:
        excess = max(0.0, a - ms.EYE_ONLY_RANGE_DEG)      # the gaze controller's rule
        low, high = ms.head_amplitude_band_deg(a)
        assert low <= excess <= high


def test_head_turns_are_smooth_with_human_velocities():
    for head_deg in (5.0, 10.0, 20.0, 40.0):
        d = ms.head_duration_s(head_deg)
        q = ms.Quintic.between(0.0, d, [0.0], [0.0], [0.0], [math.radians(head_deg)])
        t = np.linspace(0.0, d, 2001)
        p, v, _ = q.evaluate(t)
        assert p[-1, 0] == pytest.approx(math.radians(head_deg))
        peak = math.degrees(v.max())
        assert 30.0 <= peak <= 300.0            # tens to a few hundred deg/s
        assert peak == pytest.approx(1.875 * head_deg / d, rel=1e-3)  # minimum jerk


def test_gaze_evoked_blinks_come_with_large_shifts():
    assert ms.gaze_evoked_blink_probability(10.0) == 0.0
    assert ms.gaze_evoked_blink_probability(40.0) == pytest.approx(0.97)   # Evinger et al.
    assert 0.0 < ms.gaze_evoked_blink_probability(25.0) < 0.97


@pytest.mark.parametrize("bad", [-1.0, float("nan"), float("inf")])
def test_bad_amplitudes_are_refused(bad):
    with pytest.raises(InvalidInput, match="amplitude"):
        ms.saccade_duration_s(bad)


def test_check_motion_refuses_an_unknown_motion():
    assert check_motion("human") == "human"
    with pytest.raises(InvalidInput, match="motion: expected one of step, human"):
        check_motion("fast")


def _motion(seed=0):
    return HumanMotion(np.zeros(2), np.zeros((2, 2)), rng=np.random.default_rng(seed), step_s=1 / 3)


def test_a_large_shift_is_a_saccade_with_the_head_finishing_and_the_eyes_counter_rotating():
    m = _motion()
    neck, eyes = np.radians([12.5, 0.0]), np.radians([[17.5, 0.0], [17.5, 0.0]])
    shift = m.retarget(0.0, neck, eyes)
    assert shift.amplitude_deg == pytest.approx(30.0)
    assert shift.duration_s == pytest.approx(ms.saccade_duration_s(30.0))
    t = np.linspace(0.0, 0.5, 3001)
    q, qd, _ = m.sample(t)
    gaze = q[:, 0] + q[:, 2]                              # the left eye's pan in the base
    landed = t >= shift.duration_s
    assert np.allclose(gaze[landed], math.radians(30.0), atol=1e-6)   # gaze held on target
    assert np.degrees(np.max(qd[:, 0] + qd[:, 2])) == pytest.approx(shift.peak_velocity_deg_s, rel=1e-2)
    # The head is still turning when the saccade lands; the eyes turn back against it.
    assert q[landed][0, 0] < neck[0] - math.radians(1.0)
    assert np.all(qd[landed][:50, 2] < 0)
    assert q[-1, 0] == pytest.approx(neck[0]) and q[-1, 2] == pytest.approx(eyes[0, 0])
    assert np.degrees(qd[:, 0].max()) < 300.0


def test_a_small_target_move_is_followed_smoothly_not_by_a_saccade():
    m = _motion()
    assert m.retarget(0.0, np.zeros(2), np.radians([[0.5, 0.0], [0.5, 0.0]])) is None
    assert m.shifts == []
    q, qd, _ = m.sample(np.array([1 / 6]))
    assert math.degrees(q[0, 2]) == pytest.approx(0.25)


def test_same_seed_gives_the_same_shifts_and_blinks():
    def shifts(seed):
        m = _motion(seed)
        for k in range(40):
            pan = math.radians(30.0 if k % 2 else 0.0)
            m.retarget(k / 3, np.array([pan - math.radians(17.5) if k % 2 else 0.0, 0.0]),
                       np.full((2, 2), 0.0) + np.array([[math.radians(17.5) if k % 2 else 0.0, 0.0]] * 2))
        return [(s.onset, s.blink_duration_s) for s in m.shifts]
    assert shifts(3) == shifts(3)
    assert shifts(3) != shifts(4)
    assert any(b is not None for _, b in shifts(3))


def test_tracking_targets_make_a_pd_plant_follow_the_trajectory():
    # A single joint M q'' + D q' = Kp (r - q) - Kd q', integrated finely: with the
    # inverted targets it follows a saccade to a hundredth of a degree.
    kp, kd, damping, mass = 40.0, 0.6, 0.02, 0.002
    ref = TrackingReference(np.array([[kp]]), np.array([[kd]]), np.array([damping]), np.array([[mass]]))
    p = ms.SaccadeProfile.human(20.0)
    dt = 1e-5
    t = np.arange(0.0, 0.2, dt)
    s, v, a = p.evaluate(t / p.duration_s)
    amp = math.radians(20.0)
    r = ref.targets((s * amp)[:, None], (v * amp)[:, None], (a * amp)[:, None])[:, 0]
    q = qd = 0.0
    worst = 0.0
    for k in range(t.size):
        qdd = (kp * (r[k] - q) - kd * qd - damping * qd) / mass
        qd += qdd * dt
        q += qd * dt
        worst = max(worst, abs(q - s[k] * amp))
    assert math.degrees(worst) < 0.05
    with pytest.raises(InvalidInput, match="kp_c"):
        TrackingReference(np.zeros((1, 1)), np.ones((1, 1)), np.ones(1), np.ones((1, 1)))
