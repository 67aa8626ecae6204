"""Errors the command line reports as one clear line and a non-zero exit."""

from controllers.errors import InvalidInput


class UserError(InvalidInput):
    """Bad input from the user: a flag, a file, a value. The message is the whole report."""


class LogFormatError(UserError):
    """A 2016 session log that cannot be read."""
