"""The tables ``hri-sim fit-participants`` prints: the Markov chains (rates, intervals,
dwells), each other model's parameters per log and pooled, and, with several models,
their comparison (hri_sim.participants.comparison)."""

from __future__ import annotations

from pathlib import Path

from hri_sim.participants.hazard import MODELS
from study.validation import short_name


def _ci(estimate) -> str:
    low, high = estimate.ci95
    return f"{estimate.rate:6.3f} [{low:.3f}, {high:.3f}]"


def _seconds(value) -> str:
    return "-" if value is None else f"{value:.1f}"


def _parameter(value: dict) -> str:
    ci = value["ci95"]
    interval = "[-]" if ci is None else f"[{ci[0]:.3f}, {ci[1]:.3f}]"
    return f"{value['value']:.3f} {interval}"


def print_tables(chains, comparison: dict, failed: list[dict], population) -> None:
    names = comparison["models"]
    if "markov" in names:
        _markov_table(chains, failed)
    for name in names:
        if name != "markov":
            _model_table(name, comparison)
    if len(names) > 1:
        _comparison_table(comparison)
    if population is not None:
        print(f"population: {population.describe()}")


def _markov_table(chains, failed) -> None:
    print(f"{'log':<26} {'steps':>5} {'looking':>7}  {'look-away /s [95 % CI]':<23}  "
          f"{'look-back /s [95 % CI]':<23}  {'dwell look s':>12} {'dwell away s':>12}")
    for f in chains:
        print(f"{Path(f.source).name:<26} {f.steps:>5} {100 * f.fraction_looking:6.1f}%  "
              f"{_ci(f.look_away):<23}  {_ci(f.look_back):<23}  "
              f"{_seconds(f.mean_look_s):>12} {_seconds(f.mean_away_s):>12}")
    for entry in failed:
        if "model" not in entry:
            print(f"{Path(entry['log']).name:<26} {'-':>5} {'error':>7}")
    print("markov: rates per second, the ML per-step probability (switches / steps at risk) "
          "over dt, exact binomial 95 % intervals; dwell: mean of the complete runs")


def _model_table(name: str, comparison: dict) -> None:
    parameters = MODELS[name].parameters
    print()
    print(f"{name}: " + ", ".join(parameters))
    print(f"{'log':<10} " + " ".join(f"{p:>23}" for p in parameters)
          + f" {'ln L':>8} {'AIC':>8} {'LR p vs markov':>14}")
    rows = [(short_name(e["log"]), e["models"][name]) for e in comparison["logs"]]
    rows.append(("pooled", comparison["pooled"][name]))
    for label, fit in rows:
        if "error" in fit:
            print(f"{label:<10} {fit['error']}")
            continue
        tests = {t["against"]: t for t in fit.get("tests", [])}
        p = f"{tests['markov']['p']:.3g}" if "markov" in tests else "-"
        print(f"{label:<10} " + " ".join(f"{_parameter(fit['parameters'][q]):>23}" for q in parameters)
              + f" {fit['log_likelihood']:8.2f} {fit['aic']:8.1f} {p:>14}")
    kind = ("rates per second (the hazard of a dwell's first step over dt), shapes: ML, "
            "Wald 95 % intervals on the log scale" if MODELS[name].dwells else
            "rates per second (the ML per-step probability over dt), exact binomial 95 % intervals")
    print(f"{name}: {kind}; pooled: one person for all logs")


def _comparison_table(comparison: dict) -> None:
    names = comparison["models"]
    print()
    print(f"{'log':<10} " + " ".join(f"{n + ': ln L, AIC, BIC, held out':>40}" for n in names))

    def cells(values: dict) -> str:
        held = values.get("held_out_log_likelihood")
        return (f"{values['log_likelihood']:9.2f} {values['aic']:9.1f} {values['bic']:9.1f} "
                + (f"{held:9.2f}" if held is not None else f"{'-':>9}"))
    for e in comparison["logs"]:
        row = [f"{'-':>40}" if "error" in e["models"][n] else f"{cells(e['models'][n]):>40}"
               for n in names]
        print(f"{short_name(e['log']):<10} " + " ".join(row))
    total = comparison["all_logs"]
    if total["logs"]:
        print(f"{'all logs':<10} " + " ".join(f"{cells(total['models'][n]):>40}" for n in names))
        for t in total["tests"]:
            print(f"likelihood ratio, {t['model']} against {t['against']} over the "
                  f"{len(total['logs'])} logs: {t['lr']:.1f} on {t['df']} df, p = {t['p']:.3g}")
        preferred = total["preferred"]
        print("preferred: " + ", ".join(f"{label} {preferred[key]}" for key, label in
                                         (("aic", "by AIC"), ("bic", "by BIC"),
                                          ("held_out", "by held-out log-likelihood"))
                                         if key in preferred))
    print("ln L: the exact per-step Bernoulli log-likelihood at the ML; held out: the log's "
          "ln L under the model fitted to the other logs pooled")
