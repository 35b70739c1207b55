"""What the planners refuse as input: subclasses of ``ValueError`` that callers may report to a user.

Anything else a planner raises is a bug. ``planner/`` stays free of ``mission`` imports; the command line maps
these to its own user-facing errors.
"""

from __future__ import annotations


class PlannerInputError(ValueError):
    """A problem or parameter a planner refuses (not a bug in the planner)."""


class ParamError(PlannerInputError):
    """A planner parameter unknown, out of its range or of the wrong type; ``name`` is the parameter,
    ``message`` why."""

    def __init__(self, name: str, message: str, owner: str | None = None):
        self.name, self.message = name, message
        super().__init__(f"{owner}.{name}: {message}" if owner else f"{name}: {message}")


class PlannerLimit(PlannerInputError):
    """A problem beyond what a planner is built for (``exact``'s region limit); ``planner`` names it."""

    def __init__(self, planner: str, message: str):
        self.planner, self.message = planner, message
        super().__init__(f"planner {planner!r}: {message}")
