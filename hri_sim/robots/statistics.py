"""A robot session's own statistics: how the head followed its commands.

From the samples a RobotBody took (the goal, the target sent, the pose read back, all
in degrees) and the robot's timed calls:

- ``robot_settle_s_median`` / ``_p90``: how late the head got there: for each new
  goal (a gaze switch, or a new look-away point), the time from its command to the
  first pose read within the eye-contact tolerance of it; ``robot_unsettled_goals``:
  goals the next one replaced before the head got there.
- ``robot_following_settled``: of the steps that end at least ``SETTLE_S`` after
  their goal was commanded, the fraction whose last pose is within the tolerance of
  it (``robot_settled_steps`` of them): does the head follow its commands, once it
  has had time to?
- ``robot_goal_error_deg_median`` / ``_p90``: the pose read against the goal, every
  sample.
- round trips (``robot_pose_ms_*``, ``robot_target_ms_*``), commands sent late, and
  the safety layer's counts.
"""

from __future__ import annotations

import numpy as np

#: The head's settling time (s) stated in docs/robots.md, about three control steps:
#: the Reachy Mini simulator's head, streamed a 20 deg gaze change as the bridge does,
#: was within the 5 deg eye-contact tolerance of it 0.52 s after the command (median,
#: 0.69 s at most, 10 changes, ``hri-sim bench robot`` on a loaded 2-core machine);
#: within 5 % of the change took longer, 1.8 s (median), there.
SETTLE_S = 1.1


def _median(values) -> float | None:
    a = np.asarray(values, dtype=float)
    return float(np.median(a)) if a.size else None


def _percentile(values, q: float) -> float | None:
    a = np.asarray(values, dtype=float)
    return float(np.percentile(a, q)) if a.size else None


def settle_times(t: np.ndarray, error: np.ndarray, changes: list[tuple[float, int]],
                 tolerance_deg: float) -> tuple[list[float], int]:
    """For each goal change (time, first sample index): the time from it to the first
    sample within ``tolerance_deg`` of the goal, before the next change; and how many
    changes were never reached."""
    times, unsettled = [], 0
    ends = [index for _, index in changes[1:]] + [len(t)]
    for (t_change, first), end in zip(changes, ends):
        within = np.nonzero(error[first:end] <= tolerance_deg)[0]
        if within.size:
            times.append(float(t[first + within[0]] - t_change))
        else:
            unsettled += 1
    return times, unsettled


def following(t: np.ndarray, step: np.ndarray, error: np.ndarray,
              changes: list[tuple[float, int]], tolerance_deg: float,
              settle_s: float = SETTLE_S) -> tuple[float | None, int]:
    """Of the steps whose last sample is ``settle_s`` or more after the last goal change
    before it, the fraction within ``tolerance_deg``; and how many such steps."""
    if not len(t):
        return None, 0
    last = np.nonzero(np.append(step[1:] != step[:-1], True))[0]   # each step's last sample
    change_t = np.array([c for c, _ in changes])
    change_at = np.array([i for _, i in changes])
    ok = n = 0
    for i in last:
        before = change_t[change_at <= i]
        if before.size and t[i] - before[-1] >= settle_s:
            n += 1
            ok += int(error[i] <= tolerance_deg)
    return (ok / n if n else None), n


def robot_statistics(body) -> dict:
    """The summary's robot fields of a RobotBody after its session."""
    s = body.completed_samples()
    kept = len(s["t"])
    changes = [(t, i) for t, i in body.changes if i < kept]
    settle, unsettled = settle_times(s["t"], s["goal_error_deg"], changes, body.tolerance_deg)
    follow, settled_steps = following(s["t"], s["step"], s["goal_error_deg"], changes,
                                      body.tolerance_deg)
    trips = body.robot.round_trips_ms
    late = np.asarray(body.command_late_ms, dtype=float)
    return {
        "robot_samples": kept,
        "robot_goals": len(changes),
        "robot_settle_s_median": _median(settle),
        "robot_settle_s_p90": _percentile(settle, 90),
        "robot_unsettled_goals": unsettled,
        "robot_following_settled": follow,
        "robot_settled_steps": settled_steps,
        "robot_settle_s_stated": SETTLE_S,
        "robot_goal_error_deg_median": _median(s["goal_error_deg"]),
        "robot_goal_error_deg_p90": _percentile(s["goal_error_deg"], 90),
        "robot_pose_ms_median": _median(trips["pose"]),
        "robot_pose_ms_p99": _percentile(trips["pose"], 99),
        "robot_target_ms_median": _median(trips["target"]),
        "robot_target_ms_p99": _percentile(trips["target"], 99),
        "robot_command_late_ms_median": _median(late),
        "robot_command_late_ms_max": float(late.max()) if late.size else None,
        **{f"robot_{name}": int(count) for name, count in body.counts.items()},
        "robot_lost_after_s": body.lost_after,
    }
