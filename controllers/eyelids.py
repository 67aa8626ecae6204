"""Eyelids: seeded spontaneous blinks and lids that follow the eyes' tilt.

Adults blink spontaneously 10-30 times a minute in conversation (Bentivoglio et
al. 1997, "Analysis of blink rate patterns in normal subjects": mean ~17/min at
rest, ~26/min talking), and a blink lasts 100-400 ms (Caffier et al. 2003,
"Experimental evaluation of human blink dynamics"). The upper lid also follows
vertical eye movements, about one degree per degree (Becker & Fuchs 1988,
"Lid-eye coordination during vertical gaze changes").

One ``Eyelids`` per head. Its blink schedule is drawn lazily, in time order, from
its own generator, so the same seed gives the same blinks however the schedule
is queried. A gaze shift can add a blink to it (``evoke``: the gaze-evoked blinks of
Evinger et al. 1994, controllers.main_sequence); the spontaneous ones are drawn as
they would be without it. ``enabled=False`` is the paper's robot with its eyelid motors lost:
the lids hold their rest angle, no blinks, no following.
"""

from __future__ import annotations

from dataclasses import dataclass

import bisect

import numpy as np

from controllers.errors import InvalidInput

# Lid angles (rad) of mjcf/head: 0 = relaxed open at primary gaze, positive = closing.
LID_CLOSED = 1.15  # the upper lid's edge 8 deg past the lower lid's (README)
LID_RANGE = (-0.6, 1.2)

# A blink's lid command, as fractions of its duration: closing over the first 25 %
# (lids close faster than they open: Evinger et al. 1991), held closed to 50 %,
# reopening by 100 %. With the head's lid motors even a 100 ms blink brings the
# lids together (tests/test_eyelids_physics.py).
_CLOSE_END, _HOLD_END = 0.25, 0.50


@dataclass(frozen=True)
class Blink:
    onset: float     # s
    duration: float  # s


class Eyelids:
    """Blink scheduler and lid targets for a head's upper lids."""

    def __init__(self, rng: np.random.Generator | int | None = None, *, enabled: bool = True,
                 rate_per_min: float | None = None, rate_range: tuple[float, float] = (10.0, 30.0),
                 duration_range: tuple[float, float] = (0.1, 0.4), interval_shape: float = 4.0,
                 n_lids: int = 2, rest: float = 0.0, closed: float = LID_CLOSED,
                 tilt_gain: float = 1.0):
        """
        rng: a dedicated generator (or a seed) for this head's blinks;
        rate_per_min: the mean blink rate; None draws it uniformly from rate_range;
        interval_shape: gamma shape of the intervals between blink onsets (1 would be
            Poisson; 4 gives the fairly regular rhythm of spontaneous blinking);
        tilt_gain: lid angle change per radian of eye tilt (up = lids rise).
        """
        self.rng = np.random.default_rng(rng)
        lo, hi = rate_range
        if not 0 < lo <= hi:
            raise InvalidInput(f"rate_range: expected 0 < low <= high, found {rate_range}")
        if rate_per_min is None:
            rate_per_min = float(self.rng.uniform(lo, hi))
        if not lo <= rate_per_min <= hi:
            raise InvalidInput(f"rate_per_min: expected {lo}..{hi}, found {rate_per_min}")
        d_lo, d_hi = duration_range
        if not 0 < d_lo <= d_hi:
            raise InvalidInput(f"duration_range: expected 0 < low <= high, found {duration_range}")
        if interval_shape <= 0:
            raise InvalidInput(f"interval_shape: expected > 0, found {interval_shape}")
        self.enabled = enabled
        self.rate_per_min = float(rate_per_min)
        self.duration_range = (float(d_lo), float(d_hi))
        self.interval_shape = float(interval_shape)
        self.n_lids = n_lids
        self.rest = float(rest)
        self.closed = float(closed)
        self.tilt_gain = float(tilt_gain)
        self._blinks: list[Blink] = []
        self._onsets: list[float] = []   # the blinks' onsets, for bisection
        self._next_onset = self._interval()  # the first blink comes after one interval
        self._longest = self.duration_range[1]   # the longest blink in the schedule

    def _interval(self) -> float:
        mean = 60.0 / self.rate_per_min
        return float(self.rng.gamma(self.interval_shape, mean / self.interval_shape))

    def _extend(self, t_end: float) -> None:
        while self._next_onset <= t_end:
            onset = self._next_onset
            duration = float(self.rng.uniform(*self.duration_range))
            self._blinks.append(Blink(onset, duration))
            self._onsets.append(onset)
            # No blink starts before the previous one has ended.
            self._next_onset = onset + max(self._interval(), duration)

    def evoke(self, onset: float, duration: float) -> bool:
        """Add a blink at ``onset`` lasting ``duration`` s (one that comes with a gaze
        shift), unless another blink is on then; whether it was added. The spontaneous
        blinks are drawn exactly as without it."""
        if not (np.isfinite(onset) and np.isfinite(duration) and duration > 0):
            raise InvalidInput(f"evoked blink: expected a finite onset and a duration > 0, "
                               f"found {onset!r}, {duration!r}")
        if not self.enabled:
            return False
        self._extend(onset + duration)       # every blink that could overlap is drawn
        first = bisect.bisect_left(self._onsets, onset - self._longest)
        for b in self._blinks[first:]:
            if b.onset > onset + duration:
                break
            if b.onset + b.duration >= onset:
                return False
        i = bisect.bisect_right(self._onsets, onset)
        self._blinks.insert(i, Blink(float(onset), float(duration)))
        self._onsets.insert(i, float(onset))
        self._longest = max(self._longest, float(duration))
        return True

    def blinks(self, t_end: float) -> list[Blink]:
        """All blinks with onset up to t_end (s); empty when disabled."""
        return self._blinks[:self.count(t_end)]

    def count(self, t_end: float) -> int:
        """How many blinks start at or before t_end (s), without listing them."""
        if not self.enabled:
            return 0
        self._extend(t_end)
        return bisect.bisect_right(self._onsets, t_end)

    def closure(self, times: np.ndarray) -> np.ndarray:
        """Commanded closure in [0, 1] at each time (0 open, 1 closed)."""
        times = np.atleast_1d(np.asarray(times, dtype=float))
        out = np.zeros(times.shape)
        if not self.enabled or times.size == 0:
            return out
        t_max = float(times.max())
        self._extend(t_max)
        t_min = float(times.min())
        # Onsets are in time order: start at the first blink that can still be on at
        # t_min (none lasts longer than the longest duration), stop past t_max.
        first = bisect.bisect_left(self._onsets, t_min - self._longest)
        for b in self._blinks[first:]:
            if b.onset > t_max:
                break
            if b.onset + b.duration < t_min:
                continue
            s = (times - b.onset) / b.duration
            c = np.where(s < _CLOSE_END, s / _CLOSE_END,
                         np.where(s < _HOLD_END, 1.0, (1.0 - s) / (1.0 - _HOLD_END)))
            np.maximum(out, np.where((s >= 0) & (s <= 1), c, 0.0), out=out)
        return out

    def is_blinking(self, t: float) -> bool:
        """Whether a blink is in progress at time t."""
        return bool(self.closure(np.array([t]))[0] > 0.0)

    def targets(self, times: np.ndarray, eye_tilt: np.ndarray | float) -> np.ndarray:
        """(len(times), n_lids) lid angle targets at each time for the eyes' tilt targets.

        eye_tilt: each lid's eye tilt target (rad, up positive), scalar or (n_lids,), or
        (len(times), n_lids) for targets that move within the step.
        With the lids enabled: open = rest - tilt_gain * eye_tilt, then each blink
        moves them towards ``closed``. Disabled: ``rest`` always.
        """
        times = np.atleast_1d(np.asarray(times, dtype=float))
        if not self.enabled:
            return np.full((times.size, self.n_lids), self.rest)
        tilt = np.asarray(eye_tilt, dtype=float)
        if tilt.ndim == 2:
            if tilt.shape != (times.size, self.n_lids):
                raise InvalidInput(f"eye_tilt: expected ({times.size}, {self.n_lids}) rows, "
                                   f"found {tilt.shape}")
            open_ = np.clip(self.rest - self.tilt_gain * tilt, *LID_RANGE)
            return open_ + self.closure(times)[:, None] * (self.closed - open_)
        if tilt.shape != (self.n_lids,):
            tilt = np.broadcast_to(tilt, (self.n_lids,))
        # np.clip, written out (this runs once a control step)
        open_ = np.minimum(np.maximum(self.rest - self.tilt_gain * tilt, LID_RANGE[0]), LID_RANGE[1])
        c = self.closure(times)[:, None]
        return open_[None, :] + c * (self.closed - open_[None, :])
