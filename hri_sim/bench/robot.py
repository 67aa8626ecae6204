"""``hri-sim bench robot``: a robot's command round trip and its head's settling.

Against a running robot (or its maker's simulator): the round trip of each call the
session's loop makes (a target sent, a pose read), and, for gaze changes of
``step_deg`` of yaw, the time from the command to the first pose read within 5 % of
the change (and within the session's 5 deg eye-contact tolerance), the head reading
back its pose as fast as it answers. Two ways of commanding the change: the target at
once, and the target the bridge streams (rate-limited, hri_sim.robots.safety).
Wall times: the robot runs in real time.
"""

from __future__ import annotations

import time

import numpy as np

from hri_sim.bench.machine import describe_machine
from hri_sim.bench.stats import timing_row
from hri_sim.robots.reachy_mini import ROBOTS
from hri_sim.robots.safety import MAX_SPEED_DEG_S, RateLimiter, head_angles
from hri_sim.robots.session import go_neutral

#: The head is given this long to settle before a change is counted as never settled (s).
SETTLE_LIMIT_S = 5.0
#: The session's eye-contact tolerance (hri_sim.session.config, eye_contact_tolerance_deg).
TOLERANCE_DEG = 5.0


def settle(robot, start: float, end: float, limited: bool) -> tuple[float | None, float | None]:
    """One yaw change from ``start`` to ``end`` deg, the head at ``start``: seconds from
    the command to the first pose within 5 % of the change, and within TOLERANCE_DEG."""
    within_5pc = within_tol = None
    limiter = RateLimiter(MAX_SPEED_DEG_S, start=(start, 0.0))
    t0 = last = time.monotonic()
    if not limited:
        robot.set_target(end, 0.0)
    while time.monotonic() - t0 < SETTLE_LIMIT_S:
        now = time.monotonic()
        if limited:
            target, _ = limiter.step((end, 0.0), now - last)
            robot.set_target(*target)
        last = now
        yaw, _ = head_angles(robot.head_pose()[:3, 0])
        error = abs(yaw - end)
        if within_tol is None and error <= TOLERANCE_DEG:
            within_tol = time.monotonic() - t0
        if error <= 0.05 * abs(end - start):
            within_5pc = time.monotonic() - t0
            break
    return within_5pc, within_tol


def run(url: str, robot: str = "reachy-mini", changes: int = 10, step_deg: float = 20.0,
        calls: int = 200, out=print) -> dict:
    """Time ``calls`` round trips of each kind, then ``changes`` gaze changes each way."""
    head = ROBOTS[robot](url)
    status = head.connect()
    out(f"machine: {describe_machine()}")
    out(f"robot: {robot} at {head.url}, daemon {status.get('version')}"
        f"{' (simulation)' if status.get('simulation_enabled') else ''}; wall times")
    go_neutral(head)
    for _ in range(calls):
        head.set_target(0.0, 0.0)
        head.head_pose()
    out(timing_row("set_target round trip", head.round_trips_ms["target"]))
    out(timing_row("head pose round trip", head.round_trips_ms["pose"]))
    results = {"target_ms": list(head.round_trips_ms["target"]),
               "pose_ms": list(head.round_trips_ms["pose"])}
    for limited in (False, True):
        five, tol = [], []
        for k in range(changes):
            start, end = (0.0, step_deg) if k % 2 == 0 else (step_deg, 0.0)
            a, b = settle(head, start, end, limited)
            five.append(np.nan if a is None else a)
            tol.append(np.nan if b is None else b)
            time.sleep(0.5)                       # the head still at its new pose
        name = f"rate-limited to {MAX_SPEED_DEG_S:g} deg/s" if limited else "target at once"
        for label, values in (("to within 5 %", five), (f"to within {TOLERANCE_DEG:g} deg", tol)):
            a = np.asarray(values)
            done = a[np.isfinite(a)]
            out(f"{step_deg:g} deg change, {name}, {label}: median "
                f"{np.median(done) if done.size else float('nan'):.3f} s, max "
                f"{done.max() if done.size else float('nan'):.3f} s, "
                f"{a.size - done.size}/{a.size} not settled in {SETTLE_LIMIT_S:g} s")
        results["limited" if limited else "at_once"] = {"within_5pc_s": five, "within_tol_s": tol}
    go_neutral(head)
    head.close()
    return results
