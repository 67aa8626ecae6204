"""Populations of synthetic participants: the paper's, or one fitted to session logs.

``paper``: today's trait distribution (study/design.py), one symmetric switch rate
per participant, log-normal around 0.2 /s, Markov people.

A fitted population is of one participant model (hri_sim.participants.hazard: markov,
semi-markov, reactive, reactive-semi-markov) and is a multivariate log-normal of that
model's parameters over people: (ln theta_1 .. ln theta_k) ~ N(mu, Sigma), with mu and
Sigma the sample mean and covariance (n - 1) of the per-log ML estimates' logs, draws
clipped to RATE_BOUNDS (rates) and SHAPE_BOUNDS (shapes). For ``markov`` that is the
bivariate log-normal of (look_away_rate, look_back_rate) of before, drawn the same.
A rate estimated at 0 (no switch in its steps at risk: a boundary, whose log has no
place in a log-normal) enters at its median-unbiased value instead, the rate at which
that many steps without a switch have probability one half, (1 - 0.5^(1/N)) / dt. The
per-log estimates carry their own sampling error (a variance of about 1/switches in
log rate), which is not removed: the population is, if anything, a little wider than
the people. It is stored as ``population.json`` (FORMAT), with its model, every log it
was fitted from and that log's parameters; files of the first format (FORMAT_1, a
Markov population) still read.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from controllers.errors import InvalidInput
from hri_sim.infra.errors import InputFileError
from hri_sim.infra.files import check_regular_file
from hri_sim.participants.hazard import MARKOV, MODELS, SHAPE_BOUNDS, gaze_model

if TYPE_CHECKING:
    from hri_sim.participants.model_fit import ModelFit

FORMAT = "hri-sim population/2"
FORMAT_1 = "hri-sim population/1"      # a Markov population, before the models
#: Drawn rates are kept between a mean dwell of 100 s and one switch every control
#: step (3 /s at dt = 1/3 s, the most a per-step chain can do).
RATE_BOUNDS = (0.01, 3.0)
MIN_LOGS = 2            # a covariance needs two logs at least


class PopulationError(InputFileError):
    """A population file that cannot be used."""


@dataclass(frozen=True)
class Population:
    """Where a study's participants come from: ``paper`` or a fitted log-normal."""

    name: str = "paper"                       # "paper", or the file it was read from
    kind: str = "paper"                       # "paper", "lognormal2" (markov) or "lognormal"
    median_rates: tuple[float, ...] = ()      # the model's parameters' medians, in its order
    log_cov: tuple[tuple[float, ...], ...] = ()
    fitted_from: tuple[str, ...] = ()         # the logs
    clip: tuple[float, float] = RATE_BOUNDS   # for the rates (the shapes: SHAPE_BOUNDS)
    model: str = "markov"                     # the participant model its people follow

    @property
    def is_paper(self) -> bool:
        return self.kind == "paper"

    @property
    def parameters(self) -> tuple[str, ...]:
        return gaze_model(self.model).parameters

    @property
    def medians(self) -> dict[str, float]:
        return dict(zip(self.parameters, self.median_rates))

    def describe(self) -> str:
        """The population in words (report.md)."""
        if self.is_paper:
            return ("the paper's: one symmetric gaze switch rate per participant, log-normal "
                    "around 0.2 /s")
        sd = np.sqrt(np.diag(np.array(self.log_cov)))
        if self.model == "markov":
            a, b = self.median_rates
            return (f"fitted to {len(self.fitted_from)} session logs ({self.name}): look-away and "
                    f"look-back rates bivariate log-normal, medians {a:.3f} /s and {b:.3f} /s, "
                    f"log-SDs {sd[0]:.2f} and {sd[1]:.2f}")
        medians = ", ".join(f"{name} {value:.3g}" for name, value in self.medians.items())
        return (f"fitted to {len(self.fitted_from)} session logs ({self.name}): {self.model} "
                f"people, their {len(self.parameters)} parameters multivariate log-normal, medians "
                f"{medians}, log-SDs {', '.join(f'{v:.2f}' for v in sd)}")

    def draw_parameters(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """(n, k) participants' parameters, in the model's order, from a fitted population."""
        if self.is_paper:
            raise ValueError("the paper's population is drawn in study.design")
        k = len(self.median_rates)
        z = rng.standard_normal((n, k))
        logs = np.log(np.array(self.median_rates)) + z @ _square_root(np.array(self.log_cov)).T
        values = np.exp(logs)
        model = gaze_model(self.model)
        for j, name in enumerate(model.parameters):
            values[:, j] = np.clip(values[:, j], *(self.clip if model.is_rate(name) else SHAPE_BOUNDS))
        return values

    def draw(self, rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
        """n Markov participants' (look_away_rate, look_back_rate) from a fitted population."""
        if self.model != "markov":
            raise ValueError(f"a {self.model} population: draw its parameters with draw_parameters")
        values = self.draw_parameters(rng, n)
        return values[:, 0], values[:, 1]


PAPER = Population()


def _square_root(cov: np.ndarray) -> np.ndarray:
    """L with L L^T = cov: Cholesky, or by eigenvalues where cov is only semi-definite."""
    try:
        return np.linalg.cholesky(cov)
    except np.linalg.LinAlgError:
        values, vectors = np.linalg.eigh(cov)
        return vectors * np.sqrt(np.clip(values, 0.0, None))


def population_values(fit: ModelFit) -> list[float]:
    """A log's parameters as its population takes them: a rate at 0 at its
    median-unbiased value (see the module docstring)."""
    out = []
    for name, e in fit.estimates.items():
        value = e.value
        if value == 0.0 and e.at_risk_steps:
            value = -math.expm1(math.log(0.5) / e.at_risk_steps) / fit.dt
        out.append(value)
    return out


def fit_population(fits: list, name: str = "fitted") -> Population:
    """The log-normal of the per-log parameters (see the module docstring): of Markov
    chains (hri_sim.participants.fitting.ChainFit) or of one model's fits
    (hri_sim.participants.model_fit.ModelFit)."""
    if len(fits) < MIN_LOGS:
        raise InvalidInput(f"a population needs at least {MIN_LOGS} fitted logs, got {len(fits)}")
    if hasattr(fits[0], "look_away"):       # Markov chains
        model = "markov"
        values = [[f.look_away.rate, f.look_back.rate] for f in fits]
    else:
        model = fits[0].model.name
        values = [population_values(f) for f in fits]
    logs = np.log(np.array(values))
    cov = np.atleast_2d(np.cov(logs, rowvar=False, ddof=1))
    return Population(name=name, kind="lognormal2" if model == "markov" else "lognormal",
                      median_rates=tuple(float(v) for v in np.exp(logs.mean(axis=0))),
                      log_cov=tuple(tuple(float(v) for v in row) for row in cov),
                      fitted_from=tuple(Path(f.source).name for f in fits), model=model)


def population_document(population: Population, fits: list) -> dict:
    """What population.json holds."""
    model = gaze_model(population.model)
    rows = []
    for f in fits:
        values = ({"look_away_rate": f.look_away.rate, "look_back_rate": f.look_back.rate}
                  if hasattr(f, "look_away") else f.values)
        steps = f.steps if hasattr(f, "steps") else f.transitions + 1
        rows.append({"log": Path(f.source).name, "steps": steps, **values})
    return {
        "format": FORMAT,
        "model": model.name,
        "parameters": list(model.parameters),
        "distribution": "multivariate log-normal of the model's parameters (rates per second, "
                        "shapes): (ln theta) ~ N(ln medians, log_cov), log_cov in the order of "
                        "parameters; drawn rates clipped to clip, shapes to shape_clip",
        "medians": population.medians,
        "log_cov": [list(row) for row in population.log_cov],
        "clip": list(population.clip),
        "shape_clip": list(SHAPE_BOUNDS),
        "estimator": "per log: maximum likelihood (the exact per-step Bernoulli likelihood), a "
                     "rate at 0 at its median-unbiased value; population: mean and covariance "
                     "(n - 1) of the per-log log-parameters",
        "fitted_from": rows,
    }


def load_population(spec: str, model: str | None = None) -> Population:
    """``paper``, or a population.json (either format); one clear PopulationError for
    anything else, or for a population of another model than ``model`` (if given)."""
    if spec == "paper":
        if model not in (None, "markov"):
            raise PopulationError(f"--population paper: the paper's people are markov, not {model}")
        return PAPER
    doc = _read(spec)
    found = doc.get("format") if isinstance(doc, dict) else type(doc).__name__
    if found not in (FORMAT, FORMAT_1):
        raise PopulationError(f"--population {spec}: not a {FORMAT!r} (or {FORMAT_1!r}) file "
                              f"(format: {found!r})")
    try:
        if found == FORMAT_1:
            kind, names = "markov", MARKOV.parameters
            medians = doc["median_rates"]
        else:
            kind = doc["model"]
            if kind not in MODELS:
                raise PopulationError(f"--population {spec}: model: expected one of "
                                      f"{', '.join(MODELS)}, got {kind!r}")
            names = MODELS[kind].parameters
            if list(doc["parameters"]) != list(names):
                raise PopulationError(f"--population {spec}: parameters: expected {list(names)} "
                                      f"for {kind}, got {doc['parameters']!r}")
            medians = doc["medians"]
        values = tuple(medians[name] for name in names)
        cov = np.array(doc["log_cov"], dtype=float)
        logs = tuple(str(entry["log"]) for entry in doc["fitted_from"])
        clip = tuple(doc.get("clip", RATE_BOUNDS))
    except (KeyError, TypeError, ValueError) as exc:
        raise PopulationError(f"--population {spec}: missing or malformed field {exc}") from None
    if model is not None and kind != model:
        raise PopulationError(f"--population {spec}: a population of {kind} people, not {model}")
    key = "median_rates" if found == FORMAT_1 else "medians"
    for name, value in zip(names, values):
        if isinstance(value, bool) or not isinstance(value, (int, float)) \
                or not math.isfinite(value) or value <= 0:
            raise PopulationError(f"--population {spec}: {key}.{name}: expected a positive "
                                  f"{'rate' if MODELS[kind].is_rate(name) else 'shape'}, got {value!r}")
    if len(clip) != 2 or not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                 and math.isfinite(v) for v in clip) \
            or not 0 < clip[0] < clip[1] <= RATE_BOUNDS[1]:
        raise PopulationError(f"--population {spec}: clip: expected positive rates LOW < HIGH <= "
                              f"{RATE_BOUNDS[1]:g} /s, got {doc.get('clip')!r}")
    k = len(names)
    if cov.shape != (k, k) or not np.all(np.isfinite(cov)) or not np.allclose(cov, cov.T) \
            or np.linalg.eigvalsh(cov).min() < -1e-12:
        raise PopulationError(f"--population {spec}: log_cov: expected a symmetric positive "
                              f"semi-definite {k}x{k} matrix")
    return Population(name=Path(spec).name, kind="lognormal2" if kind == "markov" else "lognormal",
                      median_rates=tuple(float(r) for r in values),
                      log_cov=tuple(tuple(float(v) for v in row) for row in cov), fitted_from=logs,
                      clip=(float(clip[0]), float(clip[1])), model=kind)


def _read(spec: str):
    """A population file's JSON, or a PopulationError saying why it cannot be read."""
    path = Path(spec)
    if path.exists() and not path.is_file():        # a folder, /dev/zero, a FIFO: not read
        try:
            check_regular_file(path, "a population.json")
        except InputFileError as exc:
            raise PopulationError(f"--population {exc}") from None
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise PopulationError(f"--population {spec}: no such file (expected 'paper' or a "
                              "population.json from hri-sim fit-participants)") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise PopulationError(f"--population {spec}: cannot read: {getattr(exc, 'strerror', None) or exc}") from None
    except ValueError:
        raise PopulationError(f"--population {spec}: not JSON") from None
