"""Regression bands on a small fixed-seed study's gaze statistics.

A correct controller keeps these statistics inside their bands; a broken one (a
changed model constant, a flipped switching gain) leaves them. The bands were
set from measured distributions: ``python -m study.bands --seeds 40`` runs the
small study for 40 study seeds and prints, per statistic, the mean, SD, min and
max over seeds. Each band is the measured range widened by about two SDs on each
side, so that a change that only reshuffles random draws stays inside while a
change of behaviour does not. The measured numbers are in the docstring of each
band set below.
"""

from __future__ import annotations

import argparse
from dataclasses import asdict

import numpy as np

from study.analysis import analyse
from study.design import StudyDesign, participants
from study.runner import run_participant

#: The small study the bands apply to (kept small so the test stays fast).
SMALL = dict(participants=12, conditions=("connection", "awkward"), seconds=(60.0, 90.0))

# Measured over study seeds 0..39 of the kinematic small study (60-90 s, 6 per
# condition), mean +- SD (min..max):
#   robot gaze     connection 0.803 +- 0.011 (0.782..0.824)  awkward 0.661 +- 0.067 (0.482..0.808)
#   staring        connection 0.017 +- 0.002 (0.013..0.021)  awkward 0.356 +- 0.064 (0.214..0.504)
#   switches/min   connection 20.7 +- 1.1 (18.3..23.6)      awkward 11.1 +- 1.3 (8.6..13.9)
#   final connection, connection minus awkward: 26.8 +- 4.1 (18.9..34.7)
KINEMATIC_BANDS = {
    ("connection", "robot_gaze_commanded"): (0.76, 0.85),
    ("awkward", "robot_gaze_commanded"): (0.35, 0.90),
    ("connection", "staring"): (0.008, 0.026),
    ("awkward", "staring"): (0.18, 0.58),
    ("connection", "switches_per_min"): (16.0, 26.0),
    ("awkward", "switches_per_min"): (6.0, 16.5),
}
#: Connection's final connection must exceed awkward's by at least this much.
KINEMATIC_CONNECTION_MARGIN = 10.0


# Physics mode makes the same decisions for the same seeds (perception is ground
# truth, and the plant is the model's), so its bands add what physics measures.
# Over study seeds 0..7 of the physics small study:
#   realised eye contact  connection 0.804 +- 0.010 (0.789..0.814)  awkward 0.623 +- 0.091 (0.479..0.786)
#   commanded - realised  connection 0.0045..0.0050                 awkward 0.0025..0.0030
# (the head's lag: contact lost while the eyes arrive and leave, ~15 ms a switch).
PHYSICS_BANDS = {
    ("connection", "robot_eye_contact_realised"): (0.74, 0.85),
    ("awkward", "robot_eye_contact_realised"): (0.33, 0.90),
}
#: commanded minus realised eye contact: the lag, never a gain.
PHYSICS_LAG_BANDS = {"connection": (0.001, 0.015), "awkward": (0.0005, 0.010)}


def small_study(seed: int = 0, kinematic: bool = True,
                model_changes: tuple[tuple[str, float], ...] = ()) -> dict:
    """Run the small study in this process and return its summary statistics."""
    design = StudyDesign(seed=seed, kinematic=kinematic, **SMALL)
    rows = [run_participant(asdict(p), kinematic, model_changes) for p in participants(design)]
    return analyse(rows, design.conditions)


def band_failures(summary: dict, physics: bool = False,
                  margin: float = KINEMATIC_CONNECTION_MARGIN) -> list[str]:
    """What is outside its band (empty when everything is in)."""
    failures = []
    bands = {**KINEMATIC_BANDS, **(PHYSICS_BANDS if physics else {})}
    for (condition, measure), (low, high) in bands.items():
        value = summary["conditions"][condition][measure]["mean"]
        if not low <= value <= high:
            failures.append(f"{condition} {measure} = {value:.3f}, band {low}..{high}")
    per = summary["conditions"]
    gap = per["connection"]["final_connection"]["mean"] - per["awkward"]["final_connection"]["mean"]
    if gap < margin:
        failures.append(f"final connection, connection minus awkward = {gap:.1f} < {margin}")
    if physics:
        for condition, (low, high) in PHYSICS_LAG_BANDS.items():
            lag = (per[condition]["robot_gaze_commanded"]["mean"]
                   - per[condition]["robot_eye_contact_realised"]["mean"])
            if not low <= lag <= high:
                failures.append(f"{condition} commanded - realised = {lag:.4f}, band {low}..{high}")
    return failures


def measure(seeds: int, kinematic: bool) -> None:
    """Print the distribution over study seeds of each banded statistic."""
    values: dict[str, list[float]] = {}
    for seed in range(seeds):
        s = small_study(seed, kinematic)
        per = s["conditions"]
        for (condition, m) in KINEMATIC_BANDS:
            values.setdefault(f"{condition} {m}", []).append(per[condition][m]["mean"])
        values.setdefault("robot gaze difference", []).append(
            per["connection"]["robot_gaze_commanded"]["mean"] - per["awkward"]["robot_gaze_commanded"]["mean"])
        values.setdefault("final connection gap", []).append(
            per["connection"]["final_connection"]["mean"] - per["awkward"]["final_connection"]["mean"])
        if not kinematic:
            for condition in ("connection", "awkward"):
                realised = per[condition]["robot_eye_contact_realised"]["mean"]
                commanded = per[condition]["robot_gaze_commanded"]["mean"]
                values.setdefault(f"{condition} realised", []).append(realised)
                values.setdefault(f"{condition} commanded - realised", []).append(commanded - realised)
    for name, v in values.items():
        a = np.array(v)
        print(f"{name:<40} mean {a.mean():8.3f}  sd {a.std(ddof=1):7.3f}  "
              f"min {a.min():8.3f}  max {a.max():8.3f}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description="Measure the banded statistics over study seeds.")
    parser.add_argument("--seeds", type=int, default=40)
    parser.add_argument("--physics", action="store_true")
    args = parser.parse_args()
    measure(args.seeds, kinematic=not args.physics)
