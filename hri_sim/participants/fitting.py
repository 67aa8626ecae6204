"""The person's gaze in a logged session, fitted as a two-state Markov chain.

Between consecutive control steps a person looking at the robot either looks
away or keeps looking; a person looking away either looks back or not: each step
at risk a Bernoulli trial. The maximum-likelihood probability of each kind of
switch is its count over the steps at risk (the steps spent in the state it
leaves, the last step excluded as it has no successor), and its rate that over dt
(switches over the time at risk). Its 95 % interval is the exact binomial
(Clopper-Pearson) interval of the count, over dt. The other participant models'
fits are hri_sim.participants.model_fit's; this is the Markov chain's, with the
sequence's own statistics (the fraction looking, the mean dwells).
"""

from __future__ import annotations

import warnings
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from controllers.eye_contact.model import EyeContactModel
from hri_sim.infra.errors import LogFormatError
from hri_sim.participants.likelihood import Transitions, transitions
from hri_sim.participants.markov import HumanTraits
from hri_sim.participants.model_fit import NotFittable, binomial_interval
from hri_sim.original_logs.log_format import OriginalLog, read_original_log

ROBOT_GAZE = 0          # u0: the robot looks at the person
HUMAN_GAZE = 1          # u1: the person looks at the robot
DT = EyeContactModel().dt      # the logs' control step, 1/3 s


@dataclass(frozen=True)
class RateEstimate:
    rate: float             # per second
    ci95: tuple[float, float]
    switches: int
    at_risk_s: float


@dataclass(frozen=True)
class ChainFit:
    """One session's gaze as a fitted chain."""

    source: str
    steps: int
    dt: float
    look_away: RateEstimate         # while looking at the robot
    look_back: RateEstimate         # while looking away
    fraction_looking: float
    mean_look_s: float | None       # mean dwell looking, complete runs only
    mean_away_s: float | None       # mean dwell away, complete runs only
    initially_looking: int

    def traits(self, p_initially_looking: float | None = None) -> HumanTraits:
        """A synthetic participant with this chain (starting as the session started, by default)."""
        start = float(self.initially_looking) if p_initially_looking is None else p_initially_looking
        return HumanTraits(look_away_rate=self.look_away.rate, look_back_rate=self.look_back.rate,
                           p_initially_looking=start)

    def as_dict(self) -> dict:
        out = asdict(self)
        for key in ("look_away", "look_back"):
            out[key]["ci95"] = list(out[key]["ci95"])
        return out


def bernoulli_rate(count: int, steps: int, dt: float) -> RateEstimate:
    """The rate count / (steps dt) with the exact binomial 95 % interval of the count, over dt."""
    low, high = binomial_interval(int(count), int(steps))
    return RateEstimate(rate=count / (dt * steps), ci95=(low / dt, high / dt),
                        switches=int(count), at_risk_s=float(dt * steps))


def mean_complete_run(gaze: np.ndarray, state: int, dt: float) -> float | None:
    """The mean length (s) of the runs of ``state``, the first and last run (cut by the
    sequence's edges) left out; None without such a run."""
    gaze = np.asarray(gaze)
    edges = np.flatnonzero(gaze[1:] != gaze[:-1]) + 1     # where each later run starts
    lengths = np.diff(edges)                               # the complete runs
    mine = lengths[gaze[edges[:-1]] == state]
    return float(dt * mine.mean()) if mine.size else None


def fit_gaze(gaze, dt: float = DT, source: str = "gaze") -> ChainFit:
    """Fit the chain to a 0/1 gaze sequence, one value per control step."""
    gaze = np.asarray(gaze, dtype=int)
    if gaze.ndim != 1 or len(gaze) < 2:
        raise NotFittable(f"{source}: fewer than two steps of gaze, nothing to fit")
    if not np.all((gaze == 0) | (gaze == 1)):
        raise NotFittable(f"{source}: gaze must be 0 or 1")
    before, after = gaze[:-1], gaze[1:]
    away = int(np.sum((before == 1) & (after == 0)))
    back = int(np.sum((before == 0) & (after == 1)))
    if away == 0 and back == 0:
        raise NotFittable(f"{source}: the person's gaze never switches ({len(gaze)} steps), "
                          "so neither rate can be fitted")
    if away == 0 or back == 0:
        missing = "looks away" if away == 0 else "looks back"
        raise NotFittable(f"{source}: the person never {missing}, so that rate cannot be fitted")
    return ChainFit(source=source, steps=len(gaze), dt=float(dt),
                    look_away=bernoulli_rate(away, int(np.sum(before == 1)), dt),
                    look_back=bernoulli_rate(back, int(np.sum(before == 0)), dt),
                    fraction_looking=float(gaze.mean()),
                    mean_look_s=mean_complete_run(gaze, 1, dt),
                    mean_away_s=mean_complete_run(gaze, 0, dt),
                    initially_looking=int(gaze[0]))


def read_log(path: str | Path) -> tuple[OriginalLog, list[str]]:
    """A 2016 log and the reader's warnings; LogFormatError for one that cannot be read."""
    path = Path(path)
    if path.is_file() and path.stat().st_size == 0:
        raise LogFormatError(f"{path}: empty file, no logged steps")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        log = read_original_log(path)
    return log, [str(w.message) for w in caught]


def fit_log(path: str | Path) -> tuple[ChainFit, list[str]]:
    """Fit the logged person's gaze (u1) of a 2016 log; returns the fit and the reader's warnings.

    Raises LogFormatError for a log that cannot be read, NotFittable for one whose
    gaze does not identify both rates.
    """
    log, warned = read_log(path)
    return fit_gaze(log.u[:, HUMAN_GAZE], DT, source=str(path)), warned


def log_transitions(log: OriginalLog, source: str) -> Transitions:
    """The logged person's transitions (u1), with the robot gaze (u0) they saw."""
    if len(log.u) < 2:
        raise NotFittable(f"{source}: fewer than two steps of gaze, nothing to fit")
    return transitions(log.u[:, HUMAN_GAZE], log.u[:, ROBOT_GAZE], DT, source=source)


__all__ = ["ChainFit", "LogFormatError", "NotFittable", "RateEstimate", "bernoulli_rate",
           "fit_gaze", "fit_log", "log_transitions", "read_log"]
