"""Generated scenarios: a random instance (``planner.instances``) as a scenario document, with square regions
(the paper's Sect. 5.1) or with field outlines of the kinds of :mod:`mission.inputs.shapes`."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from shapely import affinity
from shapely.geometry import Point, Polygon

from mission.inputs.scenario_file import Outline, document_yaml
from mission.inputs.shapes import KINDS, field
from mission.model.choices import FIELD_AREA_RANGE, FIELD_GAP
from mission.model.geodesy import Origin
from mission.model.limits import MAX_INPUT_BYTES, MAX_REGIONS, MAX_UAVS, MIN_SPEED
from mission.model.scenario import Scenario
from mission.model.terrain import Grid
from planner.instances import Instance, InstanceSpec, random_instance

#: the fewest bytes one drag entry (``U1: 0.9, ``) takes in a written scenario
DRAG_ENTRY_BYTES = 9
#: the smallest field area allowed, m^2 (the default range and gap are in :mod:`mission.model.choices`)
MIN_FIELD_AREA = 1e3
#: without a field size, the square around the base is this many times the fields' expected total area ...
FIELD_SPACE_FACTOR = 8.0
#: ... and at least this wide, m
MIN_FIELD_SIZE = 2000.0
#: random positions tried for each field before giving up
PLACEMENT_TRIES = 500
#: generated outlines are rounded to this many decimals of a metre
DECIMALS = 2
#: a YAML line width no outline reaches
ONE_LINE = 1 << 30
#: ``generate --terrain``: the typical height of a hill of the synthetic DEM, m, and its sample spacing, m
TERRAIN_RELIEF = 80.0
TERRAIN_SPACING = 10.0


class GenerateError(ValueError):
    """The generator's options cannot give a scenario (a count out of range, no room for the fields); the
    message starts with the option to change."""


def check_counts(regions: int, uavs: int) -> None:
    """Raise :class:`GenerateError` naming the option when a count is out of ``1..MAX_REGIONS`` / ``1..MAX_UAVS``
    (:mod:`mission.model.limits`) or the scenario would be larger than the input limit of the scenario reader."""
    for option, value, most in (("--regions", regions, MAX_REGIONS), ("--uavs", uavs, MAX_UAVS)):
        if not 1 <= value <= most:
            raise GenerateError(f"{option}: must be at least 1 and at most {most}, got {value}")
    least = regions * uavs * DRAG_ENTRY_BYTES
    if least > MAX_INPUT_BYTES:
        raise GenerateError(f"--regions: {regions} regions x {uavs} UAVs: the scenario would be over "
                         f"{least / 1e6:.0f} MB, larger than the {MAX_INPUT_BYTES / 1e6:g} MB a scenario file may be")


def _uav_entries(instance: Instance) -> tuple[list[str], list[dict]]:
    uav_ids = [f"U{i + 1}" for i in range(len(instance.max_speed))]
    return uav_ids, [{"id": uid, "max_speed": round(float(v), 3), "altitude": round(float(h), 1),
                      "scan_width": round(float(w), 3)}
                     for uid, v, h, w in zip(uav_ids, instance.max_speed, instance.altitude, instance.scan_width)]


def _drag(uav_ids: Sequence[str], column: np.ndarray, max_speeds: Sequence[float]) -> dict[str, float]:
    """The drag factors of one region, 4 decimals, each at least what gives the slowest scan speed a scenario
    may have (:data:`~mission.model.limits.MIN_SPEED` at the written ``max_speed``)."""
    out = {}
    for uid, d, vmax in zip(uav_ids, column, max_speeds):
        if d > 0:
            floor = math.ceil(MIN_SPEED / vmax * 1e4) / 1e4
            out[uid] = max(round(float(d), 4), floor if floor * vmax >= MIN_SPEED else floor + 1e-4)
    return out


def scenario_document(instance: Instance, name: str) -> dict:
    """A scenario mapping (the YAML schema) of centre-and-area regions with drag factors."""
    uav_ids, uavs = _uav_entries(instance)
    speeds = [u["max_speed"] for u in uavs]
    return {
        "name": name,
        "base": [round(float(v), 3) for v in instance.base],
        "uavs": uavs,
        "regions": [{"id": f"R{j + 1}", "center": [round(float(x), 3), round(float(y), 3)],
                     "area": round(float(a), 3), "drag": _drag(uav_ids, instance.drag[:, j], speeds)}
                    for j, ((x, y), a) in enumerate(zip(instance.centres, instance.areas))],
    }


def with_origin(document: dict, origin: tuple[float, float, float] | None) -> dict:
    """``document`` with ``origin: {lat, lon, alt}`` (degrees, m) after its name, so its plans export autopilot
    files; unchanged for None."""
    if origin is None:
        return document
    lat, lon, alt = origin
    name, rest = {"name": document["name"]}, {k: v for k, v in document.items() if k != "name"}
    return {**name, "origin": {"lat": lat, "lon": lon, "alt": alt}, **rest}


def with_terrain(document: dict, dem: str | None) -> dict:
    """``document`` with ``terrain: {dem: <dem>, follow: true}`` after its origin (the DEM's file name, beside the
    scenario); unchanged for None."""
    if dem is None:
        return document
    head = {k: v for k, v in document.items() if k in ("name", "origin")}
    rest = {k: v for k, v in document.items() if k not in head}
    return {**head, "terrain": {"dem": dem, "follow": True}, **rest}


def scenario_yaml(instance: Instance, name: str, origin: tuple[float, float, float] | None = None, *,
                  terrain: str | None = None) -> str:
    """The YAML text of ``scenario_document(instance, name)``, with ``origin`` (lat, lon degrees, alt m) and a
    ``terrain:`` of the DEM file ``terrain`` if given."""
    return document_yaml(with_terrain(with_origin(scenario_document(instance, name), origin), terrain))


def field_scenario_yaml(spec: InstanceSpec, fields: FieldSpec, rng: np.random.Generator, name: str,
                        origin: tuple[float, float, float] | None = None, *, terrain: str | None = None) -> str:
    """The YAML text of :func:`field_scenario_document` (with ``origin`` and a ``terrain:`` of the DEM file
    ``terrain`` if given), each outline on one line."""
    document = with_terrain(with_origin(field_scenario_document(spec, fields, rng, name), origin), terrain)
    return document_yaml(document, width=ONE_LINE)


def scenario_extent(scenario: Scenario) -> tuple[float, float, float, float]:
    """``(xmin, ymin, xmax, ymax)`` local m of every region and the base: what a generated DEM must cover."""
    boxes = np.array([r.polygon.bounds for r in scenario.regions] + [(*scenario.base, *scenario.base)], float)
    return (float(boxes[:, 0].min()), float(boxes[:, 1].min()), float(boxes[:, 2].max()), float(boxes[:, 3].max()))


def terrain_grid(scenario: Scenario, origin: tuple[float, float, float], seed: int) -> Grid:
    """The synthetic hilly DEM (:func:`mission.inputs.dem.synthetic_dem`, EPSG:4326, at about
    :data:`TERRAIN_SPACING` m with :data:`TERRAIN_RELIEF` m hills) of ``generate --terrain`` over the scenario's
    regions and base, the ground at (0, 0) at the origin's ``alt`` m."""
    from mission.inputs.dem import synthetic_dem

    return synthetic_dem(Origin(*origin), scenario_extent(scenario), seed=seed, relief=TERRAIN_RELIEF,
                         spacing=TERRAIN_SPACING)


@dataclass(frozen=True)
class FieldSpec:
    """How to draw the fields of ``generate --shapes``.

    ``kinds`` are names of :data:`mission.inputs.shapes.KINDS`; ``area_range`` m^2; ``gap`` the clearance in m
    between fields and from the base; ``field_size`` the side in m of the square around the base the fields
    are placed in (None: :data:`FIELD_SPACE_FACTOR` times their expected total area, at least
    :data:`MIN_FIELD_SIZE`).
    """

    kinds: tuple[str, ...] = KINDS
    area_range: tuple[float, float] = FIELD_AREA_RANGE
    gap: float = FIELD_GAP
    field_size: float | None = None

    def __post_init__(self):
        if not self.kinds:
            raise ValueError("--shapes: give at least one kind")
        for kind in self.kinds:
            if kind not in KINDS:
                raise ValueError(f"--shapes: unknown kind {kind!r} (expected one of: {', '.join(KINDS)})")
        low, high = self.area_range
        if not (math.isfinite(low) and math.isfinite(high) and MIN_FIELD_AREA <= low <= high):
            raise ValueError(f"--area-range: must satisfy {MIN_FIELD_AREA / 1e4:g} ha <= LO <= HI, finite, got "
                             f"{low / 1e4:g} {high / 1e4:g}")
        if not (math.isfinite(self.gap) and self.gap >= 0):
            raise ValueError(f"--gap: must be a finite number >= 0, got {self.gap:g}")
        if self.field_size is not None and not (math.isfinite(self.field_size) and self.field_size > 0):
            raise ValueError(f"--field-size: must be a finite number > 0, got {self.field_size:g}")

    def size_for(self, regions: int) -> float:
        """The side of the placement square for ``regions`` fields, m."""
        if self.field_size is not None:
            return self.field_size
        mean_area = sum(self.area_range) / 2
        return max(MIN_FIELD_SIZE, math.sqrt(FIELD_SPACE_FACTOR * regions * mean_area))


def field_scenario_document(spec: InstanceSpec, fields: FieldSpec, rng: np.random.Generator, name: str) -> dict:
    """A scenario mapping of ``spec.regions`` field outlines (``polygon:``, ``holes:``) around the base at (0, 0).

    The fleet and the drag factors come from :func:`planner.instances.random_instance` (``spec``; its
    ``field_size`` and ``area_ratio`` are not used); every kind of ``fields.kinds`` appears when there are at
    least as many regions as kinds. Each field is placed at the instance's centre, else at uniform random
    positions in the square, until it is ``fields.gap`` clear of the base and of every field placed before.
    Raises ValueError when a field finds no room.
    """
    check_counts(spec.regions, spec.uavs)
    size = fields.size_for(spec.regions)
    instance = random_instance(InstanceSpec(
        regions=spec.regions, uavs=spec.uavs, drag=spec.drag, field_size=size, speed_range=spec.speed_range,
        width_range=spec.width_range, altitude_range=spec.altitude_range, unscannable=spec.unscannable), rng)
    order = rng.permutation(len(fields.kinds))
    kinds = [fields.kinds[order[j % len(order)]] for j in range(spec.regions)]
    kinds = [kinds[k] for k in rng.permutation(spec.regions)]
    uav_ids, uavs = _uav_entries(instance)
    speeds = [u["max_speed"] for u in uavs]
    placed: list[Polygon] = []
    boxes = np.empty((0, 4))
    regions = []
    for j, kind in enumerate(kinds):
        outline = _place(field(kind, rng, fields.area_range), instance.centres[j], placed, boxes, fields.gap, size,
                         rng)
        if outline is None:
            raise GenerateError(f"--field-size: no room for field {j + 1} of {spec.regions} in a {size:g} m square "
                             f"with {fields.gap:g} m gaps (give a larger --field-size or a smaller --gap)")
        placed.append(outline)
        boxes = np.vstack([boxes, outline.bounds])
        entry = {"id": f"{kind}-{j + 1}", "polygon": _ring(outline.exterior)}
        if outline.interiors:
            entry["holes"] = [_ring(ring) for ring in outline.interiors]
        entry["drag"] = _drag(uav_ids, instance.drag[:, j], speeds)
        regions.append(entry)
    return {"name": name, "base": [0.0, 0.0], "uavs": uavs, "regions": regions}


def _place(shape: Polygon, first: np.ndarray, placed: list[Polygon], boxes: np.ndarray, gap: float, size: float,
           rng: np.random.Generator) -> Polygon | None:
    """``shape`` moved (centroid) to ``first``, else to random points of the square, clear of the base and of
    ``placed`` (bounding boxes ``boxes [k, 4]``) by ``gap``, its coordinates rounded; None when no position is
    clear."""
    base = Point(0.0, 0.0)
    centroid = shape.centroid
    own = np.asarray(shape.bounds) - np.array([centroid.x, centroid.y] * 2)
    target = first
    for _ in range(PLACEMENT_TRIES):
        low, high = target + own[:2] - gap, target + own[2:] + gap
        near = np.flatnonzero((boxes[:, 0] <= high[0]) & (boxes[:, 2] >= low[0]) & (boxes[:, 1] <= high[1])
                              & (boxes[:, 3] >= low[1]))
        if near.size == 0 or not any(placed[k].dwithin(_moved(shape, centroid, target), gap) for k in near):
            moved = shapely.set_precision(_moved(shape, centroid, target), 10.0 ** -DECIMALS)
            if (isinstance(moved, Polygon) and moved.is_valid and not moved.dwithin(base, gap)
                    and not any(placed[k].dwithin(moved, gap) for k in near)):
                return moved
        target = rng.uniform(-size / 2, size / 2, 2)
    return None


def _moved(shape: Polygon, centroid: Point, target: np.ndarray) -> Polygon:
    return affinity.translate(shape, target[0] - centroid.x, target[1] - centroid.y)


def _ring(ring) -> list[list[float]]:
    """A ring's vertices ``[[x, y], ...]`` without the closing one, m."""
    return Outline([round(float(x), DECIMALS), round(float(y), DECIMALS)] for x, y in ring.coords[:-1])
