"""The ground of a scenario with a terrain in the recordings and the overview: the DEM as a mesh, the fields
draped on it, the heights above ground per UAV and the contours of the picture, read back with rerun's own
reader (``rerun.chunk.RrdReader``); and without a terrain, none of it.

The DEM is built by hand around the terraces' origin: heights bilinear in longitude and latitude, which the
model's bilinear interpolation reproduces exactly, so :func:`dem_height` is an independent oracle of the
ground at any local point.
"""

from __future__ import annotations

import dataclasses
from collections import defaultdict
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pyarrow as pa
import pytest
import shapely
from matplotlib.contour import ContourSet
from rerun.chunk import RrdReader
from rrd import assert_verifies

from mission.formats.flight_file import FlightFile, flight_document
from mission.inputs.scenario_file import load_scenario, parse_scenario
from mission.model.terrain import Grid, Terrain
from mission.pipeline import plan_mission
from viz import terrain as draped
from viz.flight import FLOWN, FlightRecorder
from viz.flight import HEIGHT_ABOVE_GROUND as FLIGHT_HEIGHT
from viz.flight import TIMELINE as FLIGHT_TIME
from viz.pictures import overview_figure
from viz.recording import write_recording
from viz.timeline import HEIGHT_ABOVE_GROUND, TIMELINE

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
#: the DEM's samples: degrees apart, and how far they reach from the origin
DLON, DLAT, REACH_LON, REACH_LAT = 0.0003, 0.0002, 0.021, 0.0124
#: where the DEM has a void: a block of samples around this local point, m
VOID_AT = (-800.0, 600.0)


def dem_height(lon, lat, origin) -> np.ndarray:
    """The hand-made DEM's height, m AMSL, at ``lon, lat`` degrees: bilinear in both, 30-odd m of relief."""
    dlon, dlat = np.asarray(lon) - origin.lon, np.asarray(lat) - origin.lat
    return 500.0 + 2500.0 * dlon + 4000.0 * dlat + 5e5 * dlon * dlat


def local_height(x, y, origin) -> np.ndarray:
    """The oracle's ground, m AMSL, at local ``x, y`` m."""
    lat, lon, _ = origin.to_geodetic(np.asarray(x, float), np.asarray(y, float))
    return dem_height(lon, lat, origin)


def hand_terrain(scenario) -> tuple[Terrain, tuple[float, float, float, float]]:
    """A north-up EPSG:4326 grid around ``scenario``'s origin with a 3 x 3 void near :data:`VOID_AT`, and the
    void samples' lon/lat box ``(lon0, lat0, lon1, lat1)``."""
    origin = scenario.origin
    lon = origin.lon + np.arange(-REACH_LON, REACH_LON + DLON / 2, DLON)
    lat = origin.lat + np.arange(REACH_LAT, -REACH_LAT - DLAT / 2, -DLAT)
    heights = dem_height(*np.meshgrid(lon, lat), origin)
    void_lat, void_lon, _ = origin.to_geodetic(*VOID_AT)
    c, r = int(np.argmin(abs(lon - void_lon))), int(np.argmin(abs(lat - void_lat)))
    heights[r - 1:r + 2, c - 1:c + 2] = np.nan
    grid = Grid(heights, "EPSG:4326", x0=float(lon[0]), y0=float(lat[0]), dx=DLON, dy=-DLAT)
    base_amsl = float(local_height(*scenario.base, origin))
    box = (float(lon[c - 1]), float(lat[r + 1]), float(lon[c + 1]), float(lat[r - 1]))
    return Terrain(grid=grid, origin=origin, base_amsl=base_amsl), box


class Recording:
    """A ``.rrd`` file's record batches by entity path (leading ``/`` dropped) and its layout's view names."""

    def __init__(self, path: Path, timeline: str = TIMELINE):
        self.path, self.timeline = path, timeline
        reader = RrdReader(path)
        self.batches: dict[str, list[pa.RecordBatch]] = defaultdict(list)
        for chunk in reader.stream():
            self.batches[chunk.entity_path.lstrip("/")].append(chunk.to_record_batch())
        self.views = set()
        for store in reader.blueprints():
            for chunk in reader.stream(store=store):
                batch = chunk.to_record_batch()
                if "ViewBlueprint:display_name" in batch.schema.names:
                    self.views |= {name[0] for name in batch.column("ViewBlueprint:display_name").to_pylist()}

    def column(self, entity: str, component: str) -> list:
        return [row for batch in self.batches[entity] if component in batch.schema.names
                for row in batch.column(component).to_pylist()]

    def timed(self, entity: str, component: str) -> tuple[np.ndarray, list]:
        """The rows of a component logged on the timeline: times s and values."""
        times, rows = [], []
        for batch in self.batches[entity]:
            if self.timeline in batch.schema.names and component in batch.schema.names:
                times.append(batch.column(self.timeline).cast(pa.int64()).to_numpy() / 1e9)
                rows += batch.column(component).to_pylist()
        return np.concatenate(times or [[]]), rows

    def data(self, entity: str) -> list[dict]:
        """Every batch of ``entity`` without its row ids, for comparing two recordings."""
        return [{n: b.column(n).to_pylist() for n in b.schema.names if "RowId" not in n}
                for b in self.batches[entity]]


@pytest.fixture(scope="module")
def terraces(tmp_path_factory):
    """The terraces planned and simulated once, recorded over the hand-made DEM and over a flat world."""
    flat = load_scenario(SCENARIOS / "terraces.yaml")
    terrain, void = hand_terrain(flat)
    hilly = dataclasses.replace(flat, terrain=terrain)
    result = plan_mission(flat, planner="sdf")
    folder = tmp_path_factory.mktemp("terrain")
    recordings = {}
    for name, scenario in (("hilly", hilly), ("flat", flat)):
        path = write_recording(folder / f"{name}.rrd", scenario, result.document, result.missions, result.simulation)
        recordings[name] = Recording(path)
    return SimpleNamespace(scenario=flat, hilly_scenario=hilly, terrain=terrain, void=void, result=result, **recordings)


def mesh(rec: Recording) -> tuple[np.ndarray, np.ndarray]:
    (vertices,) = rec.column(draped.TERRAIN, "Mesh3D:vertex_positions")
    (triangles,) = rec.column(draped.TERRAIN, "Mesh3D:triangle_indices")
    return np.array(vertices, float), np.array(triangles, int)


def test_the_ground_mesh_is_the_dem_below_home(terraces):
    """The mesh at world/terrain is static, its vertices at the DEM's heights minus the base's ground
    (sampled vertices checked against the bilinear oracle), vertex-coloured, with valid triangles, on a
    regular grid at the DEM's spacing and within the vertex cap."""
    vertices, triangles = mesh(terraces.hilly)
    origin, base_amsl = terraces.scenario.origin, terraces.terrain.base_amsl
    picks = np.random.default_rng(0).choice(len(vertices), 500, replace=False)
    expected = local_height(vertices[picks, 0], vertices[picks, 1], origin) - base_amsl
    np.testing.assert_allclose(vertices[picks, 2], expected, atol=1e-3)
    assert len(vertices) <= draped.MAX_VERTICES
    assert triangles.min() >= 0 and triangles.max() < len(vertices) and len(triangles) > len(vertices)
    assert len(terraces.hilly.column(draped.TERRAIN, "Mesh3D:vertex_colors")[0]) == len(vertices)
    step = np.diff(np.unique(np.round(vertices[:, 0], 2)))
    assert step.max() == pytest.approx(terraces.terrain.spacing_m, rel=1e-3)
    assert all(TIMELINE not in b.schema.names for b in terraces.hilly.batches[draped.TERRAIN]), "static"


def test_the_ground_mesh_covers_fields_base_and_tracks_and_leaves_voids_out(terraces):
    """The mesh reaches beyond every field, the base and every simulated track by the margin, and has no
    vertex where the DEM's void samples are (nor triangles across them)."""
    vertices, _ = mesh(terraces.hilly)
    x0, y0 = vertices[:, :2].min(axis=0)
    x1, y1 = vertices[:, :2].max(axis=0)
    flights = terraces.result.simulation.flights
    xy = np.concatenate([np.asarray(r.polygon.exterior.coords) for r in terraces.scenario.regions]
                        + [np.c_[f.track.x, f.track.y] for f in flights] + [np.atleast_2d(terraces.scenario.base)])
    assert (xy.min(axis=0) - draped.MARGIN_M >= (x0 - 1, y0 - 1)).all()
    assert (xy.max(axis=0) + draped.MARGIN_M <= (x1 + 1, y1 + 1)).all()
    lat, lon, _ = terraces.scenario.origin.to_geodetic(vertices[:, 0], vertices[:, 1])
    lon0, lat0, lon1, lat1 = terraces.void
    assert not ((lon >= lon0) & (lon <= lon1) & (lat >= lat0) & (lat <= lat1)).any()
    nx, ny = len(np.unique(np.round(vertices[:, 0], 2))), len(np.unique(np.round(vertices[:, 1], 2)))
    assert len(vertices) < nx * ny, "the void's samples are left out"


def test_the_ground_is_resampled_coarser_beyond_the_vertex_cap(terraces):
    """Over bounds that would take more samples than the cap at the DEM's spacing, the grid is coarser and
    within the cap; within the cap it keeps the DEM's spacing."""
    terrain = terraces.terrain
    wide = draped.sample_ground(terrain, (-900.0, -900.0, 900.0, 900.0), max_vertices=2_000)
    assert wide.height.size <= 2_000 and wide.step > terrain.spacing_m
    fine = draped.sample_ground(terrain, (-100.0, -100.0, 100.0, 100.0), max_vertices=2_000)
    assert fine.step == pytest.approx(terrain.spacing_m)


def test_the_fields_are_draped_in_a_bounded_number_of_cells(terraces):
    """Fields much larger than the DEM's spacing are cut coarser, so all of them together take at most the
    drape's cell budget; small fields keep the ground's spacing."""
    big = [shapely.box(0, 0, 5_000, 5_000), shapely.box(6_000, 0, 9_000, 4_000)]
    step = draped.drape_step(big, 1.0, max_cells=1_000)
    assert sum(p.area for p in big) / step**2 <= 1_000 + 1e-6 and step > 1.0
    assert draped.drape_step([shapely.box(0, 0, 10, 10)], 1.0, max_cells=1_000) == 1.0
    vertices, triangles = draped.drape_polygon(terraces.terrain, big[0], step)
    cells = np.prod(np.ceil(np.array([5_000, 5_000]) / step) + 1)
    assert len(triangles) <= 2 * cells and len(vertices) == 3 * len(triangles)


def test_fields_lie_on_the_ground_with_densified_outlines(terraces):
    """Every field's outline (holes too) is cut at the mesh's spacing and each point is at the ground plus the
    outline's lift; its fill is draped at the ground plus the fill's lift and covers exactly the field."""
    step = terraces.terrain.spacing_m
    origin, base_amsl = terraces.scenario.origin, terraces.terrain.base_amsl
    for region in terraces.scenario.regions:
        (strips,) = terraces.hilly.column(f"world/regions/{region.id}/outline", "LineStrips3D:strips")
        assert len(strips) == 1 + len(region.polygon.interiors)
        for strip in map(np.array, strips):
            assert np.linalg.norm(np.diff(strip[:, :2], axis=0), axis=1).max() <= step + 1e-3
            ground = local_height(strip[:, 0], strip[:, 1], origin) - base_amsl
            np.testing.assert_allclose(strip[:, 2], ground + draped.OUTLINE_LIFT_M, atol=1e-3)
        (fill,) = terraces.hilly.column(f"world/regions/{region.id}/fill", "Mesh3D:vertex_positions")
        fill = np.array(fill)
        ground = local_height(fill[:, 0], fill[:, 1], origin) - base_amsl
        np.testing.assert_allclose(fill[:, 2], ground + draped.FILL_LIFT_M, atol=1e-3)
        area = sum(shapely.Polygon(t).area for t in fill[:, :2].reshape(-1, 3, 2))
        assert area == pytest.approx(region.polygon.area, rel=1e-4)


def strip_points(rec: Recording, entity: str) -> np.ndarray:
    """Every point of every strip of a LineStrips3D entity, ``[k, 3]``."""
    return np.array([p for row in rec.column(entity, "LineStrips3D:strips") for s in row for p in s], float)


def test_the_painted_camera_swath_lies_on_the_ground(terraces):
    """Each UAV's camera swath, painted as it scans, follows the ground (its height plus the swath's lift)."""
    origin, base_amsl = terraces.scenario.origin, terraces.terrain.base_amsl
    swaths = [e for e in terraces.hilly.batches if e.endswith("/swath")]
    assert swaths
    for entity in swaths:
        points = strip_points(terraces.hilly, entity)
        ground = local_height(points[:, 0], points[:, 1], origin) - base_amsl
        np.testing.assert_allclose(points[:, 2], ground + draped.SWATH_LIFT_M, atol=1e-3, err_msg=entity)


#: a camera UAV's survey (photo footprints in the recording), around the terraces' origin
CAMERA_SCENARIO = {"name": "feet", "origin": {"lat": 46.4925, "lon": 6.7340, "alt": 520.0},
                   "survey": {"gsd": 2.0, "side_overlap": 0.6, "front_overlap": 0.75},
                   "uavs": [{"id": "Q", "max_speed": 12.0, "camera": "mavic3m-rgb"}],
                   "regions": [{"id": "A", "polygon": [[0, 0], [250, 0], [250, 200], [0, 200]],
                                "scan_speed": {"Q": 8.0}}]}


def test_photo_footprints_lie_on_the_ground(tmp_path):
    """Over a terrain every corner of every photo footprint is at the ground plus the footprint's lift (one
    closed outline per photo, as over a flat world)."""
    flat = parse_scenario(CAMERA_SCENARIO, "feet.yaml")
    terrain, _ = hand_terrain(flat)
    scenario = dataclasses.replace(flat, terrain=terrain)
    result = plan_mission(scenario, planner="sdf", simulate=False)
    rec = Recording(write_recording(tmp_path / "r.rrd", scenario, result.document, result.missions, None))
    strips = [s for row in rec.column("world/plan/Q/footprints", "LineStrips3D:strips") for s in row]
    assert len(strips) > 10 and all(len(s) == 5 and s[0] == s[-1] for s in strips)
    points = strip_points(rec, "world/plan/Q/footprints")
    ground = local_height(points[:, 0], points[:, 1], flat.origin) - terrain.base_amsl
    np.testing.assert_allclose(points[:, 2], ground + draped.FOOTPRINT_LIFT_M, atol=1e-3)


def test_tracks_and_planned_paths_keep_their_heights_above_home(terraces):
    """Over the terrain every UAV's recorded positions, trail and planned paths are the flat recording's:
    already in metres above home, they are not moved onto the ground."""
    for entity in terraces.flat.batches:
        if entity.startswith(("world/uavs/", "world/plan/")) and not entity.endswith(("/swath", "/footprints")):
            assert terraces.hilly.data(entity) == terraces.flat.data(entity), entity


def test_height_above_ground_is_z_plus_base_minus_the_dem(terraces):
    """plots/height_above_ground has one series per UAV (named by it) whose values at sampled times are the
    track's z (interpolated at that time) plus the base's ground minus the DEM under it; its view is in
    the layout."""
    rec, origin = terraces.hilly, terraces.scenario.origin
    (names,) = rec.column(HEIGHT_ABOVE_GROUND, "SeriesLines:names")
    flights = [f for f in terraces.result.simulation.flights if len(f.track.t)]
    assert names == [f.uav for f in flights]
    times, rows = rec.timed(HEIGHT_ABOVE_GROUND, "Scalars:scalars")
    values = np.array(rows, float)
    picks = np.linspace(0, len(times) - 1, 40).astype(int)
    for k, flight in enumerate(flights):
        track = flight.track
        x, y, z = (np.interp(times[picks], track.t, v) for v in (track.x, track.y, track.z))
        expected = z + terraces.terrain.base_amsl - local_height(x, y, origin)
        np.testing.assert_allclose(values[picks, k], expected, atol=1e-6, err_msg=flight.uav)
    assert np.nanmax(values) > 30.0, "in the air somewhere"
    assert "height above ground (m)" in rec.views


def test_without_terrain_no_mesh_no_series_and_nothing_new(terraces):
    """Recorded with terrain=None, the plan's recording has no world/terrain mesh, no height-above-ground
    series or view, and exactly the entities of the terrain's recording less those two; its fields are flat
    (fill at 0, outlines at the flat scene's lift) as before the terrain came."""
    flat, hilly = terraces.flat, terraces.hilly
    assert draped.TERRAIN not in flat.batches and HEIGHT_ABOVE_GROUND not in flat.batches
    assert set(hilly.batches) - set(flat.batches) == {draped.TERRAIN, HEIGHT_ABOVE_GROUND}
    assert set(flat.batches) <= set(hilly.batches)
    assert "height above ground (m)" not in flat.views
    for region in terraces.scenario.regions:
        (fill,) = flat.column(f"world/regions/{region.id}/fill", "Mesh3D:vertex_positions")
        assert {p[2] for p in fill} == {0.0}
        (strips,) = flat.column(f"world/regions/{region.id}/outline", "LineStrips3D:strips")
        assert {p[2] for s in strips for p in s} == {0.5}
        assert [len(s) for s in strips] == [len(r.coords) for r in (region.polygon.exterior,
                                                                     *region.polygon.interiors)]


def test_terrain_recordings_verify_with_the_installed_rerun(terraces):
    """``rerun rrd verify`` accepts the recording with the ground mesh and the height series."""
    assert_verifies(terraces.hilly.path)


def record_flight(path: Path, scenario, result) -> tuple[Recording, dict]:
    """A flight recording of ``scenario`` fed 30 s of synthetic telemetry per UAV; with its tracks."""
    recorder = FlightRecorder(path, scenario, result.document, result.missions)
    ids = [u.id for u in scenario.uavs]
    recorder.flying([SimpleNamespace(id=uid) for uid in ids])
    tracks = {}
    for k, uid in enumerate(ids):
        t = np.arange(0.0, 30.0, 0.5)
        x, y, z = -60.0 + 5.0 * t, -150.0 + 4.0 * t * (k + 1), np.minimum(2.0 * t, 40.0)
        for i in range(len(t)):
            recorder.position(uid, float(t[i]), (float(x[i]), float(y[i]), float(z[i])), 5.0, "scanning", "AUTO")
        tracks[uid] = SimpleNamespace(t=t, x=x, y=y, z=z)
    flight = flight_document(scenario.name, [{"id": uid, "status": "landed", "finish_s": 29.5, "landed_s": 29.5,
                                              "regions_done": [], "predicted_s": None, "simulated_s": 30.0}
                                             for uid in ids], {r.id: 0.0 for r in scenario.regions}, [],
                             coverage_min=0.99)
    recorder.finish(tracks, FlightFile.from_document(flight))
    recorder.check()
    return Recording(path, timeline=FLIGHT_TIME), tracks


def test_the_flight_recording_has_the_ground_and_each_vehicles_height_above_it(terraces, tmp_path):
    """A flight over the terrain records the ground mesh, each vehicle's flown footprint on the ground and
    its height above the ground (flight/height_above_ground/<uav>: z plus the base's ground minus the DEM at
    every sample); over a flat world none of these are there."""
    origin, base_amsl = terraces.scenario.origin, terraces.terrain.base_amsl
    rec, tracks = record_flight(tmp_path / "hilly.rrd", terraces.hilly_scenario, terraces.result)
    assert rec.column(draped.TERRAIN, "Mesh3D:vertex_positions")
    for uid, track in tracks.items():
        times, rows = rec.timed(f"{FLIGHT_HEIGHT}/{uid}", "Scalars:scalars")
        np.testing.assert_allclose(times, track.t)
        expected = track.z + base_amsl - local_height(track.x, track.y, origin)
        np.testing.assert_allclose(np.array(rows, float).ravel(), expected, atol=1e-6)
        points = np.array([p for row in rec.timed(f"{FLOWN}/{uid}/footprint", "LineStrips3D:strips")[1]
                           for s in row for p in s])
        ground = local_height(points[:, 0], points[:, 1], origin) - base_amsl
        np.testing.assert_allclose(points[:, 2], ground + draped.SWATH_LIFT_M, atol=1e-3)
    assert "height above ground (m)" in rec.views
    assert_verifies(rec.path)
    flat, _ = record_flight(tmp_path / "flat.rrd", terraces.scenario, terraces.result)
    assert not [e for e in flat.batches if e.startswith((draped.TERRAIN, FLIGHT_HEIGHT))]
    assert set(rec.batches) - set(flat.batches) == {draped.TERRAIN, *(f"{FLIGHT_HEIGHT}/{u}" for u in tracks)}
    assert "height above ground (m)" not in flat.views


def test_the_overview_draws_labelled_contours_of_the_ground_under_the_fields(terraces):
    """Over a terrain the overview draws the DEM's height bands and contours (levels within its heights, m
    AMSL, labelled in metres) under the fields, with a colour bar, on the same map extent as without;
    without a terrain there is no contour and no colour bar."""
    result = terraces.result
    hilly = overview_figure(terraces.hilly_scenario, result.document, result.missions, result.simulation)
    flat = overview_figure(terraces.scenario, result.document, result.missions, result.simulation)
    ax, bar = hilly.axes
    contours = [c for c in ax.collections if isinstance(c, ContourSet)]
    assert len(contours) == 2 and all(c.get_zorder() < 1 for c in contours)
    heights = terraces.terrain.grid.heights
    assert all(np.nanmin(heights) - 10 <= level <= np.nanmax(heights) + 10 for level in contours[0].levels)
    assert ax.texts and any(t.get_text().endswith(" m") and t.get_text()[:-2].replace(".", "").isdigit()
                            for t in ax.texts)
    assert bar.get_ylabel() == "ground (m AMSL)"
    (flat_ax,) = flat.axes
    assert not [c for c in flat_ax.collections if isinstance(c, ContourSet)]
    assert ax.get_xlim() == flat_ax.get_xlim() and ax.get_ylim() == flat_ax.get_ylim()


def test_a_transit_split_where_the_ground_bends_is_one_straight_run_on_the_map():
    """The overview puts one arrow per straight run of a transit over a terrain: waypoints on the straight
    line between their neighbours (added where the ground bends) are not corners in plan view; real corners
    and the ends stay."""
    line = np.c_[np.linspace(0.0, 1000.0, 41), np.zeros(41)]
    path = np.r_[line, [[1000.0, 500.0], [1000.0, 900.0]]]
    np.testing.assert_allclose(draped.straight_runs(path), [[0, 0], [1000, 0], [1000, 900]])
    np.testing.assert_allclose(draped.straight_runs(path[:2]), path[:2])
