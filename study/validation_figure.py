"""validate.png / validate.svg: each log's value against its simulated distributions, for
every model asked (its own fit and its leave-one-out population)."""

from __future__ import annotations

import numpy as np

from hri_sim.infra.figure_files import TEXT_WIDTH_IN, pyplot, render
from study.validation import PLAIN, STATISTICS, VARIANTS, short_name, variant_label

#: One hue per model (own fit: the hue, population: its lighter shade).
MODEL_COLOURS = {"markov": ("#2a7fbf", "#d9633b"), "semi-markov": ("#2f8f4e", "#8fcf7e"),
                 "reactive": ("#8e44ad", "#c39bd3"), "reactive-semi-markov": ("#b7950b", "#f4d03f")}
OTHER_COLOURS = ("#555555", "#aaaaaa")      # a model without a colour of its own


def validation_figure(entries: list[dict], simulated: dict, sessions: int) -> dict[str, bytes]:
    """{"png", "svg"} bytes of validation_plot."""
    return render(validation_plot(entries, simulated, sessions))


def box_stats(values: np.ndarray, placed: dict, scale: float) -> dict:
    """One box for matplotlib's bxp: quartiles and median of the simulated values, and
    whiskers at the very 2.5th and 97.5th percentiles that ``inside`` is judged by
    (boxplot's own whiskers stop at the last simulated value within them, so a log
    value between that value and the percentile would be drawn outside yet counted in)."""
    values = values[~np.isnan(values)]
    q1, median, q3 = np.percentile(values, (25, 50, 75))
    return {"q1": q1, "med": median, "q3": q3, "whislo": scale * placed["p2.5"],
            "whishi": scale * placed["p97.5"], "fliers": []}


def _colour(model: str, variant: str) -> str:
    own, population = MODEL_COLOURS.get(model, OTHER_COLOURS)
    return own if variant == "own" else population


def validation_plot(entries: list[dict], simulated: dict, sessions: int):
    """One panel per statistic, per log a box (2.5-97.5 % whiskers) per model and variant;
    the log's value as a diamond, red where it lies outside any range."""
    plt = pyplot()
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    models = list(entries[0]["models"]) if entries else []
    boxes = [(m, v) for m in models for v, _ in VARIANTS]
    width = 0.72 / max(1, len(boxes))
    fig, axes = plt.subplots(len(STATISTICS), 1, sharex=True, figsize=(
        max(TEXT_WIDTH_IN, (0.45 + 0.16 * len(boxes)) * len(entries) + 2), 2.6 * len(STATISTICS)))
    for ax, (key, label) in zip(axes, STATISTICS):
        scale = 1.0 if key in PLAIN else 100.0
        for i, e in enumerate(entries):
            inside = True
            for j, (model, variant) in enumerate(boxes):
                placed = e["models"][model]["statistics"][key].get(variant)
                if placed is None:
                    continue
                inside &= placed["inside"]
                x = i + (j - (len(boxes) - 1) / 2) * width
                values = scale * np.asarray(simulated[e["log"]][model][variant][key], dtype=float)
                colour = _colour(model, variant)
                box = ax.bxp([box_stats(values, placed, scale)], positions=[x], widths=0.85 * width,
                             showfliers=False, patch_artist=True)
                for patch in box["boxes"]:
                    patch.set(facecolor=colour, alpha=0.35, edgecolor=colour)
                for part in ("whiskers", "caps", "medians"):
                    for line in box[part]:
                        line.set(color=colour)
            if not np.isnan(e["observed"][key]):
                ax.plot(i, scale * e["observed"][key], marker="D",
                        color="black" if inside else "#c01010", markersize=6, zorder=5)
        ax.set_ylabel(label + ("" if key in PLAIN else " (%)"))
        ax.grid(axis="y", alpha=0.3)
    axes[-1].set_xticks(range(len(entries)))
    axes[-1].set_xticklabels([f"{short_name(e['log'])}\n{e['goal']}" for e in entries])
    axes[-1].set_xlim(-0.6, len(entries) - 0.4)
    fig.legend(handles=[Patch(color=_colour(m, v), alpha=0.5, label=f"simulated: {variant_label(m, v)}")
                        for m, v in boxes]
               + [Line2D([], [], marker="D", color="black", ls="", label="log (inside all)"),
                  Line2D([], [], marker="D", color="#c01010", ls="", label="log (outside one)")],
               loc="upper center", ncol=min(4, len(boxes) + 2), bbox_to_anchor=(0.5, 0.995),
               frameon=False)
    fig.suptitle(f"The 2016 logs against {sessions} simulated kinematic sessions each "
                 "(boxes: quartiles; whiskers: 2.5-97.5 %)", y=0.999 - 0.012 * (len(boxes) // 4 + 1))
    fig.tight_layout(rect=(0, 0, 1, 0.975 - 0.012 * (len(boxes) // 4)))
    return fig
