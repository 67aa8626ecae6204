"""policies.png / policies.svg: per condition, the realised cost and the robot's eye
contact of every policy, with 95 % intervals, and each participant's sessions joined
by a line (paired)."""

from __future__ import annotations

import numpy as np

from study.analysis import MIN_INTERVAL_N, interval_method
from study.figure import interval_caption
from hri_sim.infra.figure_files import TEXT_WIDTH_IN, pyplot, render

PANELS = (("realised_cost", "realised cost Σ (x − y_ref)ᵀ Q (x − y_ref)", 1.0),
          ("robot_eye_contact_realised", "robot eye contact, realised (%)", 100.0))


def policies_figure(rows: list[dict], summary: dict, design, title: str) -> dict[str, bytes]:
    """The figure as {"png": bytes, "svg": bytes} (written by the caller, with the other outputs)."""
    plt = pyplot()
    conditions = design.conditions
    policies = tuple(summary["design"].get("policies", design.policies))    # by their names
    fig, axes = plt.subplots(len(conditions), len(PANELS), squeeze=False,
                             figsize=(TEXT_WIDTH_IN, 2.9 * len(conditions) + 0.8))
    x = np.arange(len(policies))
    for i, c in enumerate(conditions):
        people = sorted({r["participant"] for r in rows if r["condition"] == c})
        value = {(r["participant"], r["policy"]): r for r in rows if r["condition"] == c}
        for j, (measure, label, scale) in enumerate(PANELS):
            ax = axes[i, j]
            lines = np.array([[scale * value[p, pol][measure] for pol in policies] for p in people])
            for line in lines:                            # one participant across policies
                ax.plot(x, line, color="grey", alpha=0.25, lw=0.7, marker="o", ms=2.0, zorder=1)
            for k, pol in enumerate(policies):
                d = summary["policies"][c][pol][measure]
                mean = scale * d["mean"]
                colour = "#2a7fbf" if pol == "mpc" else "#d9633b"
                if None not in d["ci95"]:
                    low, high = (scale * v for v in d["ci95"])
                    ax.errorbar(k, mean, yerr=[[mean - low], [high - mean]], color=colour,
                                capsize=5, lw=2.0, marker="s", ms=6, zorder=3)
                else:
                    ax.plot(k, mean, color=colour, marker="s", ms=6, zorder=3)
            ax.set_xticks(x, policies, rotation=30, ha="right")
            ax.set_title(f"{c}: {label}", fontsize=8)
            ax.grid(axis="y", alpha=0.3)
            if measure == "robot_eye_contact_realised":
                ax.set_ylim(-2, 102)
    groups = [summary["policies"][c][pol][m] for c in conditions for pol in policies
              for m, _, _ in PANELS]
    smallest = min(d["n"] for d in groups)
    caption = ("Squares: mean (mpc blue); grey lines: one participant each. "
               + (interval_caption(groups, "") if smallest < MIN_INTERVAL_N else
                  f"Whiskers: 95 % interval; cost: {interval_method('realised_cost')}; "
                  f"eye contact: {interval_method('robot_eye_contact_realised')}."))
    fig.suptitle(title)
    fig.text(0.01, 0.005, caption, fontsize=7, ha="left", va="bottom", wrap=True)
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    return render(fig)
