"""The human main sequence: how long a gaze shift lasts, how fast it peaks, the shape of
its velocity, how much the head turns in it and how fast, and when a blink comes with it.

Pure functions of the shift's amplitude (degrees) and the profiles they give, in
seconds and degrees. The figures and where they come from:

- Saccade duration ``D = 2.2 ms/deg * A + 21 ms`` (Carpenter 1988, *Movements of the
  Eyes*, 2nd ed.: the line through normal subjects' durations).
- Peak velocity ``Vp = Vmax (1 - exp(-A / C))``, the saturating exponential Baloh et
  al. 1975 ("Quantitative measurement of saccade amplitude, duration and velocity",
  Neurology 25:1065) fitted, with ``Vmax = 600 deg/s`` (the middle of the 500-700
  deg/s at which human peak velocities saturate) and ``C = 8 deg``. C is ours: with
  Carpenter's durations it gives a ratio of peak to mean velocity of 1.6-1.85 over
  5-40 deg, the range smooth bell-shaped profiles have (a symmetric minimum-jerk
  profile: 1.875): 279 deg/s at 5 deg, 428 at 10, 551 at 20, 596 at 40.
- The velocity profile's skew: human saccades accelerate over about half of a short
  saccade and over a smaller part of a long one, the deceleration growing with
  duration (Van Opstal & Van Gisbergen 1987, "Skewness of saccadic velocity profiles",
  Vision Res 27:731). We let the time to peak velocity fall linearly from half the
  duration at 30 ms to a third at 110 ms (our reading of that trend), and take the
  least skew at which a smooth profile (below) can have the peak velocity above.
- Eye-head coordination: shifts within the eyes' comfortable range are eyes only;
  beyond it the head turns by the excess (the eye-only range, 15-20 deg in people:
  Stahl 1999, Exp Brain Res 126:41; no head contribution below 20 deg with the eyes
  centred, and a share that grows linearly with amplitude beyond: Freedman & Sparks
  1997, J Neurophysiol 77:2328; Guitton & Volle 1987, J Neurophysiol 58:427).
  ``HEAD_SHARE_BAND`` is that band: the head's part of a shift of A degrees lies
  between the excess over 20 deg and the excess over 15 deg.
- Head movements in gaze shifts are slower and longer than the saccade (Guitton &
  Volle 1987; Zangemeister, Jones & Stark 1981, "Dynamics of head movement
  trajectories: main sequence relationship", Exp Neurol 71:76): a smooth
  minimum-jerk trajectory lasting ``150 ms + 6 ms/deg * A_head`` (ours, in that
  range), which gives peak head velocities of 50-200 deg/s for 5-40 deg head turns.
- Gaze-evoked blinks: the lid-closing muscle fires with 97 % of saccadic gaze shifts
  larger than 33 deg, starting with the movement (Evinger et al. 1994, "Not looking
  while leaping", Exp Brain Res 100:337). Below that we let the probability fall
  linearly to 0 at the eye-only range (ours: Evinger et al. report large shifts).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from controllers.errors import InvalidInput

DURATION_SLOPE_S_PER_DEG = 0.0022      # Carpenter 1988
DURATION_INTERCEPT_S = 0.021
PEAK_VELOCITY_MAX_DEG_S = 600.0        # Baloh et al. 1975's saturating exponential
PEAK_VELOCITY_SCALE_DEG = 8.0          # ours (see the module docstring)
#: Time to peak velocity as a fraction of the duration: 1/2 at 30 ms, 1/3 at 110 ms.
SKEW_SHORT, SKEW_LONG, SKEW_SHORT_S, SKEW_LONG_S = 0.5, 1.0 / 3.0, 0.030, 0.110
#: The eyes' comfortable range: shifts up to it are eyes only (15-20 deg; the middle).
EYE_ONLY_RANGE_DEG = 17.5
#: The head's part of a shift lies between the excess over the first and over the second.
HEAD_SHARE_BAND = (20.0, 15.0)
HEAD_DURATION_INTERCEPT_S, HEAD_DURATION_SLOPE_S_PER_DEG = 0.150, 0.006
#: Evinger et al. 1994: a blink with 97 % of gaze shifts larger than 33 deg.
BLINK_PROBABILITY_LARGE, BLINK_LARGE_DEG = 0.97, 33.0


def _amplitude(amplitude_deg: float) -> float:
    a = float(amplitude_deg)
    if not (math.isfinite(a) and a >= 0.0):
        raise InvalidInput(f"amplitude: expected a finite angle >= 0 deg, found {amplitude_deg!r}")
    return a


def saccade_duration_s(amplitude_deg: float) -> float:
    """Carpenter's line: 2.2 ms a degree plus 21 ms."""
    return DURATION_SLOPE_S_PER_DEG * _amplitude(amplitude_deg) + DURATION_INTERCEPT_S


def saccade_peak_velocity_deg_s(amplitude_deg: float) -> float:
    """Baloh et al.'s saturating exponential, Vmax (1 - exp(-A / C))."""
    return PEAK_VELOCITY_MAX_DEG_S * -math.expm1(-_amplitude(amplitude_deg) / PEAK_VELOCITY_SCALE_DEG)


def saccade_skew(duration_s: float) -> float:
    """The wanted time to peak velocity as a fraction of the duration."""
    f = (duration_s - SKEW_SHORT_S) / (SKEW_LONG_S - SKEW_SHORT_S)
    return SKEW_SHORT + min(max(f, 0.0), 1.0) * (SKEW_LONG - SKEW_SHORT)


def head_amplitude_band_deg(amplitude_deg: float) -> tuple[float, float]:
    """The human band of the head's part of a gaze shift of this amplitude (deg)."""
    a = _amplitude(amplitude_deg)
    return tuple(max(0.0, a - eor) for eor in HEAD_SHARE_BAND)


def head_duration_s(head_amplitude_deg: float) -> float:
    """How long the head's minimum-jerk turn lasts."""
    return HEAD_DURATION_INTERCEPT_S + HEAD_DURATION_SLOPE_S_PER_DEG * _amplitude(head_amplitude_deg)


def gaze_evoked_blink_probability(amplitude_deg: float) -> float:
    """The chance that a blink comes with a gaze shift of this amplitude."""
    a = _amplitude(amplitude_deg)
    f = (a - EYE_ONLY_RANGE_DEG) / (BLINK_LARGE_DEG - EYE_ONLY_RANGE_DEG)
    return BLINK_PROBABILITY_LARGE * min(max(f, 0.0), 1.0)


# -- the saccade's velocity profile -------------------------------------------------------
def _log_beta(a: float, b: float) -> float:
    return math.lgamma(a) + math.lgamma(b) - math.lgamma(a + b)


def _beta_peak(mode: float, k: float) -> float:
    """The peak of the Beta(1 + mode k, 1 + (1 - mode) k) density (at its mode)."""
    a, b = 1.0 + mode * k, 1.0 + (1.0 - mode) * k
    return math.exp((a - 1.0) * math.log(mode) + (b - 1.0) * math.log1p(-mode) - _log_beta(a, b))


def _least_k(mode: float) -> float:
    """The least k with both Beta exponents >= 2 (zero velocity and finite acceleration
    at both ends)."""
    return max(1.0 / mode, 1.0 / (1.0 - mode))


def _bisect(f, low: float, high: float, steps: int = 60) -> float:
    """A root of an increasing f on [low, high] (f(low) <= 0 <= f(high))."""
    for _ in range(steps):
        mid = 0.5 * (low + high)
        low, high = (mid, high) if f(mid) < 0.0 else (low, mid)
    return 0.5 * (low + high)


def beta_shape(skew: float, peak_ratio: float) -> tuple[float, float]:
    """Beta exponents (a, b >= 2) whose density peaks at ``skew`` (time to peak over
    duration) with the value ``peak_ratio`` (peak over mean velocity). Where no such
    profile peaks that early with so low a peak, the skew moves towards 1/2 until one
    does: the peak velocity is the main sequence's, the skew as near as it can be."""
    if not (0.0 < skew <= 0.5 and 1.5 <= peak_ratio < 20.0):
        raise InvalidInput(f"profile: expected 0 < skew <= 0.5 and 1.5 <= peak ratio < 20, "
                           f"found {skew!r}, {peak_ratio!r}")
    mode = skew
    if _beta_peak(mode, _least_k(mode)) > peak_ratio:
        # The least peak, at the least k, falls as the mode moves to 1/2 (1.5 there).
        mode = _bisect(lambda m: peak_ratio - _beta_peak(m, _least_k(m)), skew, 0.5)
        mode = min(max(mode, skew), 0.5)
    k_low = _least_k(mode)
    k_high = k_low
    while _beta_peak(mode, k_high) < peak_ratio:
        k_high *= 2.0
    k = _bisect(lambda kk: _beta_peak(mode, kk) - peak_ratio, k_low, k_high)
    return 1.0 + mode * k, 1.0 + (1.0 - mode) * k


@lru_cache(maxsize=4096)
def _human_shape(amplitude_deg: float) -> tuple[float, float]:
    """The Beta exponents of a main-sequence saccade, per hundredth of a degree (the shape
    changes far less than that from one to the next; shared by every saccade of it)."""
    duration = saccade_duration_s(amplitude_deg)
    ratio = saccade_peak_velocity_deg_s(amplitude_deg) * duration / amplitude_deg
    return beta_shape(saccade_skew(duration), max(ratio, 1.5))


_GRID = 1024
POSITION_GRID = _GRID
_GRID_X = np.linspace(0.0, 1.0, _GRID + 1)


@lru_cache(maxsize=512)
def _cumulative(a: float, b: float) -> np.ndarray:
    """The Beta(a, b) distribution function on a fine grid of [0, 1] (trapezoids on the
    density, exact at both ends), for positions by interpolation."""
    x = _GRID_X
    pdf = np.exp((a - 1.0) * np.log(np.maximum(x, 1e-300)) + (b - 1.0) * np.log(np.maximum(1.0 - x, 1e-300)))
    cdf = np.concatenate([[0.0], np.cumsum(0.5 * (pdf[1:] + pdf[:-1]))])
    return cdf / cdf[-1]


@dataclass(frozen=True)
class SaccadeProfile:
    """A saccade's normalised time course: its position s(tau) runs from 0 to 1 as tau
    = (t - onset) / duration does, with a Beta(a, b) density as its velocity."""

    amplitude_deg: float
    duration_s: float
    a: float
    b: float

    @classmethod
    def human(cls, amplitude_deg: float) -> "SaccadeProfile":
        """The main sequence's saccade of this amplitude: its duration, peak velocity and skew."""
        a = _amplitude(amplitude_deg)
        if a <= 0.0:
            return cls(0.0, saccade_duration_s(0.0), 3.0, 3.0)
        return cls(a, saccade_duration_s(a), *_human_shape(max(round(a, 2), 0.01)))

    @property
    def peak_velocity_deg_s(self) -> float:
        mode = (self.a - 1.0) / (self.a + self.b - 2.0)
        a, b = self.a, self.b
        peak = math.exp((a - 1.0) * math.log(mode) + (b - 1.0) * math.log1p(-mode) - _log_beta(a, b))
        return peak * self.amplitude_deg / self.duration_s

    @property
    def density_scale(self) -> float:
        """1 / B(a, b): the velocity profile is this times tau^(a-1) (1-tau)^(b-1)."""
        return math.exp(-_log_beta(self.a, self.b))

    def position_table(self) -> np.ndarray:
        """s on POSITION_GRID + 1 evenly spaced tau in [0, 1] (positions interpolate it)."""
        return _cumulative(self.a, self.b)

    @property
    def skew(self) -> float:
        """The time to peak velocity over the duration."""
        return (self.a - 1.0) / (self.a + self.b - 2.0)

    def evaluate(self, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """s, ds/dt and d2s/dt2 (per second) at normalised times tau (clipped to [0, 1])."""
        tau = np.clip(np.asarray(tau, dtype=float), 0.0, 1.0)
        a, b, d = self.a, self.b, self.duration_s
        s = np.interp(tau, _GRID_X, _cumulative(a, b))
        norm = self.density_scale
        one = 1.0 - tau
        # tau^(a-2) (1-tau)^(b-2) with a, b >= 2 is finite on [0, 1].
        core = norm * np.power(tau, a - 2.0) * np.power(one, b - 2.0)
        velocity = core * tau * one / d
        acceleration = core * ((a - 1.0) * one - (b - 1.0) * tau) / (d * d)
        return s, velocity, acceleration


# -- the head's minimum-jerk turn ----------------------------------------------------------
_DERIVATIVE = np.arange(1.0, 6.0)                # d/du of u^1..u^5
_SECOND = np.array([2.0, 6.0, 12.0, 20.0])      # d2/du2 of u^2..u^5

@dataclass(frozen=True)
class Quintic:
    """A fifth-order polynomial per component from (p0, v0, a0) to (p1, 0, 0) in ``duration``
    seconds: the minimum-jerk trajectory when it starts at rest, and a smooth hand-over
    when a new turn starts while the last is still moving."""

    onset: float
    duration: float
    coefficients: np.ndarray     # (6, n): p(t) = sum c_i (t - onset)^i

    @classmethod
    def between(cls, onset: float, duration: float, p0, v0, a0, p1) -> "Quintic":
        if not duration > 0.0:
            raise InvalidInput(f"duration: expected > 0 s, found {duration!r}")
        p0, v0, a0, p1 = (np.asarray(x, dtype=float) for x in (p0, v0, a0, p1))
        T = float(duration)
        # p(u) = p0 + v0 u + a0 u^2 / 2 + c3 u^3 + c4 u^4 + c5 u^5, and at u = T the
        # position p1 with no velocity and no acceleration.
        m = np.array([[T ** 3, T ** 4, T ** 5], [3 * T ** 2, 4 * T ** 3, 5 * T ** 4],
                      [6 * T, 12 * T ** 2, 20 * T ** 3]])
        rhs = np.stack([p1 - p0 - v0 * T - 0.5 * a0 * T * T, -v0 - a0 * T, -a0])
        c3, c4, c5 = np.linalg.solve(m, rhs)
        return cls(onset, T, np.stack([p0, v0, 0.5 * a0, c3, c4, c5]))

    @property
    def end(self) -> float:
        return self.onset + self.duration

    def evaluate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position, velocity and acceleration at times t (from the onset on), each
        (len(t), n); at rest at p1 after the end."""
        u = np.clip(np.asarray(t, dtype=float) - self.onset, 0.0, self.duration)
        powers = np.vander(u, 6, increasing=True)            # 1, u, ..., u^5
        c = self.coefficients
        return (powers @ c, powers[:, :5] @ (c[1:] * _DERIVATIVE[:, None]),
                powers[:, :4] @ (c[2:] * _SECOND[:, None]))
