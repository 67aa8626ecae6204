"""What a power analysis simulates and tests: its arms, design, measure, test, sizes
and pool of sessions, checked once.

An arm is a policy in a condition (a goal): ``--compare mpc,aversion`` in one
condition compares policies, ``--compare mpc --conditions connection,awkward`` (the
paper's study) compares conditions, and both lists at once compare every policy in
every condition. A policy may be given a name of its own, ``NAME=POLICY``, so that a
policy can be compared with itself (``--compare a=mpc,b=mpc``: two arms that differ
only in their sessions' seeds, whose power is the test's type I error).

- ``between``: each replicate study has N participants per arm, each in one arm;
- ``within``: N participants, each meeting every arm (one session each, with a seed of
  its own: a person does not repeat their gaze because the robot changed), paired.

The pool (study/power_pool.py) holds ``pool`` sessions per arm (between) or
participants (within), in ``blocks`` independent blocks; replicate study r draws its
participants from block r mod blocks (study/power_estimate.py says why).
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import asdict, dataclass

import numpy as np

from controllers.errors import InvalidInput
from controllers.eye_contact.model import GOALS
from study.analysis import ARM_TESTS, ROW_MEASURES
from study.mixed_model import DESCRIPTION as MIXED_DESCRIPTION
from study.population import PAPER, Population

DESIGNS = ("between", "within")
#: The tests by name: the design each fits, and what it is in words.
TESTS: dict[str, tuple[str, str]] = {
    **{t.name: (t.design, t.description) for t in ARM_TESTS.values()},
    "mixed": ("within", MIXED_DESCRIPTION),
}
DEFAULT_TEST = {"between": "welch", "within": "paired-t"}
#: The measures a power analysis can test: every number of a study's row.
MEASURES = ROW_MEASURES
DEFAULT_SIZES = (8, 12, 16, 24, 32, 48, 64, 96)
MIN_REPLICATES = 10
MAX_REPLICATES = 1_000_000
MAX_N = 100_000
#: The default pool: 100 x the largest N sessions per arm, in blocks of 4 x the largest N.
#: A block of 4 N keeps a replicate's draw to a quarter of its block (the pool's share
#: of the estimate's variance grows as 1 / (1 - N / block)); 25 blocks give the
#: interval 24 degrees of freedom (study/power_estimate.py; docs/power.md has the
#: measured coverage).
POOL_PER_LARGEST_N = 100
BLOCK_PER_LARGEST_N = 4
#: A pool smaller than two blocks of the largest N leaves no independent block to
#: measure its own variance by.
MIN_POOL_PER_LARGEST_N = 2
MAX_POOL = 10_000_000


@dataclass(frozen=True)
class PowerArm:
    """One arm: who decides the robot's gaze, under which goal, by which name."""

    name: str
    policy: str
    condition: str


def parse_arms(compare: str, conditions: str) -> tuple[PowerArm, ...]:
    """The arms of ``--compare`` x ``--conditions``; an arm (a name) given twice, an
    unknown condition or fewer than two arms is an InvalidInput."""
    policies = [item.strip() for item in compare.split(",")]
    if any(not item for item in policies):
        raise InvalidInput(f"--compare: an empty item in {compare!r}")
    named = []
    for item in policies:
        name, sep, policy = item.partition("=")
        name, policy = (name.strip(), policy.strip()) if sep else (item, item)
        if not name or not policy:
            raise InvalidInput(f"--compare: expected POLICY or NAME=POLICY, got {item!r}")
        named.append((name, policy))
    goals = [c.strip() for c in conditions.split(",")]
    for c in goals:
        if c not in GOALS:
            raise InvalidInput(f"--conditions: unknown condition {c!r} (expected "
                               f"{', '.join(GOALS)})")
    for kind, names in (("--compare: arm", [n for n, _ in named]), ("--conditions:", goals)):
        repeated = sorted({n for n in names if names.count(n) > 1})
        if repeated:
            hint = " (to compare a policy with itself, name the arms apart: a=mpc,b=mpc)" \
                if kind.startswith("--compare") else ""
            raise InvalidInput(f"{kind} {repeated[0]} is named twice{hint}")
    arms = []
    for name, policy in named:
        for goal in goals:
            label = f"{name}/{goal}" if len(named) > 1 and len(goals) > 1 else \
                (name if len(named) > 1 else goal)
            arms.append(PowerArm(label, policy, goal))
    if len(arms) < 2:
        raise InvalidInput("--compare, --conditions: one arm; a power analysis compares two or "
                           "more (several policies, or several conditions)")
    return tuple(arms)


def parse_sizes(text: str) -> tuple[int, ...]:
    """``--n 8,12,16``: whole numbers, each at least 2, none twice; in increasing order."""
    try:
        sizes = [int(item) for item in text.split(",")]
    except ValueError:
        raise InvalidInput(f"--n: expected whole numbers separated by commas, got {text!r}") from None
    return tuple(sorted(sizes))


@dataclass(frozen=True)
class PowerPlan:
    """Everything a power analysis's result depends on; the same plan, the same result."""

    arms: tuple[PowerArm, ...]
    design: str = "between"
    measure: str = "robot_eye_contact_realised"
    test: str | None = None             # None: welch (between) or paired-t (within)
    sizes: tuple[int, ...] = DEFAULT_SIZES
    replicates: int = 1000
    alpha: float = 0.05
    population: Population = PAPER
    pool: int | None = None             # per arm (between) or participants (within)
    seconds: tuple[float, float] = (60.0, 90.0)
    kinematic: bool = False
    seed: int = 0
    participant: str = "markov"         # the participant model (hri_sim.participants.base)

    def __post_init__(self) -> None:
        if self.design not in DESIGNS:
            raise InvalidInput(f"--design: expected one of {', '.join(DESIGNS)}, got {self.design!r}")
        if self.test is None:
            object.__setattr__(self, "test", DEFAULT_TEST[self.design])
        if self.test not in TESTS:
            raise InvalidInput(f"--test: expected one of {', '.join(TESTS)}, got {self.test!r}")
        fits = TESTS[self.test][0]
        if fits != self.design:
            what = "independent groups" if fits == "between" else "participants measured in every arm"
            raise InvalidInput(f"--test {self.test}: a test of {what}; it fits --design {fits}, "
                               f"not {self.design}")
        if len(self.arms) < 2:
            raise InvalidInput("arms: a power analysis compares two or more")
        if len({a.name for a in self.arms}) != len(self.arms):
            raise InvalidInput("arms: an arm is named twice")
        if self.test != "mixed" and len(self.arms) != 2:
            raise InvalidInput(f"--test {self.test}: compares two arms, got {len(self.arms)} "
                               f"({', '.join(a.name for a in self.arms)}); --test mixed (with "
                               f"--design within) takes several")
        if self.measure not in MEASURES:
            raise InvalidInput(f"--measure: unknown measure {self.measure!r} (expected one of "
                               f"{', '.join(MEASURES)})")
        if not self.sizes:
            raise InvalidInput("--n: expected at least one N")
        for n in self.sizes:
            if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 2 <= n <= MAX_N:
                raise InvalidInput(f"--n: each N from 2 to {MAX_N}, got {n!r}")
        if len(set(self.sizes)) != len(self.sizes):
            raise InvalidInput(f"--n: an N is listed twice ({','.join(map(str, self.sizes))})")
        object.__setattr__(self, "sizes", tuple(sorted(int(n) for n in self.sizes)))
        if isinstance(self.replicates, bool) or not isinstance(self.replicates, (int, np.integer)) \
                or not MIN_REPLICATES <= self.replicates <= MAX_REPLICATES:
            raise InvalidInput(f"--replicates: expected {MIN_REPLICATES} to {MAX_REPLICATES} "
                               f"(fewer cannot estimate a power), got {self.replicates!r}")
        if isinstance(self.alpha, bool) or not isinstance(self.alpha, (int, float)) \
                or not math.isfinite(self.alpha) or not 0 < self.alpha < 1:
            raise InvalidInput(f"--alpha: expected a level between 0 and 1 (exclusive), got "
                               f"{self.alpha!r}")
        if not isinstance(self.population, Population):
            raise InvalidInput(f"population: expected a Population, got {self.population!r}")
        if self.pool is None:
            object.__setattr__(self, "pool", POOL_PER_LARGEST_N * self.largest)
        least = MIN_POOL_PER_LARGEST_N * self.largest
        if isinstance(self.pool, bool) or not isinstance(self.pool, (int, np.integer)) \
                or not least <= self.pool <= MAX_POOL:
            raise InvalidInput(f"--pool: expected {least} (two blocks of the largest N, "
                               f"{self.largest}) to {MAX_POOL} sessions per arm, got {self.pool!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer)) or self.seed < 0:
            raise InvalidInput(f"--seed: expected a whole number >= 0, got {self.seed!r}")
        from hri_sim.participants.base import PARTICIPANTS
        if self.participant not in PARTICIPANTS:
            raise InvalidInput(f"--participant: expected one of {', '.join(PARTICIPANTS)}, got "
                               f"{self.participant!r}")
        from hri_sim.policies.registry import resolve_factory
        for arm in self.arms:
            resolve_factory(arm.policy)
        for arm in self.arms:       # the sessions' own checks (seconds, options), once
            self.study_design(arm)

    @property
    def largest(self) -> int:
        return max(self.sizes)

    @property
    def blocks(self) -> int:
        """Independent blocks of the pool: one per 4 x the largest N, at least 2, at most
        one per replicate study."""
        return int(min(self.replicates, max(2, self.pool // (BLOCK_PER_LARGEST_N * self.largest))))

    def block_bounds(self) -> list[tuple[int, int]]:
        """[start, stop) of each block in the pool, as equal as whole sessions allow."""
        edges = np.linspace(0, self.pool, self.blocks + 1).round().astype(int)
        return [(int(a), int(b)) for a, b in zip(edges[:-1], edges[1:])]

    def contrasts(self) -> list[tuple[int, int]]:
        """The differences estimated: the first arm against each other one."""
        return [(0, j) for j in range(1, len(self.arms))]

    def contrast_name(self, pair: tuple[int, int]) -> str:
        return f"{self.arms[pair[0]].name} - {self.arms[pair[1]].name}"

    def study_design(self, arm: PowerArm):
        """The study design whose participants() and session options an arm's pool
        sessions take (study/design.py): one condition, one policy, this population."""
        from study.design import StudyDesign
        return StudyDesign(participants=2, conditions=(arm.condition,), seconds=self.seconds,
                           seed=0, kinematic=self.kinematic, policies=(arm.policy,),
                           population=self.population)

    def sessions(self) -> int:
        """How many sessions the pool holds, all arms together."""
        return self.pool * len(self.arms)

    def as_record(self) -> dict:
        """The plan as plain values (the manifest, power.json)."""
        record = asdict(self)
        record["arms"] = [asdict(a) for a in self.arms]
        record["population"] = self.population.name
        record["population_detail"] = asdict(self.population)
        record["sizes"] = list(self.sizes)
        record["seconds"] = list(self.seconds)
        record["blocks"] = self.blocks
        return record

    def fingerprint(self) -> str:
        """Identifies the analysis's results: a different plan is a different analysis."""
        text = json.dumps(self.as_record(), sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]
