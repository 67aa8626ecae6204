"""gaze.png: eye contact per condition (the paper's Fig. 7a counterpart)."""

from __future__ import annotations

import io

import numpy as np

PANELS = (("robot_eye_contact_realised", "robot looks at person\n(realised)"),
          ("robot_gaze_commanded", "robot looks at person\n(commanded)"),
          ("human_gaze", "person looks at robot"),
          ("mutual_gaze", "mutual gaze"))
COLOURS = {"connection": "#2a7fbf", "awkward": "#d9633b"}


def gaze_figure(rows: list[dict], summary: dict, conditions: tuple[str, ...], title: str) -> bytes:
    """The figure as PNG bytes (written by the caller, with the other outputs)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rng = np.random.default_rng(0)          # jitter of the dots only
    fig, ax = plt.subplots(figsize=(8.0, 4.2), dpi=110)
    width = 0.8 / len(conditions)
    for i, (measure, label) in enumerate(PANELS):
        for j, c in enumerate(conditions):
            x = i + (j - (len(conditions) - 1) / 2) * width
            d = summary["conditions"][c][measure]
            values = [100 * r[measure] for r in rows if r["condition"] == c]
            mean = 100 * d["mean"]
            ax.bar(x, mean, width * 0.9, color=COLOURS.get(c, "grey"), alpha=0.35,
                   label=c if i == 0 else None)
            if None not in d["ci95"]:        # no interval from a single participant
                low, high = (100 * v for v in d["ci95"])
                ax.errorbar(x, mean, yerr=[[mean - low], [high - mean]], color="black",
                            capsize=4, lw=1.2)
            ax.scatter(x + rng.uniform(-width * 0.25, width * 0.25, len(values)), values, s=9,
                       color=COLOURS.get(c, "grey"), alpha=0.9, zorder=3)
    ax.set_xticks(range(len(PANELS)), [label for _, label in PANELS])
    ax.set_ylabel("% of session (mean, 95 % CI; dots: participants)")
    ax.set_ylim(0, 100)
    ax.set_title(title, fontsize=10)
    ax.legend(frameon=False, loc="upper right")
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png")
    plt.close(fig)
    return buffer.getvalue()
