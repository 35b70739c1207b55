"""The wind in the pictures and the recording: an arrow the way the air moves, labelled with its speed and the
direction it blows from (``8 m/s from 250°``), in a corner of the overview map (:func:`draw_wind_arrow`) and as a
static ``rr.Arrows3D`` at the base, scaled by the speed (:func:`log_wind`). Without a wind nothing is drawn."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from mission.model.wind import Wind, WindLayer

#: the recording's entity of the wind arrows
WIND_ENTITY = "world/wind"
#: the recording's arrow is this many metres long per m/s of wind
METRES_PER_MS = 20.0
#: the map's arrow, points long (the same for every speed: its label gives the speed)
ARROW_PT = 36.0
WIND_COLOR = "#1565C0"
WIND_RGBA = np.array([21, 101, 192, 255], dtype=np.uint8)


def wind_label(layer: WindLayer) -> str:
    """``8 m/s from 250°`` (``calm`` for no wind)."""
    if layer.speed == 0:
        return "calm"
    return f"{layer.speed:.3g} m/s from {layer.from_deg:.0f}°"


def flown_layers(wind: Wind, uavs: Sequence) -> list[tuple[WindLayer, float]]:
    """The layers the fleet flies in, lowest first, each with the lowest altitude a UAV flies it at, m (the
    lowest layer at 0 m without UAVs); a steady wind is its one layer."""
    found: dict[int, float] = {}
    for uav in uavs:
        k = wind.layers.index(wind.layer(uav.altitude))
        found[k] = min(found.get(k, math.inf), float(uav.altitude))
    if not found:
        found = {0: 0.0}
    return [(wind.layers[k], found[k]) for k in sorted(found)]


def layer_label(layer: WindLayer, wind: Wind) -> str:
    """:func:`wind_label`, with the layer's band (``up to 60 m``, ``above 60 m``) when the wind has several."""
    label = wind_label(layer)
    if len(wind.layers) == 1:
        return label
    k = wind.layers.index(layer)
    below = wind.layers[k - 1].up_to if k else 0.0
    return f"{label} ({'above ' + format(below, 'g') if math.isinf(layer.up_to) else f'up to {layer.up_to:g}'} m)"


def arrow_direction(layer: WindLayer) -> tuple[float, float]:
    """The unit vector (east, north) the air of ``layer`` moves along (towards ``from + 180°``)."""
    east, north = layer.vector
    speed = math.hypot(east, north)
    return (east / speed, north / speed) if speed > 0 else (0.0, 0.0)


#: where the wind's box may go on the map, in order of preference (the north arrow is upper right, the scale bar
#: lower left), and the share of the map's width and height a box of one row about takes
WIND_PLACES = {"upper left": (0.0, 1.0), "lower right": (1.0, 0.0), "upper center": (0.5, 1.0),
               "lower center": (0.5, 0.0), "center left": (0.0, 0.5), "center right": (1.0, 0.5)}
_BOX_W, _BOX_H, _ROW_H = 0.36, 0.06, 0.07


def wind_place(ax, rows: int, avoid: Sequence = ()) -> str:
    """The place of :data:`WIND_PLACES` where a wind box of ``rows`` layers covers the least of the polygons
    ``avoid`` (local m; the fields) on ``ax``'s current limits, the first in order among equals."""
    import shapely

    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    w, h = _BOX_W * (x1 - x0), (_BOX_H + _ROW_H * rows) * (y1 - y0)
    shapes = shapely.union_all(list(avoid)) if len(avoid) else None

    def covered(anchor) -> float:
        ax_, ay_ = x0 + anchor[0] * (x1 - x0), y0 + anchor[1] * (y1 - y0)
        left, bottom = min(max(ax_ - anchor[0] * w, x0), x1 - w), min(max(ay_ - anchor[1] * h, y0), y1 - h)
        return 0.0 if shapes is None else float(shapes.intersection(shapely.box(left, bottom, left + w,
                                                                                 bottom + h)).area)

    areas = {place: covered(anchor) for place, anchor in WIND_PLACES.items()}
    return min(WIND_PLACES, key=lambda place: (round(areas[place], 3), list(WIND_PLACES).index(place)))


def draw_wind_arrow(ax, wind: Wind | None, uavs: Sequence = (), avoid: Sequence = ()) -> list:
    """Draw the wind on ``ax`` (a map, east right and north up) where it covers the least of ``avoid`` (the
    fields' polygons; :func:`wind_place`): per layer the fleet flies in an arrow the way the air moves and its
    label; returns the artists (none without a wind)."""
    if wind is None:
        return []
    from matplotlib.offsetbox import AnchoredOffsetbox, DrawingArea, HPacker, TextArea, VPacker
    from matplotlib.patches import FancyArrowPatch

    rows = []
    for layer, _ in flown_layers(wind, uavs):
        area = DrawingArea(ARROW_PT, ARROW_PT)
        ux, uy = arrow_direction(layer)
        if ux or uy:
            half = 0.42 * ARROW_PT
            c = ARROW_PT / 2
            arrow = FancyArrowPatch((c - ux * half, c - uy * half), (c + ux * half, c + uy * half),
                                    arrowstyle="-|>", mutation_scale=14, color=WIND_COLOR, linewidth=2.0,
                                    shrinkA=0, shrinkB=0, gid="wind-arrow")
            area.add_artist(arrow)
        rows.append(HPacker(children=[area, TextArea(layer_label(layer, wind), textprops={"color": WIND_COLOR,
                                                                                           "gid": "wind-label"})],
                            align="center", pad=0, sep=4))
    box = AnchoredOffsetbox(loc=wind_place(ax, len(rows), avoid), child=VPacker(children=[TextArea("wind"), *rows],
                                                                               align="left",
                                                             pad=0, sep=2),
                            pad=0.4, borderpad=0.6, frameon=True)
    box.set_gid("wind")
    ax.add_artist(box)
    return [box]


def log_wind(rec, scenario) -> None:
    """The wind in the recording: at the base, per layer the fleet flies in, an arrow at the altitude it flies
    it at, the way the air moves, :data:`METRES_PER_MS` m long per m/s, labelled ``wind 8 m/s from 250°``;
    nothing without a wind (or in calm air)."""
    import rerun as rr

    wind = getattr(scenario, "wind", None)
    if wind is None:
        return
    layers = [(layer, z) for layer, z in flown_layers(wind, scenario.uavs) if layer.speed > 0]
    if not layers:
        return
    bx, by = scenario.base
    origins = [[bx, by, z] for _, z in layers]
    vectors = [[*(np.asarray(layer.vector, float) * METRES_PER_MS), 0.0] for layer, _ in layers]
    rec.log(WIND_ENTITY, rr.Arrows3D(origins=origins, vectors=vectors, colors=WIND_RGBA,
                                     labels=[f"wind {layer_label(layer, wind)}" for layer, _ in layers],
                                     radii=rr.Radius.ui_points(3.0), show_labels=True), static=True)
