"""The names the command line offers as choices, in a module that imports nothing heavy (``--help`` reads it)."""

from planner.problem import OBJECTIVES

__all__ = ["COST_MODELS", "FIRMWARE", "OBJECTIVES"]

#: the cost models a plan can be made on (``mission.pipeline``): the flown times, or the paper's Eq. 1-2
COST_MODELS = ("flight", "paper")
#: ``MAV_AUTOPILOT`` values QGroundControl keys a plan on
FIRMWARE = {"px4": 12, "ardupilot": 3}
