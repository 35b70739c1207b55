"""`generate --shapes`: field outlines of every kind, in the area range, apart from each other and the base,
written as a scenario that loads, the same bytes for the same seed; absurd options are one line, exit 2;
`generate --terrain --out`: the scenario and its synthetic DEM written together, or nothing."""

import itertools

import numpy as np
import pytest
import shapely
from shapely.geometry import Point

from mission.cli.main import main
from mission.inputs.generate import FIELD_GAP
from mission.inputs.scenario_file import load_scenario
from mission.inputs.shapes import KINDS
from mission.model.limits import MAX_REGIONS, MAX_UAVS

#: vertices are rounded to 0.01 m, which moves a field's area by far less than this fraction
AREA_ROUNDING = 1e-3


def generate(capsys, *options):
    code = main(["generate", *options])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def load(tmp_path, text, name="fields.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return load_scenario(path)


def kind_of(region_id):
    return region_id.rsplit("-", 1)[0]


def test_fields_load_apart_in_range_with_every_kind(tmp_path, capsys):
    """18 fields of 3-12 ha load as polygon regions (holes in the pond and comb kinds), every kind appears,
    each area is in range, and no two fields (nor a field and the base) come closer than the gap."""
    code, text, _ = generate(capsys, "--regions", "18", "--uavs", "4", "--seed", "7", "--shapes",
                             "--area-range", "3", "12")
    assert code == 0
    scenario = load(tmp_path, text)
    assert len(scenario.regions) == 18 and len(scenario.uavs) == 4
    assert "polygon:" in text and "holes:" in text
    assert {kind_of(r.id) for r in scenario.regions} == set(KINDS)
    for region in scenario.regions:
        assert not region.from_center
        assert 3e4 * (1 - AREA_ROUNDING) <= region.area <= 12e4 * (1 + AREA_ROUNDING), region.id
        holes = {"hole": 1, "comb": 2}.get(kind_of(region.id), 0)
        assert len(region.polygon.interiors) == holes, region.id
        assert region.polygon.distance(Point(scenario.base)) >= FIELD_GAP
    for a, b in itertools.combinations(scenario.regions, 2):
        assert not a.polygon.intersects(b.polygon), (a.id, b.id)
        assert a.polygon.distance(b.polygon) >= FIELD_GAP - 1e-6, (a.id, b.id)


def test_fields_default_to_2_40_ha_and_keep_the_gap_asked_for(tmp_path, capsys):
    """Without --area-range the fields are 2-40 ha; --gap sets the clearance between them."""
    code, text, _ = generate(capsys, "--regions", "30", "--uavs", "6", "--seed", "2", "--shapes", "--gap", "300")
    assert code == 0
    scenario = load(tmp_path, text)
    areas = [r.area for r in scenario.regions]
    assert min(areas) >= 2e4 * (1 - AREA_ROUNDING) and max(areas) <= 40e4 * (1 + AREA_ROUNDING)
    assert max(areas) > 20e4  # the range reaches beyond bench sweeps' 20 ha
    union = shapely.union_all([r.polygon for r in scenario.regions])
    assert union.area == pytest.approx(sum(areas))  # no overlaps
    gaps = [a.polygon.distance(b.polygon) for a, b in itertools.combinations(scenario.regions, 2)]
    assert min(gaps) >= 300 - 1e-6


def test_same_seed_same_bytes(capsys):
    """A seed reproduces the scenario byte for byte; another seed draws other fields."""
    options = ["--regions", "9", "--uavs", "3", "--shapes", "L", "hole"]
    first = generate(capsys, *options, "--seed", "5")
    again = generate(capsys, *options, "--seed", "5")
    other = generate(capsys, *options, "--seed", "6")
    assert first[0] == 0 and first[1] == again[1]
    assert other[1] != first[1]


def test_a_list_of_kinds_draws_only_those(tmp_path, capsys):
    """--shapes L terrace draws L fields and terraces only, both of them."""
    code, text, _ = generate(capsys, "--regions", "7", "--uavs", "2", "--shapes", "L", "terrace")
    assert code == 0
    assert {kind_of(r.id) for r in load(tmp_path, text).regions} == {"L", "terrace"}


@pytest.mark.parametrize("options, message", [
    (["--regions", str(MAX_REGIONS + 1), "--uavs", "2", "--shapes"], f"--regions: must be at least 1 and at most "
                                                                      f"{MAX_REGIONS}"),
    (["--regions", "5", "--uavs", str(MAX_UAVS + 1), "--shapes"], f"--uavs: must be at least 1 and at most {MAX_UAVS}"),
    (["--regions", "0", "--uavs", "2"], "--regions: must be at least 1"),
    (["--regions", str(MAX_REGIONS), "--uavs", str(MAX_UAVS), "--shapes"], "larger than the 5 MB"),
    (["--regions", "5", "--uavs", "2", "--shapes", "--area-range", "9", "3"], "--area-range"),
    (["--regions", "5", "--uavs", "2", "--shapes", "--area-range", "0", "3"], "--area-range"),
    (["--regions", "5", "--uavs", "2", "--area-range", "1", "3"], "--area-range: only with --shapes"),
    (["--regions", "5", "--uavs", "2", "--shapes", "--area-ratio", "0.1"], "--area-ratio"),
    (["--regions", "5", "--uavs", "2", "--shapes", "--gap", "-5"], "--gap"),
    (["--regions", "40", "--uavs", "2", "--shapes", "--field-size", "1500"], "--field-size: no room"),
])
def test_absurd_options_are_one_line(capsys, options, message):
    """Impossible counts, ranges and sizes exit 2 with one `error:` line naming the option; nothing on stdout."""
    code, out, err = generate(capsys, *options)
    assert code == 2 and out == ""
    assert err.startswith("error: generate: ") and message in err and err.count("\n") == 1


TERRAIN = ["--regions", "5", "--uavs", "2", "--seed", "3", "--shapes", "--origin", "47.1,10.2,640"]


def test_terrain_writes_a_dem_beside_the_scenario_covering_every_region_and_the_base(tmp_path, capsys):
    """``--terrain --out hills.yaml`` writes hills.yaml with ``terrain: {dem: hills.tif, follow: true}`` and
    hills.tif beside it, both listed in the folder's manifest; the DEM reads back with read_dem and gives a
    height at every vertex of every region, at the base (the origin's altitude within 0.5 m) and 500 m beyond
    the scenario's extent. (The scenario itself is not planned: the ``terrain:`` key is read elsewhere.)"""
    from mission.formats.output import read_manifest
    from mission.inputs.dem import read_dem
    from mission.inputs.files import load_yaml, read_text
    from mission.inputs.scenario_file import parse_scenario
    from mission.model.geodesy import Origin
    from mission.model.terrain import Terrain

    out = tmp_path / "site" / "hills.yaml"
    code, stdout, err = generate(capsys, *TERRAIN, "--terrain", "--out", str(out))
    assert code == 0 and stdout == "" and err == ""
    assert sorted(p.name for p in out.parent.iterdir()) == [".uav-mission-manifest.json", "hills.tif", "hills.yaml"]
    assert read_manifest(out.parent) == ["hills.tif", "hills.yaml"]
    document = load_yaml(read_text(out), str(out))
    assert document["terrain"] == {"dem": "hills.tif", "follow": True}
    scenario = parse_scenario({k: v for k, v in document.items() if k != "terrain"}, out)
    terrain = Terrain(read_dem(out.parent / document["terrain"]["dem"]), Origin(47.1, 10.2, 640.0))
    points = np.array([scenario.base] + [xy for r in scenario.regions for xy in r.polygon.exterior.coords])
    assert np.isfinite(terrain.height(points[:, 0], points[:, 1])).all()
    assert abs(float(terrain.height(*scenario.base)) - 640.0) <= 0.5
    (xmin, ymin), (xmax, ymax) = points.min(axis=0), points.max(axis=0)
    corners = np.array([[xmin - 500, ymin - 500], [xmax + 500, ymin - 500], [xmin - 500, ymax + 500],
                        [xmax + 500, ymax + 500]])
    assert np.isfinite(terrain.height(corners[:, 0], corners[:, 1])).all()
    heights = terrain.height(points[:, 0], points[:, 1])
    assert np.ptp(heights) > 5.0  # hills, not a plain


def test_terrain_adds_only_the_terrain_key_and_the_same_seed_gives_the_same_files(tmp_path, capsys):
    """The scenario written with --terrain is the one written to stdout without it plus the ``terrain:`` line;
    ``--out`` alone writes the stdout bytes; a second run into another folder writes the same two files byte
    for byte, and the paper's square regions (no --shapes) get a DEM too."""
    code, plain, _ = generate(capsys, *TERRAIN)
    assert code == 0
    assert generate(capsys, *TERRAIN, "--out", str(tmp_path / "p" / "plain.yaml"))[0] == 0
    assert (tmp_path / "p" / "plain.yaml").read_text() == plain and not (tmp_path / "p" / "plain.tif").exists()
    for folder in ("a", "b"):
        assert generate(capsys, *TERRAIN, "--terrain", "--out", str(tmp_path / folder / "h.yaml"))[0] == 0
    written = (tmp_path / "a" / "h.yaml").read_text()
    assert written.replace("terrain: {dem: h.tif, follow: true}\n", "") == plain
    for name in ("h.yaml", "h.tif"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()
    code, _, _ = generate(capsys, "--regions", "4", "--uavs", "2", "--origin=-33.9,18.4", "--terrain",
                          "--out", str(tmp_path / "c" / "paper.yml"))
    assert code == 0 and (tmp_path / "c" / "paper.tif").is_file()


@pytest.mark.parametrize("options, message", [
    (["--terrain"], "--terrain: needs --out FILE.yaml"),
    (["--terrain", "--out", "OUT/h.yaml"], "--terrain: needs --origin LAT,LON[,ALT]"),
    (["--terrain", "--origin", "47,10", "--out", "OUT/h.yaml", "--regions", "40", "--field-size", "1500"],
     "--field-size: no room"),
    # hills round an origin near the heights a DEM may have (it was a DemError traceback)
    (["--terrain", "--origin=46.9,7.7,-450", "--out", "OUT/h.yaml"], "--terrain: the hills round --origin's altitude"),
])
def test_terrain_refusals_are_one_line_and_write_nothing(tmp_path, capsys, options, message):
    """--terrain without --out or without --origin, an origin whose hills would leave the heights an elevation
    model may have, and options that give no scenario, exit 2 with one line naming the option; no file and no
    folder is written."""
    options = [o.replace("OUT", str(tmp_path / "out")) for o in options]
    base = ["--regions", "5", "--uavs", "2", "--shapes"]
    code, out, err = generate(capsys, *base, *options)
    assert code == 2 and out == "" and err.count("\n") == 1
    assert err.startswith("error: generate: ") and message in err
    assert list(tmp_path.iterdir()) == []


def test_terrain_does_not_replace_a_file_it_did_not_write(tmp_path, capsys):
    """A hills.tif already in the folder that the tool did not write is not replaced: one line naming it, exit 2,
    and neither the scenario nor a manifest is written; an --out of another suffix is refused by argparse."""
    (tmp_path / "hills.tif").write_bytes(b"my own survey")
    code, out, err = generate(capsys, *TERRAIN, "--terrain", "--out", str(tmp_path / "hills.yaml"))
    assert code == 2 and out == "" and err.count("\n") == 1
    assert "hills.tif" in err and "not written by this tool" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["hills.tif"]
    assert (tmp_path / "hills.tif").read_bytes() == b"my own survey"
    with pytest.raises(SystemExit):
        main(["generate", *TERRAIN, "--out", str(tmp_path / "hills.tif")])
    assert "expected a FILE.yaml or FILE.yml" in capsys.readouterr().err
