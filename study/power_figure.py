"""power.png / power.svg: the power of the test against N, with its 95 % band, the
0.8 line, and the smallest N whose power reaches 0.8 marked."""

from __future__ import annotations

from hri_sim.infra.figure_files import COLUMN_WIDTH_IN, pyplot, render

TARGET = 0.8
COLOUR = "#2a7fbf"


def power_figure(document: dict, title: str | None = None) -> dict[str, bytes]:
    """The figure as {"png": bytes, "svg": bytes} (written by the caller)."""
    plt = pyplot()
    sizes = document["sizes"]
    n = [s["n"] for s in sizes]
    power = [s["power"] for s in sizes]
    low = [s["ci"][0] for s in sizes]
    high = [s["ci"][1] for s in sizes]
    plan = document["plan"]
    fig, ax = plt.subplots(figsize=(COLUMN_WIDTH_IN * 1.6, 2.9))
    ax.fill_between(n, low, high, color=COLOUR, alpha=0.2, lw=0, label="95 % interval")
    ax.plot(n, power, "o-", color=COLOUR, ms=3.5, lw=1.3, label="power")
    ax.axhline(TARGET, color="black", lw=0.8, ls="--")
    ax.text(n[0], TARGET + 0.015, f"{TARGET:g}", fontsize=8, va="bottom")
    ax.axhline(plan["alpha"], color="grey", lw=0.7, ls=":")
    reached = document["n_for_power"][f"{TARGET:g}"]
    if reached is not None:
        at = next(s for s in sizes if s["n"] == reached)
        ax.plot([reached], [at["power"]], "o", ms=8, mfc="none", mec="black", mew=1.2)
        last = reached == n[-1]         # the label then goes to the left of the mark
        ax.annotate(f"N = {reached}", (reached, at["power"]), xytext=(-8 if last else 6, -14),
                    textcoords="offset points", fontsize=8, ha="right" if last else "left")
    ax.set_xscale("log")
    ax.set_xticks(n, [str(v) for v in n])
    ax.minorticks_off()
    ax.set_ylim(-0.02, 1.02)
    per = "per arm" if plan["design"] == "between" else "participants, each in every arm"
    ax.set_xlabel(f"N ({per})")
    ax.set_ylabel(f"power (alpha = {plan['alpha']:g})")
    ax.set_title(title or f"{plan['measure']}: {document['contrast']}, {plan['test']}, "
                          f"{plan['design']}")
    ax.grid(alpha=0.3)
    ax.legend(frameon=False, loc="center right")
    fig.tight_layout()
    return render(fig)
