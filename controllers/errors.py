"""Typed errors shared by the controllers, so callers can catch them precisely."""


class InvalidInput(ValueError):
    """An argument or state is outside what the model accepts (names the field)."""


class SolverError(RuntimeError):
    """An optimiser did not return a usable plan."""


class SolverFailed(SolverError):
    """The solver finished without an optimal (or accepted) solution."""


class SolverTimeout(SolverError):
    """The solver hit its time limit before it had a solution to return."""
