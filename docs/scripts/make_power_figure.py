"""Make docs/images/power-paper-study.png: the paper's study planned, power against N for
three measures and two populations, from the power.json of six `hri-sim power` runs.

    for m in robot_eye_contact_realised human_gaze mutual_gaze; do
      hri-sim power --compare mpc --conditions connection,awkward --measure $m --kinematic \
          --pool 2400 --seed 0 --out logs/plan/paper-$m
      hri-sim power ... --population population.json --out logs/plan/fitted-$m
    done
    python docs/scripts/make_power_figure.py logs/plan docs/images/power-paper-study.png
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from hri_sim.infra.figure_files import pyplot

MEASURES = {"robot_eye_contact_realised": "(a) robot eye contact",
            "human_gaze": "(b) the person's gaze at the robot",
            "mutual_gaze": "(c) mutual gaze"}
POPULATIONS = {"paper": ("the paper's population", "#2a7fbf"),
               "fitted": ("fitted to the 2016 logs", "#d9730d")}
PAPER_N = 24        # the paper's 48 participants, between subjects: 24 per condition


def main(folder: Path, out: Path) -> None:
    plt = pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(9.0, 2.9), sharey=True)
    for ax, (measure, title) in zip(axes, MEASURES.items()):
        for tag, (label, colour) in POPULATIONS.items():
            doc = json.loads((folder / f"{tag}-{measure}" / "power.json").read_text())
            n = [s["n"] for s in doc["sizes"]]
            ax.fill_between(n, [s["ci"][0] for s in doc["sizes"]],
                            [s["ci"][1] for s in doc["sizes"]], color=colour, alpha=0.2, lw=0)
            ax.plot(n, [s["power"] for s in doc["sizes"]], "o-", ms=3, lw=1.2, color=colour,
                    label=label)
        ax.axhline(0.8, color="black", lw=0.8, ls="--")
        ax.axhline(0.05, color="grey", lw=0.7, ls=":")
        ax.axvline(PAPER_N, color="grey", lw=0.8)
        ax.set_xscale("log")
        ax.set_xticks(n, [str(v) for v in n])
        ax.minorticks_off()
        ax.set_ylim(-0.02, 1.02)
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("N per condition")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("power (Welch, alpha 0.05)")
    axes[0].legend(frameon=False, fontsize=7, loc="center right")
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=150)


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
