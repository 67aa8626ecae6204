"""report.md of a power analysis: a paragraph a lab can paste into a preregistration,
and the table of power against N."""

from __future__ import annotations

from study.power_estimate import TARGETS


def _effect_words(effect: dict, fraction: bool) -> str:
    """A contrast's population effect in words: difference, CI, standardised size."""
    scale, unit = (100, " percentage points") if fraction else (1, "")
    low, high = effect["difference_ci95"]
    ci = "no interval" if None in (low, high) else \
        f"95 % CI {scale * low:+.2f} to {scale * high:+.2f}"
    size = "undefined" if effect["effect_size"] is None else f"{effect['effect_size']:.2f}"
    return (f"{effect['contrast']}: {scale * effect['difference']:+.2f}{unit} ({ci}), "
            f"{effect['effect_size_kind']} = {size}")


def _n_words(document: dict, target: float) -> str:
    key = f"{target:g}"
    n, sure = document["n_for_power"][key], document["n_for_power_lower"][key]
    per = "per arm" if document["plan"]["design"] == "between" else "participants"
    largest = document["plan"]["sizes"][-1]
    if n is None:
        return f"{100 * target:g} % power is not reached at any N simulated (up to {largest} {per})"
    tail = f"; its 95 % interval lies above {target:g} from N = {sure}" if sure is not None \
        else f"; its 95 % interval does not lie above {target:g} at any N simulated"
    return f"{100 * target:g} % power at N = {n} {per}{tail}"


def power_report(document: dict) -> str:
    plan = document["plan"]
    from study.analysis import FRACTIONS
    fraction = plan["measure"] in FRACTIONS
    arms = ", ".join(f"{a['name']} (policy {a['policy']}, goal {a['condition']})"
                     for a in plan["arms"])
    design = ("between subjects (each participant in one arm; N participants per arm)"
              if plan["design"] == "between" else
              "within subjects (each participant in every arm, one session each; N participants)")
    mode = "kinematic sessions (no physics: the robot's decision is its gaze)" if plan["kinematic"] \
        else "physics sessions (MuJoCo head, PD control, eye contact measured)"
    test = document["test"]
    fixed = f" The fixed effect tested is `{test['fixed_effect']}`." if "fixed_effect" in test else ""
    effects = "; ".join(_effect_words(e, fraction) for e in document["effect"])
    pool = document["pool"]
    targets = "; ".join(_n_words(document, t) for t in TARGETS)
    paragraph = (
        f"Sample size was planned by simulation with hri-sim {document['hri_sim']} "
        f"(`hri-sim power`, seed {plan['seed']}). Design: {design}, arms {arms}; sessions of "
        f"{plan['seconds'][0]:g}-{plan['seconds'][1]:g} s, {mode}. Measure: "
        f"`{plan['measure']}`, one value per session. Test: {test['description']}, at "
        f"alpha = {plan['alpha']:g}.{fixed} Synthetic participants: "
        f"{document['population']['description']}. In {pool['sessions']} simulated sessions "
        f"the effect the simulation implies is {effects}. For each N, "
        f"{plan['replicates']} replicate studies were drawn from that pool of sessions and "
        f"tested; power is the fraction with p < {plan['alpha']:g}, with a 95 % interval "
        f"({pool['interval']}). The simulation gives {targets}.")
    lines = ["# Power analysis", "", paragraph, "",
             "| N | participants | power | 95 % interval | effective replicates | "
             "estimated difference (mean, central 95 %) | undefined p |",
             "|---|---|---|---|---|---|---|"]
    scale = 100 if fraction else 1
    for s in document["sizes"]:
        d = s["effects"][0]["difference"]
        est = "n/a" if d["mean"] is None else \
            f"{scale * d['mean']:+.2f} ({scale * d['central95'][0]:+.2f} to {scale * d['central95'][1]:+.2f})"
        lines.append(f"| {s['n']} | {s['participants']} | {s['power']:.3f} | "
                     f"{s['ci'][0]:.3f}-{s['ci'][1]:.3f} | {s['effective_replicates']:.0f} | "
                     f"{est} | {s['undefined_p']} |")
    unit = " (percentage points)" if fraction else ""
    lines += ["", f"Estimated difference{unit}: {document['effect'][0]['contrast']}, what the "
                  "replicate studies of that N estimated (the first contrast). An undefined p "
                  "(a constant measure, too few values) counts as no finding.", "",
              f"The pool: {pool['scheme']}.", "",
              "This is a simulation: its participants are synthetic and its robot is "
              "simulated. The effect it implies holds for people only as far as the model "
              "and the population describe them; the N it gives is a plan to be checked "
              "against a pilot, not a guarantee.", "",
              "Files: `power.json` (every number here), `power.png` and `power.svg` (power "
              "against N), `pool/` and `replicates/` (the simulated sessions' measure and the "
              "replicate studies' results, from which a re-run resumes).", ""]
    return "\n".join(lines)
