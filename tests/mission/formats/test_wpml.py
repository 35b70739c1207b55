"""DJI WPML ``.kmz`` missions checked against DJI's published specification (WPML 1.0.2, DJI Cloud API
"DJI WPML": https://developer.dji.com/doc/cloud-api-tutorial/en/api-reference/dji-wpml/overview.html for the
archive layout, template-kml.html, waylines-wpml.html and common-element.html for the elements each file must
have), read back with zipfile and lxml."""

import json
import zipfile

import pytest
import yaml
from lxml import etree
from pymavlink import mavwp

from mission.cli.main import main
from mission.model.camera import CAMERAS, WPML_LENSES, survey_geometry
from sim.items import Command

NS = {"kml": "http://www.opengis.net/kml/2.2", "wpml": "http://www.dji.com/wpmz/1.0.2"}

SCENARIO = {"name": "dji", "origin": {"lat": 44.99, "lon": 4.87, "alt": 110.0},
            "survey": {"gsd": 1.5, "side_overlap": 0.65, "front_overlap": 0.8},
            "uavs": [{"id": "M300", "max_speed": 14.0, "camera": "zenmuse-p1", "format": "dji"},
                     {"id": "Hand", "max_speed": 12.0, "altitude": 60.0, "scan_width": 30.0}],
            "regions": [{"id": "A", "polygon": [[200, 100], [600, 100], [600, 400], [200, 400]],
                         "scan_speed": {"M300": 10.0}},
                        {"id": "B", "polygon": [[-500, -300], [-200, -300], [-200, -50], [-500, -50]],
                         "scan_speed": {"M300": 9.0}},
                        {"id": "C", "polygon": [[-300, 300], [-100, 300], [-100, 450], [-300, 450]],
                         "scan_speed": {"Hand": 8.0}}]}

#: what the specification marks required (``Is it required: Yes``) in each file, as paths under kml:Document
MISSION_CONFIG = ["wpml:flyToWaylineMode", "wpml:finishAction", "wpml:exitOnRCLost", "wpml:executeRCLostAction",
                  "wpml:takeOffSecurityHeight", "wpml:globalTransitionalSpeed", "wpml:droneInfo/wpml:droneEnumValue",
                  "wpml:payloadInfo/wpml:payloadEnumValue", "wpml:payloadInfo/wpml:payloadPositionIndex"]
TEMPLATE_FOLDER = ["wpml:templateType", "wpml:templateId", "wpml:waylineCoordinateSysParam/wpml:coordinateMode",
                   "wpml:waylineCoordinateSysParam/wpml:heightMode", "wpml:autoFlightSpeed"]
TEMPLATE_PLACEMARK = ["kml:Point/kml:coordinates", "wpml:index"]
WAYLINES_FOLDER = ["wpml:templateId", "wpml:executeHeightMode", "wpml:waylineId", "wpml:autoFlightSpeed"]
WAYLINES_PLACEMARK = ["kml:Point/kml:coordinates", "wpml:index", "wpml:executeHeight", "wpml:waypointSpeed",
                      "wpml:waypointHeadingParam/wpml:waypointHeadingMode",
                      "wpml:waypointTurnParam/wpml:waypointTurnMode",
                      "wpml:waypointTurnParam/wpml:waypointTurnDampingDist"]


@pytest.fixture(scope="module")
def planned(tmp_path_factory):
    """The scenario planned once (sdf, no recording): its folder."""
    root = tmp_path_factory.mktemp("dji")
    path = root / "dji.yaml"
    path.write_text(yaml.safe_dump(SCENARIO, sort_keys=False))
    out = root / "out"
    assert main(["plan", "--no-pictures", str(path), "--planner", "sdf", "--no-recording", "--out", str(out)]) == 0
    return out


def read_kmz(path):
    """``(names, template root, waylines root)`` of a KMZ."""
    with zipfile.ZipFile(path) as archive:
        names = archive.namelist()
        return names, etree.fromstring(archive.read("wpmz/template.kml")), \
            etree.fromstring(archive.read("wpmz/waylines.wpml"))


def waypoint_rows(path):
    """The NAV_WAYPOINT rows of a ``.waypoints`` file after its home row, read by pymavlink."""
    loader = mavwp.MAVWPLoader()
    loader.load(str(path))
    return [loader.wp(k) for k in range(1, loader.count()) if loader.wp(k).command == Command.NAV_WAYPOINT]


def test_only_the_dji_uav_gets_a_kmz_with_the_specified_layout(planned):
    """``format: dji`` writes M300.kmz, a ZIP with wpmz/template.kml, wpmz/waylines.wpml and wpmz/res/ (the
    specification's file structure); the hand-configured UAV gets none."""
    assert (planned / "M300.kmz").exists() and not (planned / "Hand.kmz").exists()
    names, _, _ = read_kmz(planned / "M300.kmz")
    assert sorted(names) == ["wpmz/res/", "wpmz/template.kml", "wpmz/waylines.wpml"]


def test_both_files_have_every_required_element(planned):
    """Each required element of missionConfig, of the Folder and of every Placemark is present once, in the
    WPML 1.0.2 namespace, and the drone and payload are the M300 RTK (60) and the Zenmuse P1 (50)."""
    _, template, waylines = read_kmz(planned / "M300.kmz")
    for root, folder_paths, placemark_paths in ((template, TEMPLATE_FOLDER, TEMPLATE_PLACEMARK),
                                                (waylines, WAYLINES_FOLDER, WAYLINES_PLACEMARK)):
        assert root.tag == "{http://www.opengis.net/kml/2.2}kml"
        config = root.find("kml:Document/wpml:missionConfig", NS)
        for path in MISSION_CONFIG:
            assert len(config.findall(path, NS)) == 1, path
        folder = root.find("kml:Document/kml:Folder", NS)
        for path in folder_paths:
            assert len(folder.findall(path, NS)) == 1, path
        marks = folder.findall("kml:Placemark", NS)
        assert marks
        for mark in marks:
            for path in placemark_paths:
                assert len(mark.findall(path, NS)) == 1, path
        assert config.findtext("wpml:droneInfo/wpml:droneEnumValue", namespaces=NS) == "60"
        assert config.findtext("wpml:payloadInfo/wpml:payloadEnumValue", namespaces=NS) == "50"
    assert template.findtext("kml:Document/kml:Folder/wpml:templateType", namespaces=NS) == "waypoint"
    assert waylines.findtext("kml:Document/kml:Folder/wpml:executeHeightMode", namespaces=NS) == "relativeToStartPoint"


def test_one_placemark_per_mission_waypoint_at_the_same_place_and_height(planned):
    """The wayline has one Placemark per NAV_WAYPOINT of M300.waypoints, indexed 0.. in order, at the same
    lon/lat (to 1e-7 degree) and height above the take-off point."""
    rows = waypoint_rows(planned / "M300.waypoints")
    for root in read_kmz(planned / "M300.kmz")[1:]:
        marks = root.findall("kml:Document/kml:Folder/kml:Placemark", NS)
        assert len(marks) == len(rows)
        for k, (mark, row) in enumerate(zip(marks, rows)):
            assert mark.findtext("wpml:index", namespaces=NS) == str(k)
            lon, lat = (float(v) for v in mark.findtext("kml:Point/kml:coordinates", namespaces=NS).split(","))
            assert (lon, lat) == (pytest.approx(row.y, abs=1e-7), pytest.approx(row.x, abs=1e-7))
    heights = [float(m.findtext("wpml:executeHeight", namespaces=NS))
               for m in read_kmz(planned / "M300.kmz")[2].findall("kml:Document/kml:Folder/kml:Placemark", NS)]
    assert heights == [pytest.approx(r.z, abs=1e-3) for r in rows]


def test_photos_every_trigger_distance_over_each_region_pass(planned):
    """Each region pass is one multipleDistance takePhoto group from its entry to its last sweep waypoint,
    every trigger distance (the same as the .waypoints' DO_SET_CAM_TRIGG_DIST), after a gimbal turned straight
    down; the scan legs fly at V_ij and the transits at Vmax."""
    trigger = survey_geometry(CAMERAS["zenmuse-p1"], gsd_cm=1.5, side_overlap=0.65,
                              front_overlap=0.8).trigger_distance_m
    waylines = read_kmz(planned / "M300.kmz")[2]
    groups = waylines.findall(".//wpml:actionGroup", NS)
    photos = [g for g in groups if g.findtext("wpml:actionTrigger/wpml:actionTriggerType", namespaces=NS)
              == "multipleDistance"]
    assert len(photos) == 2  # regions A and B
    document = json.loads((planned / "plan.json").read_text())
    marks = waylines.findall("kml:Document/kml:Folder/kml:Placemark", NS)
    speeds = [float(m.findtext("wpml:waypointSpeed", namespaces=NS)) for m in marks]
    for group in photos:
        assert float(group.findtext("wpml:actionTrigger/wpml:actionTriggerParam", namespaces=NS)) == \
            pytest.approx(trigger, abs=1e-3)
        assert group.findtext("wpml:action/wpml:actionActuatorFunc", namespaces=NS) == "takePhoto"
        start = int(group.findtext("wpml:actionGroupStartIndex", namespaces=NS))
        end = int(group.findtext("wpml:actionGroupEndIndex", namespaces=NS))
        assert end > start and speeds[start] in (10.0, 9.0) and speeds[end] == 14.0
        assert set(speeds[start:end]) == {speeds[start]}
    gimbal = [g for g in groups if g.findtext("wpml:action/wpml:actionActuatorFunc", namespaces=NS) == "gimbalRotate"]
    assert len(gimbal) == 2
    assert all(g.findtext(".//wpml:gimbalPitchRotateAngle", namespaces=NS) == "-90" for g in gimbal)
    assert len(document["uavs"][0]["order"]) == 2


def test_export_rewrites_the_same_kmz_bytes(planned):
    """export rebuilds M300.kmz byte for byte from plan.json (fixed archive dates, no clock in the files)."""
    before = (planned / "M300.kmz").read_bytes()
    (planned / "M300.kmz").unlink()
    assert main(["export", str(planned)]) == 0
    assert (planned / "M300.kmz").read_bytes() == before


def test_dji_option_skips_a_uav_without_a_dji_camera_and_says_so(planned, capsys):
    """``export --dji`` with a UAV that has no DJI camera (Hand): the DJI UAVs' KMZ is written as before, Hand
    gets none, and one stderr line names --dji, Hand and why; exit 0."""
    before = (planned / "M300.kmz").read_bytes()
    capsys.readouterr()
    assert main(["export", str(planned), "--dji"]) == 0
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--dji" in err and "Hand (no DJI camera preset)" in err
    assert (planned / "M300.kmz").read_bytes() == before and not (planned / "Hand.kmz").exists()


def test_dji_option_on_orchards_writes_both_dji_kmz_and_names_the_vtol(tmp_path, capsys):
    """The README's scenario with ``plan --dji`` (it refused the run: "VTOL has no DJI camera"): M300.kmz and
    Mavic3M.kmz are written, and one stderr line says the VTOL (a multirotor with a Sony camera) was skipped."""
    from conftest import SCENARIOS

    out = tmp_path / "out"
    assert main(["plan", str(SCENARIOS / "orchards.yaml"), "--planner", "sdf", "--dji", "--no-recording",
                 "--no-pictures", "--out", str(out)]) == 0
    assert sorted(p.name for p in out.glob("*.kmz")) == ["M300.kmz", "Mavic3M.kmz"]
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith("note: --dji:") and "VTOL (no DJI camera preset)" in line
    assert "M300" not in line and "Mavic3M" not in line


def test_dji_option_skips_a_uav_faster_than_dji_waylines(tmp_path, capsys):
    """``plan --dji``: a Mavic 3M unmarked gets its KMZ; one with a max_speed above DJI's 15 m/s and one without a
    camera get none, both named, with why, in the one stderr line."""
    document = {"name": "fast", "origin": SCENARIO["origin"], "survey": SCENARIO["survey"],
                "uavs": [{"id": "M3M", "max_speed": 12.0, "camera": "mavic3m-rgb"},
                         {"id": "Fast", "max_speed": 18.0, "camera": "mavic3m-rgb"},
                         {"id": "Hand", "max_speed": 12.0, "altitude": 60.0, "scan_width": 30.0}],
                "regions": [{**r, "scan_speed": {"M3M": 8.0, "Fast": 8.0, "Hand": 8.0}} for r in SCENARIO["regions"]]}
    path = tmp_path / "fast.yaml"
    path.write_text(yaml.safe_dump(document))
    out = tmp_path / "out"
    assert main(["plan", "--no-pictures", str(path), "--planner", "sdf", "--no-recording", "--out", str(out),
                 "--dji"]) == 0
    flying = {u["id"] for u in json.loads((out / "plan.json").read_text())["uavs"] if u["order"]}
    assert {p.stem for p in out.glob("*.kmz")} == {"M3M"} & flying
    (line,) = capsys.readouterr().err.splitlines()
    assert "Fast (max_speed 18 m/s, above DJI's 15 m/s wayline limit)" in line
    assert "Hand (no DJI camera preset)" in line and "M3M" not in line


def test_dji_option_refuses_a_fleet_without_a_dji_uav(tmp_path, capsys):
    """``plan --dji`` on the mixed fleet (a fixed wing, a VTOL, two quadcopters without a camera): no UAV can
    have a KMZ, so one line naming --dji and every UAV with why, exit 2, nothing written."""
    from conftest import SCENARIOS

    out = tmp_path / "out"
    assert main(["plan", str(SCENARIOS / "mixed-fleet.yaml"), "--dji", "--out", str(out)]) == 2
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith("error: --dji: no UAV can fly a DJI wayline")
    assert "Wing (a fixed wing, not a multirotor)" in line and "VTOL (a VTOL, not a multirotor)" in line
    assert "Quad-A (no DJI camera preset)" in line and "Quad-B (no DJI camera preset)" in line
    assert not out.exists()


def test_dji_option_writes_a_kmz_for_every_uav(tmp_path):
    """``plan --dji`` writes the KMZ of a DJI UAV not marked ``format: dji`` (the Mavic 3M: drone 77, sub-type
    2, payload 68)."""
    document = {"name": "all", "origin": SCENARIO["origin"], "survey": SCENARIO["survey"],
                "uavs": [{"id": "M3M", "max_speed": 12.0, "camera": "mavic3m-rgb"}],
                "regions": [{**SCENARIO["regions"][0], "scan_speed": {"M3M": 8.0}}]}
    path = tmp_path / "all.yaml"
    path.write_text(yaml.safe_dump(document))
    out = tmp_path / "out"
    assert main(["plan", "--no-pictures", str(path), "--planner", "sdf", "--no-recording", "--out", str(out)]) == 0
    assert not (out / "M3M.kmz").exists()
    assert main(["plan", "--no-pictures", str(path), "--planner", "sdf", "--no-recording", "--out", str(out),
                 "--dji"]) == 0
    config = read_kmz(out / "M3M.kmz")[2].find("kml:Document/wpml:missionConfig", NS)
    assert [config.findtext(p, namespaces=NS) for p in ("wpml:droneInfo/wpml:droneEnumValue",
                                                        "wpml:droneInfo/wpml:droneSubEnumValue",
                                                        "wpml:payloadInfo/wpml:payloadEnumValue")] == ["77", "2", "68"]


SPEC = "https://developer.dji.com/doc/cloud-api-tutorial/en/api-reference/dji-wpml/"


def folder_of(root):
    """The ``kml:Document/kml:Folder`` of a template or a wayline."""
    return root.find("kml:Document/kml:Folder", NS)


def actions(root, func):
    """The ``actionActuatorFuncParam`` of every ``func`` action in a file."""
    return [a.find("wpml:actionActuatorFuncParam", NS) for a in root.iterfind(".//wpml:action", NS)
            if a.findtext("wpml:actionActuatorFunc", namespaces=NS) == func]


def test_mission_config_has_the_return_height(planned):
    """Both files' missionConfig hold ``wpml:globalRTHHeight`` (the return-to-home height, m; template-kml.html
    and waylines-wpml.html, ``<wpml:missionConfig>``): the highest waypoint, not below the UAV's altitude nor
    below takeOffSecurityHeight."""
    for root in read_kmz(planned / "M300.kmz")[1:]:
        config = root.find("kml:Document/wpml:missionConfig", NS)
        assert len(config.findall("wpml:globalRTHHeight", NS)) == 1
        heights = [float(m.findtext("wpml:height", namespaces=NS) or m.findtext("wpml:executeHeight",
                                                                                namespaces=NS))
                   for m in folder_of(root).findall("kml:Placemark", NS)]
        rth = float(config.findtext("wpml:globalRTHHeight", namespaces=NS))
        assert rth == pytest.approx(max(heights), abs=1e-3)
        assert rth >= float(config.findtext("wpml:takeOffSecurityHeight", namespaces=NS))


def test_heading_follows_the_wayline_with_a_heading_path_mode(planned):
    """``waypointHeadingParam`` (every wayline Placemark) and ``globalWaypointHeadingParam`` (the template's
    Folder) have ``waypointHeadingMode followWayline`` and the required ``waypointHeadingPathMode`` (common-element
    .html, ``<wpml:waypointHeadingParam> & <wpml:globalWaypointHeadingParam>``: clockwise, counterClockwise or
    followBadArc), here followBadArc, the shortest turn."""
    _, template, waylines = read_kmz(planned / "M300.kmz")
    params = [folder_of(template).find("wpml:globalWaypointHeadingParam", NS)]
    params += [m.find("wpml:waypointHeadingParam", NS) for m in folder_of(waylines).findall("kml:Placemark", NS)]
    assert len(params) > 2
    for param in params:
        assert param.findtext("wpml:waypointHeadingMode", namespaces=NS) == "followWayline"
        assert param.findtext("wpml:waypointHeadingPathMode", namespaces=NS) == "followBadArc"


def test_every_waypoint_sets_the_gimbal_pitch_as_usepointsetting_asks(planned):
    """With the template's ``gimbalPitchMode usePointSetting`` every template Placemark has
    ``wpml:gimbalPitchAngle`` (template-kml.html, Placemark: required when gimbalPitchMode is usePointSetting)
    and every wayline Placemark ``wpml:waypointGimbalHeadingParam`` with ``waypointGimbalPitchAngle``
    (waylines-wpml.html, Placemark): -90, straight down, the whole mission."""
    _, template, waylines = read_kmz(planned / "M300.kmz")
    assert folder_of(template).findtext("wpml:gimbalPitchMode", namespaces=NS) == "usePointSetting"
    marks = folder_of(template).findall("kml:Placemark", NS)
    assert marks and all(m.findtext("wpml:gimbalPitchAngle", namespaces=NS) == "-90" for m in marks)
    marks = folder_of(waylines).findall("kml:Placemark", NS)
    assert marks and all(m.findtext("wpml:waypointGimbalHeadingParam/wpml:waypointGimbalPitchAngle",
                                    namespaces=NS) == "-90" for m in marks)
    assert all(m.findtext("wpml:waypointGimbalHeadingParam/wpml:waypointGimbalYawAngle", namespaces=NS) == "0"
               for m in marks)


def test_template_has_a_payload_param_with_the_image_format(planned):
    """The template's Folder has ``wpml:payloadParam`` with ``payloadPositionIndex`` 0 (the main gimbal) and the
    required ``imageFormat`` (common-element.html, ``<wpml:payloadParam>``: wide, zoom, ir, narrow_band,
    visable), for the Zenmuse P1 its one visible-light lens ``visable``."""
    template = read_kmz(planned / "M300.kmz")[1]
    params = folder_of(template).findall("wpml:payloadParam", NS)
    assert len(params) == 1
    assert params[0].findtext("wpml:payloadPositionIndex", namespaces=NS) == "0"
    assert params[0].findtext("wpml:imageFormat", namespaces=NS) == "visable" and "visable" in WPML_LENSES


def test_gimbal_rotate_turns_the_yaw_relative_to_north(planned):
    """Every ``gimbalRotate`` has ``gimbalHeadingYawBase north``, the only value common-element.html gives
    (``<wpml:actionActuatorFuncParam>``, gimbalRotate: "north: relative to geographic north", for the M300 RTK,
    M350 RTK, M30/M30T and M3E/M3T/M3M), and its ``payloadPositionIndex``."""
    for root in read_kmz(planned / "M300.kmz")[1:]:
        params = actions(root, "gimbalRotate")
        assert len(params) == 2
        assert all(p.findtext("wpml:gimbalHeadingYawBase", namespaces=NS) == "north" for p in params)
        assert all(p.findtext("wpml:payloadPositionIndex", namespaces=NS) == "0" for p in params)


def test_take_photo_names_its_payload_lens_and_file_suffix(planned):
    """Every ``takePhoto`` has the parameters common-element.html requires (``<wpml:actionActuatorFuncParam>``,
    takePhoto): ``payloadPositionIndex`` 0, ``fileSuffix`` (here the region's id, A or B, appended to the photos'
    names), ``payloadLensIndex`` (the payloadParam's lens) and ``useGlobalPayloadLensIndex`` 1."""
    for root in read_kmz(planned / "M300.kmz")[1:]:
        params = actions(root, "takePhoto")
        assert sorted(p.findtext("wpml:fileSuffix", namespaces=NS) for p in params) == ["A", "B"]
        for p in params:
            assert p.findtext("wpml:payloadPositionIndex", namespaces=NS) == "0"
            assert p.findtext("wpml:payloadLensIndex", namespaces=NS) == "visable"
            assert p.findtext("wpml:useGlobalPayloadLensIndex", namespaces=NS) == "1"


def test_wayline_duration_is_its_time_at_the_written_speeds(planned):
    """The wayline's ``wpml:duration`` (waylines-wpml.html, Folder: the wayline's estimated time, s) is not 0:
    it is the time, worked out here from the file alone (pyproj's geodesic between the Placemarks and the
    takeOffRefPoint, executeHeight, waypointSpeed and globalTransitionalSpeed), from the take-off point through
    every waypoint and back."""
    from pyproj import Geod

    waylines = read_kmz(planned / "M300.kmz")[2]
    config = waylines.find("kml:Document/wpml:missionConfig", NS)
    lat0, lon0, _ = (float(v) for v in config.findtext("wpml:takeOffRefPoint", namespaces=NS).split(","))
    transit = float(config.findtext("wpml:globalTransitionalSpeed", namespaces=NS))
    marks = folder_of(waylines).findall("kml:Placemark", NS)
    lon, lat = zip(*[(float(v) for v in m.findtext("kml:Point/kml:coordinates", namespaces=NS).split(","))
                     for m in marks])
    z = [float(m.findtext("wpml:executeHeight", namespaces=NS)) for m in marks]
    v = [float(m.findtext("wpml:waypointSpeed", namespaces=NS)) for m in marks]
    geod = Geod(ellps="WGS84")
    flat = geod.inv(lon[:-1], lat[:-1], lon[1:], lat[1:])[2]
    expected = sum(((d ** 2 + (b - a) ** 2) ** 0.5) / s for d, a, b, s in zip(flat, z[:-1], z[1:], v[:-1]))
    expected += (geod.inv(lon0, lat0, lon[0], lat[0])[2] + geod.inv(lon[-1], lat[-1], lon0, lat0)[2]) / transit
    duration = float(folder_of(waylines).findtext("wpml:duration", namespaces=NS))
    assert duration > 0 and duration == pytest.approx(expected, rel=1e-3)


def test_the_waypoint_template_has_no_calibration_flight(planned):
    """``wpml:caliFlightEnable`` belongs to the mapping templates' elements (template-kml.html, mapping2d /
    mappingStrip, M300 RTK and M350 RTK only), not to a ``waypoint`` template's Folder: neither file has it."""
    for root in read_kmz(planned / "M300.kmz")[1:]:
        assert root.find(".//wpml:caliFlightEnable", NS) is None


def test_ellipsoid_heights_are_the_take_off_points_plus_the_relative_heights(planned):
    """``wpml:ellipsoidHeight`` is the waypoint's WGS-84 ellipsoid height and ``wpml:height`` its height in the
    template's heightMode (template-kml.html, Placemark); ``takeOffRefPoint`` is "latitude, longitude, ellipsoid
    height" (template-kml.html, missionConfig). With no geoid model offline the take-off point's ellipsoid height
    is the scenario's origin.alt (110 m) and a waypoint's 110 m plus its relative height, never the relative
    height alone; the module docstring says these are approximations."""
    from mission.formats import wpml

    template = read_kmz(planned / "M300.kmz")[1]
    config = template.find("kml:Document/wpml:missionConfig", NS)
    lat, lon, alt = (float(v) for v in config.findtext("wpml:takeOffRefPoint", namespaces=NS).split(","))
    assert (lat, lon, alt) == (pytest.approx(44.99, abs=1e-7), pytest.approx(4.87, abs=1e-7), 110.0)
    marks = folder_of(template).findall("kml:Placemark", NS)
    for mark in marks:
        height = float(mark.findtext("wpml:height", namespaces=NS))
        assert float(mark.findtext("wpml:ellipsoidHeight", namespaces=NS)) == pytest.approx(110.0 + height,
                                                                                          abs=1e-3)
    assert "approximation" in wpml.__doc__ and "geoid" in wpml.__doc__


@pytest.mark.parametrize("camera, enums, lens", [("mavic3e", ["77", "0", "66"], "wide"),
                                                 ("mavic3t", ["77", "1", "67"], "wide"),
                                                 ("m30", ["67", "0", "52"], "wide"),
                                                 ("m30t", ["67", "1", "53"], "wide")])
def test_the_new_dji_presets_write_their_own_drone_and_payload(tmp_path, camera, enums, lens):
    """A ``format: dji`` UAV with the Mavic 3E, Mavic 3T, Matrice 30 or 30T preset writes its drone type,
    sub-type and payload as DJI Cloud API's product support page lists them (an M3E is 77-0 with payload 66,
    never the M3M's 77-2-68) in both files, and its wide lens as the payloadParam's imageFormat."""
    document = {"name": "m3", "origin": SCENARIO["origin"], "survey": SCENARIO["survey"],
                "uavs": [{"id": "D", "max_speed": 12.0, "camera": camera, "format": "dji"}],
                "regions": [{**SCENARIO["regions"][0], "scan_speed": {"D": 4.0}}]}  # under the M30's 4.5 m/s cap
    path = tmp_path / "m3.yaml"
    path.write_text(yaml.safe_dump(document))
    out = tmp_path / "out"
    assert main(["plan", "--no-pictures", str(path), "--planner", "sdf", "--no-recording", "--out", str(out)]) == 0
    _, template, waylines = read_kmz(out / "D.kmz")
    for root in (template, waylines):
        config = root.find("kml:Document/wpml:missionConfig", NS)
        assert [config.findtext(p, namespaces=NS) for p in ("wpml:droneInfo/wpml:droneEnumValue",
                                                            "wpml:droneInfo/wpml:droneSubEnumValue",
                                                            "wpml:payloadInfo/wpml:payloadEnumValue")] == enums
    assert folder_of(template).findtext("wpml:payloadParam/wpml:imageFormat", namespaces=NS) == lens
