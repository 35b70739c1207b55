"""The user-facing errors: the command line prints one line ``error: ...`` and exits with status 2.

Only these (and an ``OSError`` on a file the user named or in the output folder) are bad input; any other
exception is a bug, reported with its traceback and exit status 1 (``mission.cli.main.main``). Planners raise
their own input errors (:mod:`planner.errors`), which the command line turns into these naming the file or
option.
"""

from __future__ import annotations

from pathlib import Path


class MissionError(Exception):
    """A user-facing error: printed as one line, exit status 2, nothing written."""

    def __reduce__(self):  # pickled as it is, whatever a subclass's constructor takes (raised in a worker process)
        return _rebuilt, (type(self), self.args, self.__dict__)


def _rebuilt(cls: type, args: tuple, state: dict) -> MissionError:
    """A :class:`MissionError` (any subclass) from its ``args`` and attributes, without its constructor."""
    error = Exception.__new__(cls)
    Exception.__init__(error, *args)
    error.__dict__.update(state)
    return error


class ScenarioError(MissionError):
    """Bad input in a scenario (or other input) file; ``str()`` is ``"file: field: message"``."""

    def __init__(self, path: str, field: str, message: str):
        self.path, self.field, self.message = path, field, message
        super().__init__(f"{path}: {field}: {message}" if field else f"{path}: {message}")


class PlanFileError(ScenarioError):
    """A saved ``plan.json`` that cannot be read or does not fit its scenario; ``"file: field: message"``."""


class OptionError(MissionError):
    """A command-line option that is wrong or would do nothing; ``str()`` is ``"--option: message"``."""

    def __init__(self, option: str, message: str):
        self.option, self.message = option, message
        super().__init__(f"{option}: {message}")


def param_option(exc, prefix: str = "--param ") -> OptionError:
    """A planner's :class:`planner.errors.ParamError` ``exc`` as the option error naming its parameter after
    ``prefix`` (``--param patience: ...``, ``--param best.patience: ...``)."""
    return OptionError(f"{prefix}{exc.name}", exc.message)


class PlannerLimitError(ScenarioError):
    """A scenario beyond what the chosen planner solves (``exact``'s region limit), naming the file."""


class OutputError(MissionError):
    """An output file or folder that cannot (or may not) be written; ``str()`` is ``"path: cause"``."""

    def __init__(self, path: str | Path, cause: str):
        self.path, self.cause = Path(path), cause
        super().__init__(f"{path}: {cause}")


class NoViewerError(MissionError):
    """The Rerun viewer cannot open here (no display, or it did not start); the message says how to watch."""
