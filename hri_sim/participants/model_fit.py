"""Maximum-likelihood fits of the participant models to logged transitions, with 95 %
intervals (the models: hri_sim.participants.hazard; the likelihood:
hri_sim.participants.likelihood).

The likelihood factorises by the state the person is in, so each state's parameters are
fitted on their own steps at risk.

- A rate whose probability does not depend on the dwell (``markov``, ``reactive``) is a
  binomial proportion: its ML per-step probability is switches / steps at risk, the
  rate that over dt, and its interval the exact (Clopper-Pearson) binomial interval
  of the count, over dt.
- Where the dwell matters (``semi-markov``, ``reactive-semi-markov``) each state's
  shape beta is found by maximising the profile likelihood over ln beta (bounded to
  hazard.SHAPE_BOUNDS; a fit that runs into a bound is refused), each rate given beta
  by the root of its score (a complementary log-log binomial model with offset
  ln(tau^beta - (tau - 1)^beta)). Intervals: Wald on the log scale of each free
  parameter (c = -ln(1 - rate dt), and beta) from the observed information.

A rate with steps at risk but no switch among them has the ML estimate 0 (a boundary:
the fitted person never switches there); its interval is [0, the rate at which that
run of no switches has likelihood ratio 3.84]. A parameter with no step at risk, or a
state the person never leaves, cannot be fitted: ``NotFittable``, naming the log and
the parameter.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, minimize_scalar
from scipy.stats import beta as beta_distribution

from controllers.errors import InvalidInput
from hri_sim.participants.hazard import SHAPE_BOUNDS, GazeModel
from hri_sim.participants.likelihood import Transitions, log_likelihood

Z95 = 1.959963984540054      # the standard normal's 97.5th percentile
CHI2_1_95 = 3.841458820694124  # the chi-square (1 df) 95th percentile
#: The largest -ln(1 - p) a dwelling rate takes (p = 1 - 1e-22): a cell in which the
#: person switched on every step at risk.
C_MAX = 50.0


class NotFittable(InvalidInput):
    """A gaze sequence that does not identify a model's parameters."""


@dataclass(frozen=True)
class Estimate:
    """One parameter's ML value and 95 % interval; for a rate, its switches and steps at risk."""

    value: float
    ci95: tuple[float, float] | None
    switches: int | None = None
    at_risk_steps: int | None = None

    def as_dict(self) -> dict:
        out = {"value": self.value, "ci95": None if self.ci95 is None else list(self.ci95)}
        if self.switches is not None:
            out.update(switches=self.switches, at_risk_steps=self.at_risk_steps)
        return out


@dataclass(frozen=True)
class ModelFit:
    """A model fitted to one log's (or the pooled logs') transitions."""

    model: GazeModel
    source: str
    dt: float
    estimates: dict[str, Estimate]
    log_likelihood: float
    transitions: int
    initially_looking: float

    @property
    def values(self) -> dict[str, float]:
        return {name: e.value for name, e in self.estimates.items()}

    @property
    def parameter_count(self) -> int:
        return len(self.estimates)

    @property
    def aic(self) -> float:
        return 2.0 * self.parameter_count - 2.0 * self.log_likelihood

    @property
    def bic(self) -> float:
        return self.parameter_count * math.log(self.transitions) - 2.0 * self.log_likelihood

    def as_dict(self) -> dict:
        return {"model": self.model.name, "parameters": {k: e.as_dict() for k, e in self.estimates.items()},
                "log_likelihood": self.log_likelihood, "parameter_count": self.parameter_count,
                "transitions": self.transitions, "aic": self.aic, "bic": self.bic}


def binomial_interval(switches: int, steps: int) -> tuple[float, float]:
    """The exact (Clopper-Pearson) 95 % interval of a per-step probability."""
    low = 0.0 if switches == 0 else float(beta_distribution.ppf(0.025, switches, steps - switches + 1))
    high = 1.0 if switches == steps else float(beta_distribution.ppf(0.975, switches + 1, steps - switches))
    return low, high


def _what(model: GazeModel, state: int, robot: int | None) -> str:
    """The steps at risk of a cell, in words."""
    doing = "looked at the robot" if state else "looked away"
    if robot is None:
        return f"the person never {doing}"
    return f"the person never {doing} while the robot was {'looking' if robot else 'looking away'}"


def fit_model(model: GazeModel, data: Transitions) -> ModelFit:
    """The model's ML fit to ``data`` (see the module docstring)."""
    estimates: dict[str, Estimate] = {}
    for state in (1, 0):
        at = data.cell(state)
        if not at.any():
            names = ", ".join(name for name, _ in model.rate_cells(state))
            raise NotFittable(f"{data.source}: {model.name}: {_what(model, state, None)}, so "
                              f"{names} cannot be fitted")
        if not data.switched[at].any():
            raise NotFittable(f"{data.source}: {model.name}: the person never "
                              f"{'looks away' if state else 'looks back'}, so "
                              f"{model.rate_cells(state)[0][0] if not model.reacts else 'its rates'} "
                              "cannot be fitted")
        cells = []
        for name, robot in model.rate_cells(state):
            mask = data.cell(state, robot)
            if not mask.any():
                raise NotFittable(f"{data.source}: {model.name}: {name} cannot be fitted: "
                                  f"{_what(model, state, robot)} (no step at risk)")
            cells.append((name, mask))
        if model.dwells:
            estimates.update(_fit_dwelling(model, data, state, cells))
        else:
            for name, mask in cells:
                n, steps = int(data.switched[mask].sum()), int(mask.sum())
                low, high = binomial_interval(n, steps)
                estimates[name] = Estimate(n / (data.dt * steps), (low / data.dt, high / data.dt),
                                           n, steps)
    estimates = {name: estimates[name] for name in model.parameters}
    values = {name: e.value for name, e in estimates.items()}
    return ModelFit(model=model, source=data.source, dt=data.dt, estimates=estimates,
                    log_likelihood=log_likelihood(model, values, data), transitions=data.count,
                    initially_looking=data.initially_looking)


# -- dwelling models --------------------------------------------------------------------

@dataclass(frozen=True)
class _Cell:
    """One rate's steps at risk, by dwell: tau, switches and stays at each."""

    tau: np.ndarray
    switches: np.ndarray
    stays: np.ndarray

    @classmethod
    def of(cls, data: Transitions, mask: np.ndarray) -> "_Cell":
        tau, inverse = np.unique(data.dwell[mask], return_inverse=True)
        switched = data.switched[mask]
        return cls(tau.astype(float), np.bincount(inverse, weights=switched, minlength=tau.size),
                   np.bincount(inverse, weights=~switched, minlength=tau.size))

    def share(self, beta: float) -> np.ndarray:
        return np.power(self.tau, beta) - np.power(self.tau - 1.0, beta)

    def log_likelihood(self, c: float, beta: float) -> float:
        share = self.share(beta)
        if c == 0.0:
            return 0.0 if not self.switches.any() else -math.inf
        return float(np.sum(self.switches * np.log(-np.expm1(-c * share)))
                     - c * np.sum(self.stays * share))

    def best_c(self, beta: float) -> float:
        """The ML c = -ln(1 - rate dt) given beta: the root of the score."""
        share = self.share(beta)
        n, exposure = float(self.switches.sum()), float(np.sum(self.stays * share))
        if n == 0:
            return 0.0
        if exposure == 0:
            return C_MAX

        def score(c: float) -> float:
            return float(np.sum(self.switches * share / np.expm1(c * share))) - exposure
        high = n / exposure            # expm1(x) > x: the score is negative here
        low = high / 2
        while score(low) <= 0:
            low /= 10
        return min(brentq(score, low, high, xtol=1e-14, rtol=1e-12), C_MAX)


def _fit_dwelling(model: GazeModel, data: Transitions, state: int, cells) -> dict[str, Estimate]:
    """One state's rates and shape (profile likelihood over ln beta), with Wald intervals."""
    parts = [(name, mask, _Cell.of(data, mask)) for name, mask in cells]
    shape = model.shape_name(state)

    def profile(log_beta: float) -> float:
        beta = math.exp(log_beta)
        return sum(cell.log_likelihood(cell.best_c(beta), beta) for _, _, cell in parts)
    bounds = tuple(math.log(b) for b in SHAPE_BOUNDS)
    found = minimize_scalar(lambda v: -profile(v), bounds=bounds, method="bounded",
                            options={"xatol": 1e-7})
    log_beta = float(found.x)
    if min(log_beta - bounds[0], bounds[1] - log_beta) < 1e-3:
        raise NotFittable(f"{data.source}: {model.name}: {shape} cannot be fitted: the dwells run "
                          f"it to the bound {math.exp(log_beta):.3g} (too few switches)")
    beta = math.exp(log_beta)
    cs = [cell.best_c(beta) for _, _, cell in parts]
    free = [i for i, c in enumerate(cs) if 0.0 < c < C_MAX]

    def joint(theta: np.ndarray) -> float:
        b = math.exp(theta[-1])
        c = list(cs)
        for i, value in zip(free, theta[:-1]):
            c[i] = math.exp(value)
        return sum(cell.log_likelihood(ci, b) for (_, _, cell), ci in zip(parts, c))
    theta = np.array([math.log(cs[i]) for i in free] + [log_beta])
    se = _wald_se(joint, theta)
    out = {}
    for i, (name, mask, cell) in enumerate(parts):
        n, steps = int(data.switched[mask].sum()), int(mask.sum())
        if i in free and se is not None:
            j = free.index(i)
            ci = tuple(_rate(math.exp(theta[j] + sign * Z95 * se[j]), data.dt) for sign in (-1, 1))
        elif cs[i] == 0.0:
            # No switch: l(c) = -c * exposure, so 2 (l(0) - l(c)) = 3.84 at c = 1.92 / exposure.
            ci = (0.0, _rate(CHI2_1_95 / 2 / float(np.sum(cell.stays * cell.share(beta))), data.dt))
        else:
            ci = None
        out[name] = Estimate(_rate(cs[i], data.dt), ci, n, steps)
    shape_ci = None if se is None else (math.exp(log_beta - Z95 * se[-1]),
                                        math.exp(log_beta + Z95 * se[-1]))
    out[shape] = Estimate(beta, shape_ci)
    return out


def _rate(c: float, dt: float) -> float:
    """The rate per second of a dwell's first step from c = -ln(1 - rate dt)."""
    return float(-math.expm1(-c) / dt)


def _wald_se(loglik, theta: np.ndarray, step: float = 1e-4) -> np.ndarray | None:
    """Standard errors from the observed information (a central-difference Hessian), or
    None where it is not positive definite."""
    k = theta.size
    hessian = np.empty((k, k))
    for i in range(k):
        for j in range(i, k):
            def at(di: float, dj: float) -> float:
                t = theta.copy()
                t[i] += di
                t[j] += dj
                return loglik(t)
            value = (at(step, step) - at(step, -step) - at(-step, step) + at(-step, -step)) / (4 * step * step)
            hessian[i, j] = hessian[j, i] = value
    try:
        cov = np.linalg.inv(-hessian)
    except np.linalg.LinAlgError:
        return None
    variances = np.diag(cov)
    if not np.all(np.isfinite(variances)) or np.any(variances <= 0):
        return None
    return np.sqrt(variances)
