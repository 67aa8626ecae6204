"""A user's own part named ``package.module:factory`` (a policy, a participant model):
imported and looked up once, its failures one line in the caller's error type.

Importing a module runs user code, so any Exception or SystemExit it raises is the
user's error, reported with its type and first line (``describe``), never a traceback.
"""

from __future__ import annotations

import importlib
from typing import Callable

from hri_sim.infra.errors import first_line

#: What importing user code may raise that is the user's error, not the run's end.
USER_CODE_FAILURES = (Exception, SystemExit)


def describe_failure(exc: BaseException) -> str:
    """A failure of user code in a few words: its type and first line."""
    return f"{type(exc).__name__}: {first_line(exc, 'no message')}"


def load_factory(spec: str, kind: str, error: type[Exception],
                 describe: Callable[[BaseException], str] = describe_failure) -> Callable:
    """The callable ``attr`` of ``module`` for ``spec = "module:attr"``.

    kind names the part in messages ("policy", "participant"); error is the caller's
    exception type; describe says in a few words why an import failed.
    """
    module_name, _, attr = spec.partition(":")
    if not module_name or not attr:
        raise error(f"{kind} {spec}: expected package.module:factory")
    try:
        module = importlib.import_module(module_name)
    except USER_CODE_FAILURES as exc:
        raise error(f"{kind} {spec}: cannot import {module_name} ({describe(exc)})") from None
    factory = getattr(module, attr, None)
    if factory is None or not callable(factory):
        raise error(f"{kind} {spec}: {module_name} has no callable {attr}")
    return factory
