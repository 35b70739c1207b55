"""Fixtures the executor's tests share."""

import pytest
from fake_copter import plan_small


@pytest.fixture(scope="module")
def planned_in_sorties():
    """The tiny scenario on batteries of 150 s (10 s reserve, 30 s swaps), planned by APPA: some UAV flies its
    regions in several sorties. (scenario, plan document, missions)."""
    planned = plan_small(endurance=150.0, reserve=10.0, swap_time=30.0)
    assert any(len(m.sorties) > 1 for m in planned[2])
    return planned


@pytest.fixture
def plan_limits(monkeypatch):
    """The ``time_limit`` of every :func:`mission.pipeline.plan_mission` call (which still plans), in order, with
    ``large(fields, limit_s)`` lowering the large-survey default (``LARGE_SURVEY_FIELDS``, ``LARGE_SURVEY_LIMIT_S``)
    so a tiny scenario counts as large: ``(limits, large)``."""
    import mission.pipeline

    limits, plan_mission = [], mission.pipeline.plan_mission

    def spy(*args, **kwargs):
        limits.append(kwargs.get("time_limit"))
        return plan_mission(*args, **kwargs)

    def large(fields: int, limit_s: float) -> None:
        monkeypatch.setattr(mission.pipeline, "LARGE_SURVEY_FIELDS", fields)
        monkeypatch.setattr(mission.pipeline, "LARGE_SURVEY_LIMIT_S", limit_s)

    monkeypatch.setattr(mission.pipeline, "plan_mission", spy)
    return limits, large
