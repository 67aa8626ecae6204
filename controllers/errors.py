"""Typed errors shared by the controllers, so callers can catch them precisely."""


class InvalidInput(ValueError):
    """An argument or state is outside what the model accepts (names the field)."""


class SolverError(RuntimeError):
    """An optimiser did not return a usable plan."""


class SolverFailed(SolverError):
    """The solver finished without an optimal (or accepted) solution."""


class SolverTimeout(SolverError):
    """The solver hit its limit before proving its best solution optimal.

    ``incumbent`` holds that best solution (a Plan) when there was one, for callers
    that would rather use it than fall back.
    """

    def __init__(self, message: str, incumbent=None):
        super().__init__(message)
        self.incumbent = incumbent
