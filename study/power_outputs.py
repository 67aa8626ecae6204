"""A power analysis's result, power.json, and its files, each written atomically.

power.json holds, for every N, the power, its 95 % interval and what the replicate
studies estimated of the effect; the effect the whole pool implies (with its CI); the
test; the population and its source; the seed and the hri-sim version. Nothing in it
depends on the wall clock, the worker count or the engine.
"""

from __future__ import annotations

import json
from pathlib import Path

from study.power_estimate import (TARGETS, population_effect, smallest_n, summarise)
from study.power_plan import TESTS, PowerPlan

FORMAT = "hri-sim power/1"


def pool_scheme(plan: PowerPlan) -> str:
    """How the replicate studies draw from the pool, in words (report.md, power.json)."""
    who = "sessions per arm" if plan.design == "between" else \
        "participants, each with a session in every arm"
    return (f"{plan.pool} {who}, in {plan.blocks} independent blocks; replicate study r draws "
            f"its participants from block r mod {plan.blocks} without replacement (a random "
            f"permutation of the block, its first N; nested over the N's), so no session "
            f"appears twice in a study, each study on its own is a study of the population "
            f"(unbiased), and the interval takes the blocks' spread into account")


def power_document(plan: PowerPlan, values, results: list[dict]) -> dict:
    """power.json's content."""
    import hri_sim
    from study.power_pool import path
    design, description = TESTS[plan.test]
    test = {"name": plan.test, "description": description, "design": design}
    if plan.test == "mixed":
        from study.mixed_model import FIXED_EFFECT
        test["fixed_effect"] = FIXED_EFFECT
        test["fixed_effect_levels"] = [a.name for a in plan.arms]
    sizes = summarise(plan, results)
    population = plan.population
    source = "the paper's artificial human (Jorgensen et al. 2017), widened to a population " \
             "(study/design.py)" if population.is_paper else \
        f"fitted by hri-sim fit-participants to the logs {', '.join(population.fitted_from)}"
    bounds = plan.block_bounds()
    return {
        "format": FORMAT,
        "hri_sim": hri_sim.__version__,
        "plan": plan.as_record(),
        "contrast": plan.contrast_name(plan.contrasts()[0]) if len(plan.arms) == 2 else
        f"{', '.join(a.name for a in plan.arms)} (each against {plan.arms[0].name})",
        "test": test,
        "population": {"name": population.name, "description": population.describe(),
                       "source": source},
        "pool": {"sessions": plan.sessions(), "per_arm": plan.pool, "blocks": plan.blocks,
                 "block_sizes": sorted({b - a for a, b in bounds}), "how": path(plan),
                 "scheme": pool_scheme(plan), "interval": sizes[0]["method"]},
        "effect": population_effect(plan, values),
        "sizes": sizes,
        "n_for_power": {f"{t:g}": smallest_n(sizes, t) for t in TARGETS},
        "n_for_power_lower": {f"{t:g}": smallest_n(sizes, t, key="low") for t in TARGETS},
    }


def write_outputs(plan: PowerPlan, values, results: list[dict], out: Path) -> dict:
    """power.json, power.png and .svg, report.md; all made before any is written."""
    from hri_sim.infra.atomic import write_text
    from hri_sim.infra.figure_files import write_figure
    from study.power_figure import power_figure
    from study.power_report import power_report
    document = power_document(plan, values, results)
    text = json.dumps(document, indent=2, allow_nan=False) + "\n"
    figure = power_figure(document)
    report = power_report(document)
    write_text(out / "power.json", text)
    write_figure(out, "power", figure)
    write_text(out / "report.md", report)
    return document
