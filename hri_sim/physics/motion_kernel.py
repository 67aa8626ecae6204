"""The human motion's reference rows of one control step as compiled code.

``fill_rows`` computes what hri_sim.physics.human_motion's numpy path computes from
controllers.motion.HumanMotion.sample, controllers.tracking.TrackingReference and
controllers.eyelids.Eyelids.targets, for the neck, eyes and lids at every physics
step of a control step, in one call: the head's quintic, the gaze's path (a
main-sequence saccade, interpolated in its position table, or a ramp), the eyes as
the gaze minus the head, the PD's inverse, the joint ranges, and the lids following
the eyes' reference tilt with the step's blink closure. The numpy path does the same
in a few dozen array operations a step, which cost more than the arithmetic; this
is the same arithmetic (to rounding: tests/test_human_motion.py holds the two
together). Compiled with numba on first use and cached beside this file, as the
PD's kernel is (hri_sim.physics.pd_kernel).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def fill_rows(times, head_c, head_onset, head_duration, gaze_start, gaze_delta, gaze_onset,
              gaze_duration, saccade, a, b, scale, table, velocity_gain, acceleration_gain,
              low, high, closure, lid_rest, lid_gain, lid_closed, lid_low, lid_high,
              lids_enabled, eye_offset, eye_offset_rate, rows):
    """rows[k, :6]: the PD targets of neck and eyes at times[k]; rows[k, 6:8]: the lids'
    (closure[k]: the step's blink closure at the lids' own time k); eye_offset,
    eye_offset_rate (len(times), 4): the eyes' correction and its rate, added to the
    wanted eyes (human_motion's exact counter-rotation)."""
    grid = table.size - 1
    q = np.empty(6)
    qd = np.empty(6)
    qdd = np.empty(6)
    for k in range(times.size):
        t = times[k]
        u = min(max(t - head_onset, 0.0), head_duration)
        for j in range(2):
            c0, c1, c2, c3, c4, c5 = (head_c[0, j], head_c[1, j], head_c[2, j], head_c[3, j],
                                      head_c[4, j], head_c[5, j])
            q[j] = c0 + u * (c1 + u * (c2 + u * (c3 + u * (c4 + u * c5))))
            qd[j] = c1 + u * (2 * c2 + u * (3 * c3 + u * (4 * c4 + u * 5 * c5)))
            qdd[j] = 2 * c2 + u * (6 * c3 + u * (12 * c4 + u * 20 * c5))
        tau = (t - gaze_onset) / gaze_duration
        if tau <= 0.0:
            s, ds, dds = 0.0, 0.0, 0.0
        elif tau >= 1.0:
            s, ds, dds = 1.0, 0.0, 0.0
        elif saccade:
            x = tau * grid
            i = min(int(x), grid - 1)
            s = table[i] + (table[i + 1] - table[i]) * (x - i)
            one = 1.0 - tau
            core = scale * tau ** (a - 2.0) * one ** (b - 2.0)
            ds = core * tau * one / gaze_duration
            dds = core * ((a - 1.0) * one - (b - 1.0) * tau) / (gaze_duration * gaze_duration)
        else:
            s, ds, dds = tau, 1.0 / gaze_duration, 0.0
        for e in range(4):
            q[2 + e] = gaze_start[e] + s * gaze_delta[e] - q[e % 2] + eye_offset[k, e]
            qd[2 + e] = ds * gaze_delta[e] - qd[e % 2] + eye_offset_rate[k, e]
            qdd[2 + e] = dds * gaze_delta[e] - qdd[e % 2]
        for i in range(6):
            r = q[i]
            for j in range(6):
                r += velocity_gain[i, j] * qd[j] + acceleration_gain[i, j] * qdd[j]
            rows[k, i] = min(max(r, low[i]), high[i])
        for lid in range(2):
            if lids_enabled:
                opened = min(max(lid_rest - lid_gain * rows[k, 3 + 2 * lid], lid_low), lid_high)
                rows[k, 6 + lid] = opened + closure[k] * (lid_closed - opened)
            else:
                rows[k, 6 + lid] = lid_rest
