"""The default layout of a recording: the 3D scene large, plots, states and the summary beside it."""

from __future__ import annotations

from collections.abc import Sequence

import rerun.blueprint as rrb

from viz.scene import SUMMARY, WORLD, uav_entity
from viz.timeline import EVENTS, HEIGHT_ABOVE_GROUND, PLOTS, STATES, TIMELINE

PLAYBACK_S = 120.0
# Everything up to the time cursor: the per-sample segments of trail and swath accumulate.
SO_FAR = rrb.VisibleTimeRanges(timeline=TIMELINE, start=rrb.TimeRangeBoundary.infinite(),
                               end=rrb.TimeRangeBoundary.cursor_relative())
# The whole mission, whatever the cursor: plots and state lanes show the survey from take-off to landing.
WHOLE = rrb.VisibleTimeRange(TIMELINE, start=rrb.TimeRangeBoundary.infinite(), end=rrb.TimeRangeBoundary.infinite())
def default_blueprint(uav_ids: Sequence[str], duration_s: float = 0.0, *, terrain: bool = False) -> rrb.Blueprint:
    """3D view and the plots (speed, area covered, one state lane per UAV) side by side; the summary and the
    events log in tabs across the whole width below, so the summary's table has room for every column.

    Laid out for 1280 x 800 and up. The time panel opens on ``sim_time``, looping over the whole mission
    (``duration_s`` seconds, which is selected) at a speed that plays it in about two minutes once the
    viewer's play button is pressed; plots and state lanes show the whole mission. Only the SDK's public
    blueprint API is used, so the recording verifies (``rerun rrd verify``) with the Rerun it is written by.
    With ``terrain`` a third plot shows each UAV's height above the ground.
    """
    scene = rrb.Spatial3DView(origin=WORLD, name="mission (local ENU m)",
                              overrides={f"{uav_entity(uid)}/{part}": SO_FAR
                                         for uid in uav_ids for part in ("trail", "swath")})
    # the x axis spans the mission (the default follows the cursor with about a minute around it)
    mission = rrb.TimeAxis(view_range=rrb.TimeRange(start=rrb.TimeRangeBoundary.absolute(seconds=0.0),
                                                    end=rrb.TimeRangeBoundary.absolute(seconds=max(duration_s, 1.0))))
    series = [rrb.TimeSeriesView(origin=f"{PLOTS}/speed", name="speed (m/s)", time_ranges=WHOLE, axis_x=mission),
              rrb.TimeSeriesView(origin=f"{PLOTS}/coverage", name="area covered (% of survey)", time_ranges=WHOLE,
                                 axis_x=mission)]
    if terrain:
        series.append(rrb.TimeSeriesView(origin=HEIGHT_ABOVE_GROUND, name="height above ground (m)",
                                         time_ranges=WHOLE, axis_x=mission))
    plots = rrb.Vertical(
        *series,
        rrb.StateTimelineView(origin=STATES, name="state", time_ranges=WHOLE, time_view=mission),
        # a state lane with its header is about 40 px: a row for every UAV next to two plots
        row_shares=[*([1.5] * len(series)), max(1.2, 0.9 * len(uav_ids))],
    )
    tabs = rrb.Tabs(rrb.TextDocumentView(origin=SUMMARY, name="plan summary"),
                    rrb.TextLogView(origin=EVENTS, name="events"))
    time_panel = rrb.TimePanel(state="expanded", timeline=TIMELINE, loop_mode="all",
                               time_selection=rrb.components.AbsoluteTimeRange(0, round(duration_s * 1e9)),
                               playback_speed=max(1.0, round(duration_s / PLAYBACK_S)))
    return rrb.Blueprint(rrb.Vertical(rrb.Horizontal(scene, plots, column_shares=[3, 2]), tabs, row_shares=[5, 2]),
                         rrb.BlueprintPanel(state="collapsed"), rrb.SelectionPanel(state="collapsed"), time_panel)
