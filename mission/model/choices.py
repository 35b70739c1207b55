"""The names the command line offers as choices, in a module that imports nothing heavy (``--help`` reads it)."""

from planner.problem import OBJECTIVES

__all__ = ["COST_MODELS", "FIELD_AREA_RANGE", "FIELD_GAP", "FIELD_KINDS", "FIRMWARE", "LARGE_SURVEY_FIELDS",
           "LARGE_SURVEY_LIMIT_S", "OBJECTIVES"]

#: the cost models a plan can be made on (``mission.pipeline``): the flown times, or the paper's Eq. 1-2
COST_MODELS = ("flight", "paper")
#: ``MAV_AUTOPILOT`` values QGroundControl keys a plan on
FIRMWARE = {"px4": 12, "ardupilot": 3}
#: the field outlines ``generate --shapes`` draws (:mod:`mission.inputs.shapes`)
FIELD_KINDS = ("quad", "L", "U", "hole", "terrace", "comb")
#: default field area range of ``generate --shapes``, m^2 (2-40 ha)
FIELD_AREA_RANGE = (2e4, 4e5)
#: default clearance between two fields and between a field and the base, m
FIELD_GAP = 100.0
#: ``plan`` gives ``best`` a survey of at least this many fields under :data:`LARGE_SURVEY_LIMIT_S` when no time
#: limit is given: the search without a clock takes minutes there (3.7 min at 1000 fields x 50 UAVs, 1.4 at 500 x 10)
LARGE_SURVEY_FIELDS = 500
#: that default time limit, wall s (1000 x 50 planned end to end in about 46 s on two cores)
LARGE_SURVEY_LIMIT_S = 40.0
