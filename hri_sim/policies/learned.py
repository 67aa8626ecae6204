"""A trained policy as a gaze policy: ``learned:DIR``, the folder ``hri-sim train`` wrote.

``DIR/policy.json`` (``FORMAT``) names what the model was trained on: its name, the
algorithm, the goal, the observation (kind and ``OBSERVATION_VERSION``), the person
or population, the session length, steps, seed and the versions of what trained it;
``DIR/model.zip`` is the Stable-Baselines3 model. A learned policy decides every
control step from ``controllers.policies.observation.encode(belief)``, the vector the
environment gave it in training, greedily (``deterministic=True``).

Refused in one line (a PolicyError, exit 2 on the command line): a folder that is
missing or has no policy.json, a policy.json that is not one, a model trained for
another goal or on another observation version, a model file that is missing or
corrupt, and Stable-Baselines3 not installed (``pip install 'hri-sim[learn]'``).
"""

from __future__ import annotations

import json
import re
from functools import lru_cache
from pathlib import Path

import numpy as np

from controllers.policies import Belief, PolicyContext, PolicyError
from controllers.policies.observation import KINDS, OBSERVATION_VERSION, encode, observation_space

PREFIX = "learned:"
FORMAT = "hri-sim learned policy/1"
POLICY_FILE = "policy.json"
MODEL_FILE = "model.zip"
#: The algorithms ``hri-sim train`` takes, by their Stable-Baselines3 class.
ALGORITHMS = {"ppo": "PPO", "dqn": "DQN", "a2c": "A2C"}
#: A name a policy can have (it names files: P001-NAME.json).
NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,63}")
INSTALL = "pip install 'hri-sim[learn]'"


def is_learned(spec: str) -> bool:
    return isinstance(spec, str) and spec.startswith(PREFIX)


def folder_of(spec: str) -> Path:
    return Path(spec[len(PREFIX):])


def read_description(spec: str) -> dict:
    """``DIR/policy.json`` of ``learned:DIR``, checked; a PolicyError in one line otherwise."""
    folder = folder_of(spec)
    if not str(folder) or str(folder) == ".":
        raise PolicyError(f"policy {spec}: expected learned:DIR, the folder hri-sim train wrote")
    path = folder / POLICY_FILE
    if not folder.is_dir():
        raise PolicyError(f"policy {spec}: no such folder {folder}")
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise PolicyError(f"policy {spec}: {path} is missing (not a folder hri-sim train "
                          f"wrote)") from None
    except OSError as exc:
        raise PolicyError(f"policy {spec}: {path} cannot be read ({exc.strerror})") from None
    try:
        described = json.loads(text)
    except ValueError:
        raise PolicyError(f"policy {spec}: {path} is not JSON") from None
    if not isinstance(described, dict) or described.get("format") != FORMAT:
        raise PolicyError(f"policy {spec}: {path} is not a learned policy's description "
                          f"(expected format {FORMAT!r})")
    for key, kind in (("name", str), ("algorithm", str), ("goal", str), ("observation", str),
                      ("observation_version", int)):
        if not isinstance(described.get(key), kind) or isinstance(described.get(key), bool):
            raise PolicyError(f"policy {spec}: {path} has no {key}")
    if described["observation_version"] != OBSERVATION_VERSION:
        raise PolicyError(f"policy {spec}: trained on observation version "
                          f"{described['observation_version']}, this hri-sim gives version "
                          f"{OBSERVATION_VERSION}: train it again")
    if described["observation"] not in KINDS:
        raise PolicyError(f"policy {spec}: unknown observation {described['observation']!r}")
    if described["algorithm"] not in ALGORITHMS:
        raise PolicyError(f"policy {spec}: unknown algorithm {described['algorithm']!r}")
    if not NAME.fullmatch(described["name"]):
        raise PolicyError(f"policy {spec}: its name {described['name']!r} is not a name "
                          f"(letters, digits, _ . -)")
    return described


def load_model(spec: str, algorithm: str, path: Path):
    """The Stable-Baselines3 model saved at ``path``, on the CPU (loaded once per process
    while the file is unchanged: a study's worker runs many sessions with it)."""
    try:
        stamp = path.stat().st_mtime_ns
    except OSError:
        stamp = None
    return _load_model(spec, algorithm, path, stamp)


@lru_cache(maxsize=4)
def _load_model(spec: str, algorithm: str, path: Path, stamp: int | None):
    try:
        import stable_baselines3
    except ImportError:
        raise PolicyError(f"policy {spec}: needs Stable-Baselines3 ({INSTALL})") from None
    import torch
    torch.set_num_threads(1)        # one small network per session; workers run in parallel
    cls = getattr(stable_baselines3, ALGORITHMS[algorithm])
    if not path.is_file():
        raise PolicyError(f"policy {spec}: {path} is missing")
    try:
        return cls.load(str(path), device="cpu")
    except Exception as exc:  # noqa: BLE001 - a corrupt zip fails in many ways
        detail = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise PolicyError(f"policy {spec}: {path} cannot be loaded ({detail[:120]})") from None


class LearnedPolicy:
    """A trained model deciding one control step at a time from the observation."""

    decision_steps = 1

    def __init__(self, name: str, model, space, eye_contact_model, description: dict):
        self.name = name
        self.model, self.space, self.eye_contact_model = model, space, eye_contact_model
        self.description = description

    def decide(self, belief: Belief, steps: int) -> list[int]:
        out = []
        for _ in range(steps):
            obs = encode(belief, self.space, self.eye_contact_model)
            action, _ = self.model.predict(obs, deterministic=True)
            out.append(int(np.asarray(action).item()))
        return out


def make_learned(spec: str, context: PolicyContext) -> LearnedPolicy:
    """``learned:DIR`` for one session: refused if it was trained for another goal."""
    described = read_description(spec)
    goal = context.model.goal.name
    if described["goal"] != goal:
        raise PolicyError(f"policy {spec}: trained for the {described['goal']} goal, the "
                          f"session's is {goal}")
    model = load_model(spec, described["algorithm"], folder_of(spec) / MODEL_FILE)
    steps = context.session_steps or 1
    space = observation_space(context.model, steps, described["observation"])
    return LearnedPolicy(described["name"], model, space, context.model, described)
