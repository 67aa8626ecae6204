"""The built-in participant models as per-step switch probabilities: a discrete hazard of
the person's state, of what they saw of the robot in the step before, and of how long
their state has lasted.

Every control step k >= 1 a person in state s (1: looking at the robot) who has been
in it for tau steps (tau = 1 on the step it began) and who saw the robot looking
(r = 1) or not (r = 0) during step k - 1 switches with probability h_s(r, tau); their
first step's gaze is drawn with p_initially_looking. The four models:

- ``markov`` (the paper's artificial human, with separate rates):
  h_1 = look_away_rate * dt, h_0 = look_back_rate * dt, whatever r and tau.
- ``reactive``: the rates split by what the person saw,
  h_1(r) = away_rate_robot_looking * dt (r = 1) or away_rate_robot_away * dt (r = 0),
  h_0(r) = back_rate_robot_looking * dt or back_rate_robot_away * dt. Mishra et al.
  (2023, Frontiers in Robotics and AI, N = 33) found that people avert their gaze more
  while a robot looks at them; the 2016 logs show it too (docs/participants.md).
- ``semi-markov``: the dwell in each state has its own distribution, a discrete
  Weibull (Nakagawa & Osaki 1975, IEEE Trans. Reliability 24(5):300-301): the chance
  of a dwell outlasting tau steps is q_s^(tau^beta_s), so
  h_s(tau) = 1 - q_s^(tau^beta_s - (tau - 1)^beta_s), q_s = 1 - rate_s * dt.
  The rate is the hazard of a dwell's first step per second; beta_s < 1: the longer
  a look has lasted the less likely it is to end (and beta_s = 1 is the Markov chain
  exactly); parameters look_away_rate, look_back_rate, look_away_shape,
  look_back_shape.
- ``reactive-semi-markov``: both, q_{s,r} = 1 - rate_{s,r} * dt in the Weibull hazard:
  what the person saw scales the step's share of their dwell's cumulative hazard
  (a proportional-hazards model), with the four rates of ``reactive`` and the two
  shapes of ``semi-markov``.

A model's per-step probabilities are tables, ``SwitchHazard.table(n)``: [state, r,
tau - 1] for tau = 1..n, computed in fixed blocks of dwell so that a person stepping
through a session and the vectorised batch (hri_sim.session.kinematic_batch) read the
same numbers to the bit. Where the shape is 1 the probability is rate * dt itself
(the Markov person's arithmetic).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from controllers.errors import InvalidInput

#: Dwell steps a table is computed in at a time (85 s at dt = 1/3 s): every table is
#: made of the same blocks, whoever asks and for however long.
BLOCK = 256
#: The shapes a model takes: beyond these a discrete Weibull's dwell is all but fixed
#: (a shape of 20) or all but never ends (0.05); a fit that runs into them is refused.
SHAPE_BOUNDS = (0.05, 20.0)


@dataclass(frozen=True)
class GazeModel:
    """A built-in participant model: its parameters' names, in order, and what its
    switch probabilities depend on."""

    name: str
    parameters: tuple[str, ...]
    reacts: bool            # on what the person saw of the robot
    dwells: bool            # on how long their state has lasted
    summary: str

    def rates(self, values: Mapping[str, float]) -> np.ndarray:
        """(2, 2) rates per second by [state, r] (state 1: looking; r 1: robot seen looking)."""
        if self.reacts:
            return np.array([[values["back_rate_robot_away"], values["back_rate_robot_looking"]],
                             [values["away_rate_robot_away"], values["away_rate_robot_looking"]]],
                            dtype=float)
        back, away = values["look_back_rate"], values["look_away_rate"]
        return np.array([[back, back], [away, away]], dtype=float)

    def shapes(self, values: Mapping[str, float]) -> np.ndarray:
        """(2,) Weibull shapes by state (1 where the model has none)."""
        if not self.dwells:
            return np.ones(2)
        return np.array([values["look_back_shape"], values["look_away_shape"]], dtype=float)

    def values(self, rates: np.ndarray, shapes: np.ndarray) -> dict[str, float]:
        """The parameters by name from (2, 2) rates and (2,) shapes (``rates``'s inverse)."""
        if self.reacts:
            out = {"away_rate_robot_looking": rates[1, 1], "away_rate_robot_away": rates[1, 0],
                   "back_rate_robot_looking": rates[0, 1], "back_rate_robot_away": rates[0, 0]}
        else:
            out = {"look_away_rate": rates[1, 0], "look_back_rate": rates[0, 0]}
        if self.dwells:
            out.update(look_away_shape=shapes[1], look_back_shape=shapes[0])
        return {name: float(out[name]) for name in self.parameters}

    def is_rate(self, parameter: str) -> bool:
        return "rate" in parameter

    def rate_cells(self, state: int) -> tuple[tuple[str, int | None], ...]:
        """The rate parameters of a state (1: looking), each with the robot gaze it holds
        for (None: either)."""
        if self.reacts:
            what = "away" if state else "back"
            return ((f"{what}_rate_robot_away", 0), (f"{what}_rate_robot_looking", 1))
        return (("look_away_rate" if state else "look_back_rate", None),)

    @staticmethod
    def shape_name(state: int) -> str:
        return "look_away_shape" if state else "look_back_shape"


REACTIVE_RATES = ("away_rate_robot_looking", "away_rate_robot_away", "back_rate_robot_looking",
                  "back_rate_robot_away")
SHAPES = ("look_away_shape", "look_back_shape")
MARKOV = GazeModel("markov", ("look_away_rate", "look_back_rate"), reacts=False, dwells=False,
                   summary="two rates: looking away, looking back (the default)")
SEMI_MARKOV = GazeModel("semi-markov", MARKOV.parameters + SHAPES, reacts=False, dwells=True,
                        summary="discrete Weibull dwells: a rate and a shape per state")
REACTIVE = GazeModel("reactive", REACTIVE_RATES, reacts=True, dwells=False,
                     summary="four rates: away and back, while the robot was seen looking or not")
REACTIVE_SEMI_MARKOV = GazeModel("reactive-semi-markov", REACTIVE_RATES + SHAPES, reacts=True,
                                 dwells=True, summary="reactive's four rates, semi-markov's shapes")
#: The built-in models, simplest first.
MODELS: dict[str, GazeModel] = {m.name: m for m in (MARKOV, SEMI_MARKOV, REACTIVE,
                                                    REACTIVE_SEMI_MARKOV)}


def gaze_model(name: str) -> GazeModel:
    """The built-in model of that name; an InvalidInput listing them otherwise."""
    if name not in MODELS:
        raise InvalidInput(f"participant model: expected one of {', '.join(MODELS)}, got {name!r}")
    return MODELS[name]


def check_values(model: GazeModel, values: Mapping[str, float], dt: float) -> dict[str, float]:
    """The model's parameters, each a finite number in its range (rates 0..1/dt per second,
    shapes within SHAPE_BOUNDS), and a person who can leave each state; one line naming
    the parameter otherwise."""
    unknown = sorted(set(values) - set(model.parameters))
    if unknown:
        raise InvalidInput(f"{model.name}: {unknown[0]} is not one of its parameters "
                           f"({', '.join(model.parameters)})")
    missing = [p for p in model.parameters if p not in values]
    if missing:
        raise InvalidInput(f"{model.name}: {missing[0]} is missing")
    out = {}
    for name in model.parameters:
        value = values[name]
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) \
                or not math.isfinite(value):
            raise InvalidInput(f"{model.name} {name}: expected a number, got {value!r}")
        if model.is_rate(name) and not 0.0 <= value * dt <= 1.0:
            raise InvalidInput(f"{model.name} {name}: expected 0..{1 / dt:g} per second (at most "
                               f"one switch a control step), got {value!r}")
        if not model.is_rate(name) and not SHAPE_BOUNDS[0] <= value <= SHAPE_BOUNDS[1]:
            raise InvalidInput(f"{model.name} {name}: expected a shape {SHAPE_BOUNDS[0]:g}.."
                               f"{SHAPE_BOUNDS[1]:g}, got {value!r}")
        out[name] = float(value)
    rates = model.rates(out)
    for state, what in ((1, "looks away"), (0, "looks back")):
        if not np.any(rates[state] > 0):
            raise InvalidInput(f"{model.name}: a person who never {what} (every rate of it 0)")
    return out


class SwitchHazard:
    """One person's per-step switch probabilities under a model (see the module docstring).

    ``table(n)``: (2, 2, m) probabilities by [state, r, tau - 1], m >= n (1 where they
    do not depend on tau); ``probability(state, r, tau)``: the same, vectorised.
    """

    def __init__(self, model: GazeModel, values: Mapping[str, float], dt: float):
        self.model = model
        self.values = check_values(model, values, dt)
        self.dt = float(dt)
        self._rates = model.rates(self.values)
        self._shapes = model.shapes(self.values)
        # rate * dt exactly as the Markov person computes it.
        self._p = self._rates * self.dt
        self._constant = bool(np.all(self._shapes == 1.0))
        self._table = self._p[:, :, None].copy() if self._constant else np.empty((2, 2, 0))

    @property
    def reacts(self) -> bool:
        return bool(np.any(self._rates[:, 0] != self._rates[:, 1]))

    @property
    def dwells(self) -> bool:
        return not self._constant

    def table(self, n: int) -> np.ndarray:
        while self._table.shape[2] < n:
            self._table = np.concatenate([self._table, self._block(self._table.shape[2])], axis=2)
        return self._table

    def _block(self, start: int) -> np.ndarray:
        """Probabilities for tau = start + 1 .. start + BLOCK."""
        tau = np.arange(start + 1, start + BLOCK + 1, dtype=float)
        out = np.empty((2, 2, BLOCK))
        for state in (0, 1):
            beta = self._shapes[state]
            if beta == 1.0:
                out[state] = self._p[state][:, None]
                continue
            # The dwell's cumulative hazard this step adds, tau^beta - (tau - 1)^beta.
            share = np.power(tau, beta) - np.power(tau - 1.0, beta)
            for r in (0, 1):
                p = self._p[state, r]
                out[state, r] = 1.0 if p >= 1.0 else -np.expm1(np.log1p(-p) * share)
        return out

    def probability(self, state, r, tau) -> np.ndarray:
        """Switch probabilities for arrays of state, r and tau (tau >= 1)."""
        tau = np.asarray(tau, dtype=np.int64)
        table = self.table(int(tau.max()) if tau.size else 1)
        index = np.minimum(tau, table.shape[2]) - 1
        return table[np.asarray(state, dtype=np.int64), np.asarray(r, dtype=np.int64), index]


def markov_values(look_away_rate: float, look_back_rate: float) -> dict[str, float]:
    return {"look_away_rate": float(look_away_rate), "look_back_rate": float(look_back_rate)}


def nested_defaults(model: GazeModel, look_away_rate: float, look_back_rate: float) -> dict[str, float]:
    """The model's parameters for the Markov person with these rates (it nests every
    model): each reactive rate the Markov rate of its direction, shapes 1."""
    rates = MARKOV.rates(markov_values(look_away_rate, look_back_rate))
    return model.values(rates, np.ones(2))
