"""The time-varying part of a recording, on the ``sim_time`` timeline (s since the take-off command).

Per UAV: its position (a labelled point whose label is its state), its trail, the ground its camera swath has
covered, its state lane, its speed and the survey area covered so far; and a log of the flights' milestones.
Everything is logged in bulk with ``send_columns``; tracks are resampled to a few hertz first, so a
three-hour, four-UAV mission stays near 6 MB.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import rerun as rr

from mission.model.scenario import Scenario
from sim import COVERAGE_MIN
from viz import terrain as draped
from viz.scene import BASE, entity, uav_entity

TIMELINE = "sim_time"
PLOTS = "plots"
STATES = "states"
EVENTS = "events"
#: over a terrain: the height above the ground of every UAV, m, one series per UAV
HEIGHT_ABOVE_GROUND = f"{PLOTS}/height_above_ground"
GROUND = BASE
DEFAULT_RATE_HZ = 2.0
MAX_SAMPLES = 20_000
SWATH_LIFT_M = 0.25
TRAIL_STRIDE = 2
STATE_COLORS = {"takeoff": 0x9E9E9EFF, "transit": 0x42A5F5FF, "scanning": 0x66BB6AFF, "turning": 0xFFCA28FF,
                "returning": 0xAB47BCFF, "landing": 0x8D6E63FF, "landed": 0x424242FF}
#: states in which a UAV is at (or just over) the base: its own label is hidden and the base's label names it,
#: so the labels of a fleet on the ground do not pile up at one point
GROUND_STATES = frozenset({"takeoff", "landing", "landed"})
#: the plot backgrounds of the viewer's light and dark themes, sRGB 0-255 (read off screenshots of the 0.46 web viewer)
THEME_BACKGROUNDS = {"light": (255, 255, 255), "dark": (13, 13, 13)}
#: least WCAG contrast ratio of a plotted series against both backgrounds (WCAG 2.1 non-text contrast: 3)
MIN_CONTRAST = 3.0
#: the fleet's covered-area curve: a neutral grey readable on both themes
FLEET_COLOR = (120, 120, 120)


@dataclass(frozen=True)
class Samples:
    """A track resampled on a regular grid: ``t`` s, ``xyz`` [k, 3] m, ``speed`` m/s, ``covered`` m^2 and
    ``scanning`` (bool, the state of the latest track sample at each grid time)."""

    t: np.ndarray
    xyz: np.ndarray
    speed: np.ndarray
    covered: np.ndarray
    scanning: np.ndarray


def relative_luminance(rgb) -> float:
    """WCAG 2.1 relative luminance of an sRGB colour (0-255 channels), 0 (black) to 1 (white)."""
    c = np.asarray(rgb[:3], dtype=float) / 255
    linear = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    return float(linear @ [0.2126, 0.7152, 0.0722])


def contrast_ratio(a, b) -> float:
    """WCAG 2.1 contrast ratio of two sRGB colours, 1 to 21."""
    la, lb = sorted((relative_luminance(a), relative_luminance(b)), reverse=True)
    return (la + 0.05) / (lb + 0.05)


def series_color(rgb, backgrounds=None, minimum: float = MIN_CONTRAST) -> np.ndarray:
    """``rgb`` (uint8 [3]) with its hue kept and darkened, or lightened, just enough to contrast by
    ``minimum`` with every colour of ``backgrounds`` (default: :data:`THEME_BACKGROUNDS`); unchanged if it already
    does."""
    backgrounds = tuple(THEME_BACKGROUNDS.values()) if backgrounds is None else tuple(backgrounds)
    rgb = np.asarray(rgb[:3], dtype=float)
    if all(contrast_ratio(rgb, bg) >= minimum for bg in backgrounds):
        return rgb.astype(np.uint8)
    lightest = max(backgrounds, key=relative_luminance)
    darkest = min(backgrounds, key=relative_luminance)
    # too close to the light background: darken toward black, else lighten toward white; the contrast with
    # the background it is too close to grows with the share mixed in, so bisect the least share that fits
    dark = contrast_ratio(rgb, lightest) < minimum
    toward, against = (np.zeros(3), lightest) if dark else (np.full(3, 255.0), darkest)
    lo, hi = 0.0, 1.0
    for _ in range(30):
        mid = (lo + hi) / 2
        lo, hi = (lo, mid) if contrast_ratio(np.round(rgb + mid * (toward - rgb)), against) >= minimum else (mid, hi)
    color = np.round(rgb + hi * (toward - rgb))
    if not all(contrast_ratio(color, bg) >= minimum for bg in backgrounds):
        raise ValueError(f"no colour of the hue of {rgb.tolist()} contrasts by {minimum} with every background")
    return color.astype(np.uint8)


def on_ground(label: str) -> bool:
    """Whether a state label (``"landed"``, ``"scanning R3"``, ``"on the ground: battery swap"``) is one of
    :data:`GROUND_STATES` or a wait on the ground between sorties."""
    return label.split(" ", 1)[0] in GROUND_STATES or label.startswith("on the ground")


def state_label(state: str, region: str) -> str:
    """What a UAV is doing, for people: ``"scanning R3"``, ``"transit to R3"``, ``"returning"``."""
    if not region:
        return state
    if state == "transit":
        return f"transit to {region}"
    if state in ("turn", "turning"):
        return f"turning in {region}"
    return f"{state} {region}"


def state_changes(track) -> tuple[np.ndarray, list[str]]:
    """Times (s) at which the track's state label changes, and the new labels; the first sample opens one."""
    state, region = np.asarray(track.state), np.asarray(track.region)
    if len(state) == 0:
        return np.zeros(0), []
    # a label changes only where the state or the region does (two states may share one: turn, turning)
    runs = np.r_[0, np.flatnonzero((state[1:] != state[:-1]) | (region[1:] != region[:-1])) + 1]
    labels = [state_label(str(state[i]), str(region[i])) for i in runs]
    keep = [0] + [k for k in range(1, len(runs)) if labels[k] != labels[k - 1]]
    return np.asarray(track.t, dtype=float)[runs[keep]], [labels[k] for k in keep]


def scanned_area(track, region_area: Mapping[str, float], coverage: Mapping[str, float]) -> np.ndarray:
    """Survey area covered by this UAV by each track sample, m^2 ``[k]``.

    A region's covered area (the simulator's coverage fraction times its area) accrues in proportion to
    the scanning distance flown over it, so the curve ends at exactly what the simulator reports.
    """
    t = np.asarray(track.t, dtype=float)
    xyz = np.c_[track.x, track.y, track.z].astype(float)
    step = np.r_[0.0, np.linalg.norm(np.diff(xyz[:, :2], axis=0), axis=1)]
    scanning = np.asarray(track.state) == "scanning"
    regions = np.asarray(track.region)
    covered = np.zeros(len(t))
    for region in np.unique(regions[scanning]):
        flown = np.where(scanning & (regions == region), step, 0.0)
        total = flown.sum()
        if total > 0 and region in region_area:
            covered += np.cumsum(flown) / total * region_area[region] * coverage.get(region, 1.0)
    return covered


def resample(track, covered: np.ndarray, rate_hz: float = DEFAULT_RATE_HZ,
             max_samples: int = MAX_SAMPLES) -> Samples:
    """The track on a regular grid of ``rate_hz`` (fewer if that would exceed ``max_samples``), ends kept."""
    t = np.asarray(track.t, dtype=float)
    span = float(t[-1] - t[0])
    count = int(min(max_samples, max(2, np.ceil(span * rate_hz) + 1)))
    grid = np.linspace(t[0], t[-1], count) if span > 0 else t[:1]
    xyz = np.column_stack([np.interp(grid, t, np.asarray(v, dtype=float)) for v in (track.x, track.y, track.z)])
    latest = np.clip(np.searchsorted(t, grid, side="right") - 1, 0, len(t) - 1)
    return Samples(t=grid, xyz=xyz, speed=np.interp(grid, t, np.asarray(track.speed, dtype=float)),
                   covered=np.interp(grid, t, covered), scanning=np.asarray(track.state)[latest] == "scanning")


def log_uav(rec: rr.RecordingStream, flight, uav, color: np.ndarray, region_area: Mapping[str, float],
            coverage: Mapping[str, float], rate_hz: float = DEFAULT_RATE_HZ, terrain=None) -> Samples:
    """Log one UAV's flight in 3D (point labelled with its state, trail, camera swath painted on the ground, on
    the ``terrain`` if there is one) and its state lane.

    Returns the resampled track, whose speed and covered area the fleet plots use.
    """
    track = flight.track
    samples = resample(track, scanned_area(track, region_area, coverage), rate_hz)
    time = [rr.TimeColumn(TIMELINE, duration=samples.t)]
    path = uav_entity(flight.uav)

    rec.log(path, rr.Points3D.from_fields(colors=color, radii=rr.Radius.ui_points(6.0)),
            static=True)
    rec.send_columns(path, indexes=time, columns=rr.Points3D.columns(positions=samples.xyz))
    change_t, change_label = state_changes(track)
    if np.isfinite(flight.landed_s):
        change_t = np.r_[change_t, max(float(flight.landed_s), float(track.t[-1]))]
        change_label = [*change_label, "landed"]
    # on the ground the base's label names the UAV (log_ground_labels); in the air its own label says what it does
    rec.send_columns(path, indexes=[rr.TimeColumn(TIMELINE, duration=change_t)],
                     columns=rr.Points3D.columns(labels=[f"{flight.uav}: {s}" for s in change_label],
                                                 show_labels=[not on_ground(s) for s in change_label]))

    # Each row is the segment flown since the previous trail sample; the blueprint shows every row up to the
    # cursor. Every TRAIL_STRIDE-th sample suffices for the trail (it lags the point by under a second).
    keep = np.unique(np.r_[np.arange(0, len(samples.t), TRAIL_STRIDE), len(samples.t) - 1])
    xyz, scanning = samples.xyz[keep], samples.scanning[keep]
    segments = np.stack([np.r_[xyz[:1], xyz[:-1]], xyz], axis=1)
    trail_time = [rr.TimeColumn(TIMELINE, duration=samples.t[keep])]
    rec.log(f"{path}/trail", rr.LineStrips3D.from_fields(colors=color, radii=rr.Radius.ui_points(1.5)),
            static=True)
    rec.send_columns(f"{path}/trail", indexes=trail_time, columns=rr.LineStrips3D.columns(strips=segments))
    # The swath (scan width W_i) of every segment scanned at both ends, painted on the ground.
    swept = scanning & np.r_[False, scanning[:-1]]
    if swept.any():
        ground = segments[swept].copy()
        if terrain is None:
            ground[..., 2] = SWATH_LIFT_M
        else:
            ground[..., 2] = draped.ground_z(terrain, ground[..., 0], ground[..., 1]) + draped.SWATH_LIFT_M
        rec.log(f"{path}/swath", rr.LineStrips3D.from_fields(colors=color, radii=uav.scan_width / 2), static=True)
        rec.send_columns(f"{path}/swath", indexes=[rr.TimeColumn(TIMELINE, duration=samples.t[keep][swept])],
                         columns=rr.LineStrips3D.columns(strips=ground))

    states = f"{STATES}/{entity(flight.uav)}"
    values = sorted(set(change_label))
    rec.log(states, rr.StateConfiguration(values=values, colors=[STATE_COLORS.get(v.split()[0], 0x78909CFF)
                                                                   for v in values]), static=True)
    rec.send_columns(states, indexes=[rr.TimeColumn(TIMELINE, duration=change_t)],
                     columns=rr.StateChange.columns(state=change_label))

    return samples


def flight_events(flight) -> list[tuple[float, str, str]]:
    """A flight's milestones ``(time s, level, text)``: take-off, each region's pass, last scan, landing."""
    events = [(flight.takeoff_s, "INFO", f"{flight.uav} at take-off altitude")]
    for visit in flight.regions:
        events.append((visit.enter_s, "INFO", f"{flight.uav} starts scanning {visit.region}"))
        events.append((visit.leave_s, "INFO", f"{flight.uav} done with {visit.region}"))
    if flight.regions:
        events.append((flight.finish_s, "INFO", f"{flight.uav} finished its last region"))
    events.append((flight.landed_s, "INFO", f"{flight.uav} landed and disarmed"))
    return [e for e in events if np.isfinite(e[0])]


#: the events log's makespan line, by the plan's objective
MAKESPAN_EVENTS = {"scanned": "makespan: the last region is scanned", "landed": "makespan: the last UAV has landed"}


def log_events(rec: rr.RecordingStream, sim_result, objective: str = "scanned") -> None:
    """Every flight's milestones, and the simulated makespan as the plan's ``objective`` counts it (the last
    sweep, or with ``landed`` the last landing), as one text log on ``sim_time``."""
    events = [e for flight in sim_result.flights for e in flight_events(flight)]
    makespan = float(sim_result.makespan_for(objective))
    if np.isfinite(makespan) and sim_result.flights:
        events.append((makespan, "INFO", MAKESPAN_EVENTS[objective]))
    under = [f"{rid} {value:.1%}" for rid, value in sim_result.coverage.items() if value < COVERAGE_MIN]
    if under:
        events.append((0.0, "WARN", "under-covered in simulation: " + ", ".join(under)))
    events.sort(key=lambda e: e[0])
    rec.send_columns(EVENTS, indexes=[rr.TimeColumn(TIMELINE, duration=[e[0] for e in events])],
                     columns=rr.TextLog.columns(level=[e[1] for e in events], text=[e[2] for e in events]))


def ground_labels(flights) -> tuple[np.ndarray, list[str]]:
    """The base's label over time: ``"base"``, then the UAVs on the ground grouped by state, e.g.
    ``"base · landed: M300, VTOL · takeoff: Mavic3M"``; returns the change times (s) and the labels."""
    timelines = []
    for flight in flights:
        t, labels = state_changes(flight.track)
        if np.isfinite(flight.landed_s):
            t, labels = np.r_[t, max(float(flight.landed_s), float(flight.track.t[-1]))], [*labels, "landed"]
        timelines.append((flight.uav, t, labels))
    times = np.unique(np.concatenate([t for _, t, _ in timelines] or [np.zeros(1)]))
    # [times, UAVs]: the label each UAV on the ground has then (an index into ``words``), -1 in the air; the text
    # changes exactly where a row does
    words: dict[str, int] = {}
    codes = np.full((len(times), len(timelines)), -1, dtype=np.int64)
    for column, (_, t, labels) in enumerate(timelines):
        ids = np.array([words.setdefault(label, len(words)) if on_ground(label) else -1 for label in labels] or [-1])
        at = np.searchsorted(t, times, side="right") - 1
        codes[:, column] = np.where(at >= 0, ids[np.maximum(at, 0)], -1)
    keep = np.r_[0, np.flatnonzero(np.any(codes[1:] != codes[:-1], axis=1)) + 1]
    names = list(words)
    texts = []
    for row in codes[keep]:
        grounded: dict[str, list[str]] = {}
        for column in np.flatnonzero(row >= 0):
            grounded.setdefault(names[row[column]], []).append(timelines[column][0])
        texts.append(" · ".join(["base", *(f"{state}: {', '.join(uavs)}" for state, uavs in grounded.items())]))
    return times[keep], texts


def log_ground_labels(rec: rr.RecordingStream, flights) -> None:
    """Label the base, over time, with the UAVs on the ground (taking off, landing, landed), once."""
    t, labels = ground_labels(flights)
    rec.send_columns(GROUND, indexes=[rr.TimeColumn(TIMELINE, duration=t)],
                     columns=rr.Points3D.columns(labels=labels))


def log_timeline(rec: rr.RecordingStream, scenario: Scenario, sim_result, colors: Mapping[str, np.ndarray],
                 rate_hz: float = DEFAULT_RATE_HZ, objective: str = "scanned") -> None:
    """Log every simulated flight, then the speed and covered-area plots of the whole fleet, on ``sim_time``
    (the events' makespan in the sense of the plan's ``objective``).

    The plots share one regular grid over the whole mission at half the track rate (a plot spans the whole
    mission, so a sample a second is plenty), one series per UAV in a single entity
    (``plots/speed``, ``plots/coverage``; coverage adds the fleet total), which keeps the file small. Over a
    terrain, ``plots/height_above_ground`` adds each UAV's height above the ground (m, NaN where the model has
    none), from its track's position at each grid time.
    """
    region_area = {r.id: r.area for r in scenario.regions}
    total_area = sum(region_area.values())
    coverage = dict(sim_result.coverage)
    log_events(rec, sim_result, objective)
    flights = [f for f in sim_result.flights if len(f.track.t)]
    uavs = {u.id: u for u in scenario.uavs}
    terrain = getattr(scenario, "terrain", None)
    flown: Sequence[Samples] = [log_uav(rec, f, uavs[f.uav], colors[f.uav], region_area, coverage, rate_hz,
                                        terrain) for f in flights]
    log_ground_labels(rec, flights)
    if not flown:
        return
    start, end = min(s.t[0] for s in flown), max(s.t[-1] for s in flown)
    plot_hz = rate_hz / TRAIL_STRIDE
    grid = np.linspace(start, end, int(min(MAX_SAMPLES, max(2, np.ceil((end - start) * plot_hz) + 1))))
    time = [rr.TimeColumn(TIMELINE, duration=grid)]
    names = [f.uav for f in flights]
    palette = [series_color(colors[f.uav]) for f in flights]
    # A UAV that has landed (or not yet taken off) is still: speed 0 there, covered area held.
    speed = np.column_stack([np.interp(grid, s.t, s.speed, left=0.0, right=0.0) for s in flown])
    rec.log(f"{PLOTS}/speed", rr.SeriesLines(colors=palette, names=names), static=True)
    rec.send_columns(f"{PLOTS}/speed", indexes=time, columns=rr.Scalars.columns(scalars=speed).partition(
        np.full(len(grid), len(names))))
    covered = np.column_stack([np.interp(grid, s.t, s.covered) for s in flown])
    share = 100 * np.c_[covered, covered.sum(axis=1)] / total_area
    rec.log(f"{PLOTS}/coverage", rr.SeriesLines(colors=[*palette, series_color(FLEET_COLOR)], names=[*names, "fleet"],
                                                widths=[*([1.5] * len(names)), 3.0]), static=True)
    rec.send_columns(f"{PLOTS}/coverage", indexes=time, columns=rr.Scalars.columns(scalars=share).partition(
        np.full(len(grid), len(names) + 1)))
    if terrain is not None:
        height = np.column_stack([draped.above_ground(terrain, f.track, grid) for f in flights])
        rec.log(HEIGHT_ABOVE_GROUND, rr.SeriesLines(colors=palette, names=names), static=True)
        rec.send_columns(HEIGHT_ABOVE_GROUND, indexes=time, columns=rr.Scalars.columns(scalars=height).partition(
            np.full(len(grid), len(names))))
