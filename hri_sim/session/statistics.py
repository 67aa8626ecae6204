"""Session statistics, computed in one place from the per-step signals.

``summary.json``, ``hri-sim inspect`` (from a recording), the study's rows and its
figures all call :func:`summarize`, so a statistic is never computed two ways.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Fields of a summary that depend on the wall clock, not on the seed. (With the
#: miqp backend on a loaded machine, time-outs and so the decisions themselves can
#: depend on it too; the exact backend never times out.)
TIMING_FIELDS = ("mpc_solve_ms_median", "mpc_solve_ms_p99", "deadline_misses", "wall_s",
                 "realtime_factor", "perception_frame_ms_median")


#: What a summary says of the session itself, before its statistics.
SESSION_FIELDS = ("goal", "policy", "seed", "seconds", "physics_hz", "kinematic", "backend",
                  "eyelids", "perception", "perception_camera", "appearance",
                  "human_gaze_switch_rate", "human_look_away_rate", "human_look_back_rate",
                  "wizard_delay_steps", "wizard_error", "horizon", "control_horizon",
                  "eye_contact_tolerance_deg", "scene", "solver", "model_changes",
                  "participant_model", "robot_gaze_input", "motion")
#: What a summary says of a rendered recording (its frames depend on them).
RENDER_FIELDS = ("fps", "width", "height")


#: What a summary says of the solves: null for a policy that plans nothing.
SOLVE_FIELDS = ("mpc_solve_ms_median", "mpc_solve_ms_p99", "solver_failures", "deadline_misses")


def session_fields(values) -> dict:
    """A summary's session fields from a mapping that has them (a configuration's
    ``describe()``, or a recording's session property). Every field is there; one that
    did not act on the session is None (describe()'s null, or a recording's missing
    property: Rerun keeps no null)."""
    out = {k: values.get(k) for k in SESSION_FIELDS}
    # The participant model's own parameters (human_<name>), after the fields above.
    out.update({k: v for k, v in values.items() if k.startswith("human_") and k not in out
                and k != "human_p_initially_looking"})
    if isinstance(out.get("seed"), str):
        out["seed"] = int(out["seed"])     # recorded as text: a seed of any size, exactly
    if values.get("render"):
        out.update({k: values[k] for k in RENDER_FIELDS if k in values})
    if out.get("kinematic"):
        out["physics_hz"] = None          # no physics ran (so recorded before describe() said so)
    if out.get("perception") != "camera":
        out["perception_camera"] = None
    return out


@dataclass(frozen=True)
class SessionSignals:
    """Per control step k (K steps of dt seconds) and per MPC solve."""

    dt: float
    robot_gaze: np.ndarray          # (K,) commanded: the MPC's decision
    human_gaze: np.ndarray          # (K,) the person's true gaze
    eye_contact: np.ndarray         # (K,) fraction of the step's physics steps in eye contact
    mutual_gaze: np.ndarray         # (K,) fraction in eye contact while the person looks
    x: np.ndarray                   # (K, 2) connection, awkwardness after step k
    u: np.ndarray                   # (K, 5) inputs used in step k
    blinks: np.ndarray              # (K,) blinks started during step k
    solve_ms: np.ndarray            # (S,) per solve
    solver_failures: int = 0
    deadline_misses: int = 0
    y_ref: tuple[float, float] | None = None    # the goal's reference and weights, for the
    q: tuple[float, float] | None = None        # realised cost (None: not reported)
    plans: bool = True              # the policy's decisions are plans (False: SOLVE_FIELDS null)


def _fraction(a: np.ndarray) -> float:
    return float(np.mean(a)) if len(a) else 0.0


def realised_cost(x: np.ndarray, y_ref, q) -> float:
    """The goal's stage cost summed over the session: sum_k (x_k - y_ref)^T Q (x_k - y_ref),
    x_k the true interaction state after step k, Q = diag(q) (the MPC's objective)."""
    err = np.asarray(x, dtype=float).reshape(-1, 2) - np.asarray(y_ref, dtype=float)
    return float(np.sum(err * err * np.asarray(q, dtype=float)))


def summarize(signals: SessionSignals) -> dict:
    """The interaction statistics of one session (timing fields added by the caller)."""
    s = signals
    minutes = len(s.robot_gaze) * s.dt / 60.0
    solve = np.asarray(s.solve_ms, dtype=float)
    return {
        "robot_gaze_commanded": _fraction(s.robot_gaze),
        "robot_eye_contact_realised": _fraction(s.eye_contact),
        "human_gaze": _fraction(s.human_gaze),
        "mutual_gaze": _fraction(s.mutual_gaze),
        "staring": _fraction(s.u[:, 3]) if len(s.u) else 0.0,
        # u4: the model's own switch flag (step 0 counts a switch from the initial "away").
        "switches_per_min": float(np.sum(s.u[:, 4]) / minutes) if minutes else 0.0,
        "blinks_per_min": float(np.sum(s.blinks) / minutes) if minutes else 0.0,
        "final_connection": float(s.x[-1, 0]) if len(s.x) else 0.0,
        "final_awkwardness": float(s.x[-1, 1]) if len(s.x) else 0.0,
        **_cost_fields(s, minutes),
        **_solve_fields(s, solve),
    }


def _solve_fields(s: SessionSignals, solve: np.ndarray) -> dict:
    if not s.plans:
        return dict.fromkeys(SOLVE_FIELDS)
    return {"mpc_solve_ms_median": float(np.median(solve)) if solve.size else 0.0,
            "mpc_solve_ms_p99": float(np.percentile(solve, 99)) if solve.size else 0.0,
            "solver_failures": int(s.solver_failures),
            "deadline_misses": int(s.deadline_misses)}


def _cost_fields(s: SessionSignals, minutes: float) -> dict:
    if s.y_ref is None or s.q is None:
        return {}
    cost = realised_cost(s.x, s.y_ref, s.q)
    return {"realised_cost": cost, "realised_cost_per_min": cost / minutes if minutes else 0.0}


def perception_accuracy(human_gaze: np.ndarray, perceived: np.ndarray) -> dict:
    """How often the perceived gaze was right: against the same step's truth, and
    against the previous step's (all a causal perceiver could have seen: the frame at
    the start of step k shows the person of step k-1), with confusion counts
    (true/false positives/negatives: 1 = looking at the robot)."""
    h = np.asarray(human_gaze, dtype=int)
    p = np.asarray(perceived, dtype=int)
    out = {}
    for name, truth, seen in (("same_step", h, p), ("previous_step", h[:-1], p[1:])):
        out[f"perception_accuracy_{name}"] = float(np.mean(truth == seen)) if len(truth) else 0.0
        for cell, t, s in (("tp", 1, 1), ("fp", 0, 1), ("tn", 0, 0), ("fn", 1, 0)):
            out[f"perception_{name}_{cell}"] = int(np.sum((truth == t) & (seen == s)))
    return out
