"""``fly DIR`` uploads what the folder's mission files hold: a hand-edited ``.waypoints`` that the plan no longer
gives is refused before any vehicle is contacted."""

import yaml
from conftest import ROOT

from mission.cli.main import main

SCENARIO = ROOT / "tests" / "data" / "fly_small.yaml"


def test_fly_refuses_a_waypoints_file_the_plan_does_not_give(tmp_path, capsys):
    """One altitude changed by hand in one vehicle's file: exit 2, one line naming the file and its line, no
    flight.json (no link was opened: the vehicle's address is nothing that listens)."""
    out = tmp_path / "out"
    assert main(["plan", str(SCENARIO), "--out", str(out), "--no-pictures", "--no-recording"]) == 0
    capsys.readouterr()
    path = sorted(out.glob("*.waypoints"))[0]
    lines = path.read_text().splitlines()
    row = next(k for k, line in enumerate(lines) if k >= 2 and line.split("\t")[3] == "16")  # a NAV_WAYPOINT
    fields = lines[row].split("\t")
    fields[10] = f"{float(fields[10]) + 25:.6f}"  # its altitude
    lines[row] = "\t".join(fields)
    path.write_text("\n".join(lines) + "\n")
    uav = path.stem
    assert main(["fly", str(out), "--vehicle", f"{uav}=tcp:127.0.0.1:9", "--yes"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and path.name in err and f"line {row + 1}" in err
    assert not (out / "flight.json").exists()


def test_leave_airborne_reaches_the_executor(tmp_path, capsys, monkeypatch):
    """``fly --leave-airborne`` is the executor's ``Options.leave_airborne`` (end without waiting for vehicles
    marked out that are still in the air); without it ``fly`` waits for them."""
    import mission.fly.executor as executor

    seen = []

    def fake_fly(scenario, document, missions, endpoints, options, **kwargs):
        seen.append(options.leave_airborne)
        raise SystemExit(0)  # stop before any link: only the options are looked at

    monkeypatch.setattr(executor, "fly", fake_fly)
    out = tmp_path / "out"
    assert main(["plan", str(SCENARIO), "--out", str(out), "--no-pictures", "--no-recording"]) == 0
    for extra in ([], ["--leave-airborne"]):
        try:
            main(["fly", str(out), "--vehicle", "A=tcp:127.0.0.1:9", "--yes", *extra])
        except SystemExit:
            pass
    assert seen == [False, True]


def test_swap_margin_reaches_the_executor(tmp_path, capsys, monkeypatch):
    """``fly --swap-margin S`` is the executor's ``Options.swap_margin_s`` (how long a vehicle powered off for its
    battery swap may take to come back); without it the executor's default holds."""
    import mission.fly.executor as executor

    seen = []

    def fake_fly(scenario, document, missions, endpoints, options, **kwargs):
        seen.append(options.swap_margin_s)
        raise SystemExit(0)

    monkeypatch.setattr(executor, "fly", fake_fly)
    document = yaml.safe_load(SCENARIO.read_text())
    document["uavs"][0]["endurance"] = 300.0  # A flies sorties: --swap-margin times its battery swaps
    path = tmp_path / "sorties.yaml"
    path.write_text(yaml.safe_dump(document))
    out = tmp_path / "out"
    assert main(["plan", str(path), "--out", str(out), "--no-pictures", "--no-recording"]) == 0
    for extra in ([], ["--swap-margin", "45"]):
        try:
            main(["fly", str(out), "--vehicle", "A=tcp:127.0.0.1:9", "--yes", *extra])
        except SystemExit:
            pass
    assert seen == [executor.Options().swap_margin_s, 45.0]


def test_fly_refuses_a_users_flight_json_before_any_vehicle_is_contacted(tmp_path, capsys, monkeypatch):
    """A user's own ``flight.json`` (or ``refly/plan.json`` with ``--refly``) in DIR, the names ``fly`` writes
    after the flight: exit 2 in one line naming it, before any link is opened or log created (once, ``fly`` flew
    the vehicles and refused only then), and the user's file is as it was."""
    import mission.fly.executor as executor

    flown = []
    monkeypatch.setattr(executor, "fly", lambda *a, **k: flown.append(1))
    out = tmp_path / "out"
    assert main(["plan", str(SCENARIO), "--out", str(out), "--no-pictures", "--no-recording"]) == 0
    capsys.readouterr()
    (out / "refly").mkdir()
    for name, extra in (("flight.json", []), ("refly/plan.json", ["--refly"])):
        before = sorted(p.name for p in out.iterdir())
        (out / name).write_text("mine\n")
        assert main(["fly", str(out), "--vehicle", "A=tcp:127.0.0.1:9", "--yes", *extra]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and name.split("/")[-1] in err[0] and "not written by this tool" in err[0], err
        assert (out / name).read_text() == "mine\n" and not flown
        assert not list(out.glob("*.tlog")) and not (out / "flight.rrd").exists()
        (out / name).unlink()
        assert sorted(p.name for p in out.iterdir()) == before
