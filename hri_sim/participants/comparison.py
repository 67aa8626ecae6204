"""The participant models compared on logged gaze: per log and over all logs, by
log-likelihood, AIC, BIC, likelihood-ratio tests where one model nests another, and the
held-out log-likelihood of each log under a model fitted to the other logs.

- AIC = 2k - 2 ln L and BIC = k ln n - 2 ln L, k the model's parameters and n the log's
  transitions; over all logs, each log with its own parameters (k times the logs).
- Nested pairs (the smaller model is the larger with parameters fixed: shapes 1, or
  the two robot-gaze rates of a direction equal): LR = 2 (ln L_large - ln L_small),
  chi-square with the difference in parameters as degrees of freedom (a rate at its
  boundary 0 makes the chi-square approximate). Over all logs the statistics and
  degrees of freedom add.
- Held out: each log's log-likelihood under the model fitted to the other logs pooled
  (one set of parameters for all of them), summed over the logs: how well the model
  predicts a person it was not fitted to.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from scipy.stats import chi2

from hri_sim.participants.hazard import MODELS, GazeModel
from hri_sim.participants.likelihood import Transitions, log_likelihood, pooled
from hri_sim.participants.model_fit import ModelFit, NotFittable, fit_model

#: (smaller, larger): the larger model with some parameters fixed is the smaller.
NESTED = (("markov", "semi-markov"), ("markov", "reactive"), ("markov", "reactive-semi-markov"),
          ("semi-markov", "reactive-semi-markov"), ("reactive", "reactive-semi-markov"))


def lr_test(small: ModelFit, large: ModelFit) -> dict:
    """The likelihood-ratio test of ``small`` within ``large``."""
    statistic = max(0.0, 2.0 * (large.log_likelihood - small.log_likelihood))
    df = large.parameter_count - small.parameter_count
    return {"against": small.model.name, "lr": statistic, "df": df,
            "p": float(chi2.sf(statistic, df))}


@dataclass(frozen=True)
class LogFits:
    """One log's fits, by model: a ModelFit, or the line saying why it could not be fitted."""

    data: Transitions
    fits: dict[str, ModelFit | str]


def fit_logs(logs: list[Transitions], models: list[GazeModel]) -> list[LogFits]:
    """Every model fitted to every log (a log too short for a model: its message)."""
    out = []
    for data in logs:
        fits: dict[str, ModelFit | str] = {}
        for model in models:
            try:
                fits[model.name] = fit_model(model, data)
            except NotFittable as exc:
                fits[model.name] = str(exc)
        out.append(LogFits(data, fits))
    return out


def held_out(logs: list[Transitions], model: GazeModel) -> list[float | None]:
    """Each log's log-likelihood under the model fitted to the other logs pooled (None
    where the others do not identify it)."""
    out = []
    for i, data in enumerate(logs):
        others = [d for j, d in enumerate(logs) if j != i]
        try:
            fit = fit_model(model, pooled(others, source=f"all but {data.source}"))
        except NotFittable:
            out.append(None)
            continue
        value = log_likelihood(model, fit.values, data)
        out.append(value if math.isfinite(value) else None)   # a switch the others never made
    return out


def compare(fitted: list[LogFits], models: list[GazeModel]) -> dict:
    """The comparison (see the module docstring): per log, pooled, and over all logs."""
    logs = [f.data for f in fitted]
    names = [m.name for m in models]
    held = {m.name: held_out(logs, m) for m in models} if len(logs) >= 2 else {}
    per_log = []
    for i, f in enumerate(fitted):
        entry = {}
        for name in names:
            fit = f.fits[name]
            if isinstance(fit, str):
                entry[name] = {"error": fit}
                continue
            entry[name] = {**fit.as_dict(),
                           "held_out_log_likelihood": held[name][i] if held else None,
                           "tests": [lr_test(nested, fit) for small, large in NESTED
                                     if large == name
                                     and (nested := _nested_fit(f, small)) is not None]}
        per_log.append({"log": f.data.source, "transitions": f.data.count, "models": entry})
    pooled_fits = {}
    for model in models:
        try:
            pooled_fits[model.name] = fit_model(model, pooled(logs, "all logs")).as_dict()
        except NotFittable as exc:
            pooled_fits[model.name] = {"error": str(exc)}
    return {"models": names, "logs": per_log, "pooled": pooled_fits,
            "all_logs": _over_all_logs(fitted, names, held)}


def _nested_fit(fitted: LogFits, name: str) -> ModelFit | None:
    """The log's fit of a smaller model, fitted here where it was not asked for (a
    model's tests are against every model it nests: reactive's against markov, 2 df);
    None where the log does not identify it."""
    fit = fitted.fits.get(name)
    if fit is None:
        try:
            fit = fit_model(MODELS[name], fitted.data)
        except NotFittable:
            return None
    return None if isinstance(fit, str) else fit


def _over_all_logs(fitted: list[LogFits], names: list[str], held: dict) -> dict:
    """Sums over the logs every model could be fitted to, the tests added up, and the
    model each criterion prefers."""
    usable = [i for i, f in enumerate(fitted) if not any(isinstance(f.fits[n], str) for n in names)]
    totals = {}
    for name in names:
        fits = [fitted[i].fits[name] for i in usable]
        ll = sum(f.log_likelihood for f in fits)
        k = sum(f.parameter_count for f in fits)
        n = sum(f.transitions for f in fits)
        held_sum = None
        if held and all(held[name][i] is not None for i in usable):
            held_sum = sum(held[name][i] for i in usable)
        totals[name] = {"log_likelihood": ll, "parameters": k, "aic": 2 * k - 2 * ll,
                        "bic": sum(f.parameter_count * math.log(f.transitions) for f in fits) - 2 * ll,
                        "transitions": n, "held_out_log_likelihood": held_sum}
    tests = []
    for small, large in NESTED:
        if small in names and large in names and usable:
            parts = [lr_test(fitted[i].fits[small], fitted[i].fits[large]) for i in usable]
            statistic, df = sum(p["lr"] for p in parts), sum(p["df"] for p in parts)
            tests.append({"model": large, "against": small, "lr": statistic, "df": df,
                          "p": float(chi2.sf(statistic, df))})
    preferred = {}
    if usable:
        preferred["aic"] = min(names, key=lambda n: totals[n]["aic"])
        preferred["bic"] = min(names, key=lambda n: totals[n]["bic"])
        if all(totals[n]["held_out_log_likelihood"] is not None for n in names):
            preferred["held_out"] = max(names, key=lambda n: totals[n]["held_out_log_likelihood"])
    return {"logs": [fitted[i].data.source for i in usable], "models": totals, "tests": tests,
            "preferred": preferred}


def models_named(choice: str) -> list[GazeModel]:
    """``all`` or one model's name, as the models to fit (InvalidInput for another)."""
    from hri_sim.participants.hazard import gaze_model
    return list(MODELS.values()) if choice == "all" else [gaze_model(choice)]
