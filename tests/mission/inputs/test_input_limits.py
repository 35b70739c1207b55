"""Bounded input: every malformed or oversized input ends in one line naming the file and field, exit 2,
nothing written; numbers, counts and sizes outside the README's "Limits" are refused before work starts."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import pytest
import yaml
from conftest import SCENARIOS

from mission.cli.main import main
from mission.model.limits import MAX_INPUT_BYTES

UAV = {"id": "A", "max_speed": 15, "altitude": 50, "scan_width": 20}
REGION = {"id": "R1", "center": [100, 0], "area": 10000, "drag": {"A": 0.8}}


def scenario(**changes) -> str:
    """A small valid scenario's YAML with top-level fields replaced (written by libyaml: the cases are built
    when the module is collected, in every test process)."""
    return yaml.dump({"uavs": [UAV], "regions": [REGION], **changes},
                     Dumper=getattr(yaml, "CSafeDumper", yaml.SafeDumper))


def alias_bomb() -> str:
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x]"]
    lines += [f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]" for i in range(1, 9)]
    return "\n".join(lines) + "\n" + "uavs: [{id: *a8, max_speed: 1, altitude: 1, scan_width: 1}]\nregions: []\n"


def polygon(n: int) -> list[list[float]]:
    import math

    return [[100 * math.cos(2 * math.pi * k / n), 100 * math.sin(2 * math.pi * k / n)] for k in range(n)]


# (case, file contents as text or bytes (None: the argument is used as it is), extra arguments, exit code,
#  words the one error line must hold)
SCENARIO_CASES = [
    ("dev-zero", None, ["/dev/zero"], 2, ["/dev/zero", "not a regular file"]),
    ("folder", None, ["{tmp}"], 2, ["is a folder"]),
    ("too-large", "# " + "x" * MAX_INPUT_BYTES + "\n", [], 2, ["input.yaml", "5 MB input limit"]),
    ("alias-bomb", alias_bomb(), [], 2, ["input.yaml", "expands to more than"]),
    ("recursive-alias", "a: &a [*a]\n", [], 2, ["input.yaml", "malformed YAML"]),
    ("binary", b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\xff\xfe", [], 2, ["input.yaml", "not a UTF-8 text file"]),
    ("utf-16", scenario().encode("utf-16"), [], 2, ["input.yaml", "not a UTF-8 text file"]),
    ("nul-in-name", scenario(name="a\x00b"), [], 2, ["input.yaml", "name", "control character"]),
    ("control-in-name", scenario(name="a\x1b[2Jb"), [], 2, ["input.yaml", "name", "control character"]),
    ("long-id", scenario(uavs=[{**UAV, "id": "U" * 300}], regions=[{**REGION, "drag": {"U" * 300: 0.8}}]), [],
     2, ["uavs[0].id", "longer than 64"]),
    ("altitude-1e300", scenario(uavs=[{**UAV, "altitude": 1e300}]), [], 2, ["uavs[0].altitude", "<= 5000"]),
    ("altitude-1e300-yaml11", "uavs: [{id: A, max_speed: 15, altitude: 1e300, scan_width: 20}]\n"
     "regions: [{id: R1, center: [100, 0], area: 10000, drag: {A: 0.8}}]\n", [], 2, ["uavs[0].altitude", "<= 5000"]),
    ("altitude-5000-digits", "uavs: [{id: A, max_speed: 15, altitude: " + "9" * 5000 + ", scan_width: 20}]\n"
     "regions: [{id: R1, center: [100, 0], area: 10000, drag: {A: 0.8}}]\n", [], 2,
     ["input.yaml", "line 1", "a whole number of 5000 digits"]),
    ("key-given-twice", "uavs: [{id: A, max_speed: 15, altitude: 50, max_speed: 99, scan_width: 20}]\n"
     "regions: [{id: R1, center: [100, 0], area: 10000, drag: {A: 0.8}}]\n", [], 2,
     ["input.yaml", "line 1", "the key 'max_speed' is given twice"]),
    ("top-key-given-twice", scenario() + "uavs: []\n", [], 2, ["input.yaml", "the key 'uavs' is given twice"]),
    ("max-speed-1e308", scenario(uavs=[{**UAV, "max_speed": 1e308}]), [], 2, ["uavs[0].max_speed", "<= 100"]),
    ("trigger-spacing-1e-9", scenario(uavs=[{**UAV, "trigger_spacing": 1e-9}]), [], 2,
     ["uavs[0].trigger_spacing", ">= 0.1"]),
    ("scan-width-1e-300", scenario(uavs=[{**UAV, "scan_width": 1e-300}]), [], 2, ["uavs[0].scan_width", ">= 0.1"]),
    ("coordinates-1e15", scenario(regions=[{**REGION, "center": [1e15, 0]}]), [], 2,
     ["regions[0].center[0]", "<= 1e+06"]),
    ("base-1e15", scenario(base=[0, -1e15]), [], 2, ["base[1]", ">= -1e+06"]),
    ("area-1e12", scenario(regions=[{**REGION, "area": 1e12}]), [], 2, ["regions[0].area", "<= 1e+09"]),
    ("sweep-lines", scenario(uavs=[{**UAV, "scan_width": 1}], regions=[{**REGION, "area": 1e9}]), [], 2,
     ["R1", "sweep lines", "at most 20000"]),
    ("vertices-2001", scenario(regions=[{"id": "R1", "polygon": polygon(2001), "drag": {"A": 0.8}}]), [], 2,
     ["regions[0].polygon", "2001 vertices", "at most 2000"]),
    ("holes-51", scenario(regions=[{"id": "R1", "polygon": [[0, 0], [600, 0], [600, 600], [0, 600]],
                                    "holes": [[[20 + 80 * (k % 7), 20 + 80 * (k // 7)], [30 + 80 * (k % 7),
                                                20 + 80 * (k // 7)], [30 + 80 * (k % 7), 30 + 80 * (k // 7)]]
                                              for k in range(51)], "drag": {"A": 0.8}}]), [], 2,
     ["region 'R1'", "51 holes", "at most 50"]),
    ("uavs-201", scenario(uavs=[{**UAV, "id": f"U{i}"} for i in range(201)]), [], 2, ["uavs", "at most 200"]),
    ("wind-30", scenario(sim={"wind": [30, 0]}), [], 2, ["sim.wind", "max_speed 15"]),
    ("wind-of-one-uav", scenario(sim={"wind": [9, 9]}, uavs=[UAV, {**UAV, "id": "B", "max_speed": 12}],
                                 regions=[{**REGION, "drag": {"A": 0.8, "B": 0.8}}]), [], 2,
     ["sim.wind", "B's max_speed 12"]),
    ("uav-own-wind", scenario(uavs=[{**UAV, "sim": {"wind": [0, -20]}}]), [], 2, ["uavs[0].sim.wind"]),
    ("sim-accel-nan", scenario(sim={"accel": float("nan")}), [], 2, ["sim.accel", "finite"]),
    ("sim-takeoff-delay-1e300", scenario(sim={"takeoff_delay": 1e300}), [], 2, ["sim.takeoff_delay", "<= 10000"]),
    ("param-generations", scenario(), ["--planner", "appa", "--param", "generations=1000000000"], 2,
     ["--param generations", "100000"]),
    ("param-alpha-nan", scenario(), ["--planner", "appa", "--param", "alpha=nan"], 2, ["--param alpha", "finite"]),
    ("param-threshold-nan", scenario(), ["--param", "threshold=nan"], 2, ["--param threshold", "finite"]),
    ("param-iterations", scenario(), ["--param", "iterations=1000000000"], 2, ["--param iterations"]),
    ("param-ga-population", scenario(), ["--planner", "ga", "--param", "population=inf"], 2,
     ["--param population"]),
]


def _remove(rows, *names):
    return [r for r in rows if r[0] not in names]


def _one_error_line(err: str, words) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("error: ") and "Traceback" not in err
    for word in words:
        assert word in lines[0], (word, lines[0])
    assert len(lines[0]) < 400
    return lines[0]


@pytest.mark.parametrize("case, content, extra, code, words", SCENARIO_CASES, ids=[c[0] for c in SCENARIO_CASES])
def test_bad_scenarios_end_in_one_line(case, content, extra, code, words, tmp_path, monkeypatch, capsys):
    """Each bad scenario or option: the expected exit code and words, one short line, nothing written."""
    monkeypatch.chdir(tmp_path)
    path = tmp_path / "input.yaml"
    args = [a.format(tmp=tmp_path) for a in extra]
    if content is not None:
        path.write_bytes(content if isinstance(content, bytes) else content.encode())
        args = [str(path), *args]
    before = sorted(p.name for p in tmp_path.iterdir())
    assert main(["plan", "--no-pictures", *args, "--no-recording", "--out", str(tmp_path / "o")]) == code
    _one_error_line(capsys.readouterr().err, words)
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_the_regions_geojson_is_read_only_if_a_regular_file(tmp_path, capsys):
    """regions_geojson naming /dev/zero is refused naming /dev/zero; nothing is read from it."""
    path = tmp_path / "s.yaml"
    path.write_text(scenario(origin={"lat": 46.0, "lon": 6.0}, regions_geojson="/dev/zero"))
    assert main(["plan", "--no-pictures", str(path), "--out", str(tmp_path / "o")]) == 2
    _one_error_line(capsys.readouterr().err, ["/dev/zero", "not a regular file"])
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("number, words", [("9" * 5000, "a whole number of 5000 digits"),
                                           ("1e400", "a number out of range (1e400)")], ids=["5000-digits", "1e400"])
def test_a_geojson_number_no_float_holds_is_refused_naming_the_coordinate(number, words, tmp_path, capsys):
    """A GeoJSON coordinate of 5000 digits (which Python refuses to read: a ValueError, once a traceback) or beyond
    a float's range (read as inf): one line naming the file and the coordinate, nothing written."""
    ring = [[6.0 + lon / 1e5, 46.0 + lat / 1e5] for lon, lat in polygon(8)]
    text = json.dumps({"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {"id": "F", "drag": {"A": 0.8}},
         "geometry": {"type": "Polygon", "coordinates": [ring + ring[:1]]}}]})
    (tmp_path / "f.geojson").write_text(text.replace(repr(ring[2][1]), number, 1))
    path = tmp_path / "s.yaml"
    path.write_text(scenario(origin={"lat": 46.0, "lon": 6.0}, regions_geojson="f.geojson"))
    assert main(["plan", "--no-pictures", str(path), "--out", str(tmp_path / "o")]) == 2
    _one_error_line(capsys.readouterr().err, ["f.geojson", "coordinates[0][2][1]", words])
    assert not (tmp_path / "o").exists()


def test_a_100000_vertex_field_is_refused_by_the_vertex_limit(tmp_path, capsys):
    """A GeoJSON field of 100,000 vertices: one line naming the feature, before any conversion or planning."""
    ring = [[6.0 + lon / 1e5, 46.0 + lat / 1e5] for lon, lat in polygon(100_000)]
    (tmp_path / "f.geojson").write_text(json.dumps({"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {"id": "F", "drag": {"A": 0.8}},
         "geometry": {"type": "Polygon", "coordinates": [ring + ring[:1]]}}]}))
    path = tmp_path / "s.yaml"
    path.write_text(scenario(origin={"lat": 46.0, "lon": 6.0}, regions_geojson="f.geojson"))
    assert main(["plan", "--no-pictures", str(path), "--out", str(tmp_path / "o")]) == 2
    _one_error_line(capsys.readouterr().err, ["f.geojson", "features[0]", "100001 positions", "at most 2000"])
    assert not (tmp_path / "o").exists()


def test_generate_refuses_counts_beyond_the_limits(capsys):
    """generate --regions 10000000 is refused by the region count limit, at once."""
    assert main(["generate", "--regions", "10000000", "--uavs", "2"]) == 2
    _one_error_line(capsys.readouterr().err, ["--regions", "at most 5000"])
    assert main(["generate", "--regions", "5", "--uavs", "1000"]) == 2
    _one_error_line(capsys.readouterr().err, ["--uavs", "at most 200"])


@pytest.fixture(scope="module")
def planned(tmp_path_factory) -> Path:
    """A planned orchards folder (mission files, plan.json, no recording)."""
    out = tmp_path_factory.mktemp("planned") / "orchards"
    assert main(["plan", "--no-pictures", str(SCENARIOS / "orchards.yaml"), "--planner", "sdf", "--no-recording",
                 "--out", str(out)]) == 0
    return out


def _edit_plan(document: dict, case: str) -> dict | str:
    if case == "order-not-a-list":
        document["uavs"][0]["order"] = "nursery"
    elif case == "order-of-numbers":
        document["uavs"][0]["order"] = [1, 2]
    elif case == "angle-nan":
        document["regions"][2]["sweep_angle_deg"] = float("nan")
    elif case == "angle-string":
        document["regions"][2]["sweep_angle_deg"] = "north"
    elif case == "angle-1e300":
        document["regions"][2]["sweep_angle_deg"] = 1e300
    elif case == "seed-string":
        document["seed"] = "x"
    elif case == "uavs-missing":
        del document["uavs"]
    elif case == "not-json":
        return "{"
    return document


PLAN_CASES = [
    ("order-not-a-list", ["plan.json", "uavs[0].order", "expected an array"]),
    ("order-of-numbers", ["plan.json", "uavs[0].order[", "expected a string, got int"]),
    ("angle-nan", ["plan.json", "regions[2].sweep_angle_deg", "non-finite"]),
    ("angle-string", ["plan.json", "regions[2].sweep_angle_deg", "expected a number, got str"]),
    ("angle-1e300", ["plan.json", "regions[2].sweep_angle_deg", "out of range"]),
    ("seed-string", ["plan.json", "seed", "expected an integer"]),
    ("uavs-missing", ["plan.json", "uavs"]),
    ("not-json", ["plan.json", "malformed JSON"]),
]


@pytest.mark.parametrize("verb", ["export", "simulate"])
@pytest.mark.parametrize("case, words", PLAN_CASES, ids=[c[0] for c in PLAN_CASES])
def test_bad_saved_plans_end_in_one_line(case, words, verb, planned, tmp_path, capsys):
    """A plan.json with wrong types or non-finite numbers: one line naming plan.json and the field, exit 2,
    and the folder stays byte for byte as it was."""
    folder = tmp_path / "p"
    shutil.copytree(planned, folder)
    edited = _edit_plan(json.loads((folder / "plan.json").read_text()), case)
    (folder / "plan.json").write_text(edited if isinstance(edited, str) else json.dumps(edited))
    before = {p.name: p.read_bytes() for p in folder.iterdir()}
    assert main([verb, str(folder)]) == 2
    _one_error_line(capsys.readouterr().err, words)
    assert {p.name: p.read_bytes() for p in folder.iterdir()} == before


def test_plan_json_that_is_a_fifo_is_refused_without_blocking(tmp_path, capsys):
    """DIR/plan.json being a FIFO: refused before it is opened (opening it would block)."""
    os.mkfifo(tmp_path / "plan.json")
    assert main(["export", str(tmp_path)]) == 2
    _one_error_line(capsys.readouterr().err, ["plan.json", "not a regular file"])


def test_a_nan_latitude_in_a_waypoints_file_names_the_line(planned, tmp_path, capsys):
    """A .waypoints row with a NaN latitude: one line naming the file and its line number."""
    lines = (planned / "M300.waypoints").read_text().splitlines()
    fields = lines[3].split("\t")
    fields[8] = "nan"
    lines[3] = "\t".join(fields)
    path = tmp_path / "bad.waypoints"
    path.write_text("\n".join(lines) + "\n")
    assert main(["simulate", "--waypoints", str(path)]) == 2
    _one_error_line(capsys.readouterr().err, ["bad.waypoints", "line 4", "not finite"])
    assert main(["simulate", "--waypoints", "/dev/zero"]) == 2
    _one_error_line(capsys.readouterr().err, ["/dev/zero", "not a regular file"])
