"""The recording of a plan flown in sorties: its makespans are ``plan.json``'s, counted to the last landing and
labelled so, and every recording ``plan`` and ``simulate`` write of it passes ``rerun rrd verify``."""

from __future__ import annotations

import json
import re
import shutil

import pyarrow as pa
import pytest
import yaml
from conftest import ROOT
from rerun.chunk import RrdReader
from rrd import assert_verifies

from mission.cli.main import main
from viz.timeline import TIMELINE

SCENARIO = ROOT / "tests" / "data" / "sorties" / "two-uavs.yaml"


@pytest.fixture(scope="module")
def sorties(tmp_path_factory):
    """``plan --planner appa`` of the two-UAV scenario with Quad on 700 s batteries (100 s reserve): three
    sorties, so its last landing (the makespan) comes about 100 s after its last sweep. Its folder (read it
    only)."""
    folder = tmp_path_factory.mktemp("sorties")
    document = yaml.safe_load(SCENARIO.read_text())
    document["uavs"][0].update(endurance=700, reserve=100, swap_time=60)
    path = folder / "two-uavs.yaml"
    path.write_text(yaml.safe_dump(document, sort_keys=False))
    out = folder / "out"
    assert main(["plan", "--no-pictures", str(path), "--planner", "appa", "--out", str(out)]) == 0
    return out


def rows(path, entity: str, component: str) -> list[tuple[float | None, object]]:
    """``(sim_time s or None if static, value)`` of every row of one component of one entity of a recording."""
    found = []
    for chunk in RrdReader(path).stream():
        if chunk.entity_path.lstrip("/") != entity:
            continue
        batch = chunk.to_record_batch()
        if component not in batch.schema.names:
            continue
        times = (batch.column(TIMELINE).cast(pa.int64()).to_numpy() / 1e9 if TIMELINE in batch.schema.names
                 else [None] * batch.num_rows)
        found += [(None if t is None else float(t), value[0])
                  for t, value in zip(times, batch.column(component).to_pylist())]
    return found


def summary_makespans(path) -> tuple[str, float, float]:
    """The recording summary's makespan line: its label and its model and simulated makespans, s."""
    (_, text), = rows(path, "summary", "TextDocument:text")
    line = next(line for line in text.splitlines() if line.startswith("**makespan**"))
    found = re.fullmatch(r"\*\*makespan\*\* to (.+): model ([\d.]+) s \(.*\), simulated ([\d.]+) s \(.*\)", line)
    assert found is not None, line
    return found[1], float(found[2]), float(found[3])


def test_the_summary_gives_plan_jsons_makespans_to_the_last_landing(sorties):
    """The recording's summary says its makespans run to the last landing, and they are plan.json's
    ``makespan_s`` and ``sim.makespan_s`` (the last landing), not the last sweep point (``sim.uavs[].finish_s``,
    about 100 s earlier); its table heads the model's per-UAV finish as the landing."""
    document = json.loads((sorties / "plan.json").read_text())
    assert document["objective"] == "landed"
    label, model, simulated = summary_makespans(sorties / "recording.rrd")
    assert label == "the last landing"
    assert model == pytest.approx(document["makespan_s"], abs=0.05)
    assert simulated == pytest.approx(document["sim"]["makespan_s"], abs=0.05)
    last_sweep = max(u["finish_s"] for u in document["sim"]["uavs"])
    assert simulated - last_sweep > 50.0
    (_, text), = rows(sorties / "recording.rrd", "summary", "TextDocument:text")
    assert "| UAV | order | model landing s |" in text
    assert "to the end of the last scan" not in text  # the footnote counts to the landing too


def test_the_events_log_the_makespan_at_the_last_landing(sorties):
    """The events log's makespan line says the last UAV has landed, at plan.json's ``sim.makespan_s``."""
    document = json.loads((sorties / "plan.json").read_text())
    events = {text: t for t, text in rows(sorties / "recording.rrd", "events", "TextLog:text")}
    assert "makespan: the last region is scanned" not in events
    assert events["makespan: the last UAV has landed"] == pytest.approx(document["sim"]["makespan_s"], abs=1e-3)


def test_sorties_recordings_verify_as_planned_and_as_simulate_rewrites_them(sorties, tmp_path):
    """``rerun rrd verify`` accepts the sorties recording ``plan`` writes, and the ones ``simulate DIR`` and
    ``simulate DIR --wind 5,270`` write over it; each rewritten summary holds the new plan.json's simulated
    makespan (in the wind, later than in calm air)."""
    out = tmp_path / "out"
    shutil.copytree(sorties, out)
    assert_verifies(out / "recording.rrd")
    calm = None
    for wind in ([], ["--wind", "5,270"]):
        assert main(["simulate", str(out), "--no-pictures", *wind]) == 0
        assert_verifies(out / "recording.rrd")
        simulated = json.loads((out / "plan.json").read_text())["sim"]["makespan_s"]
        label, _, recorded = summary_makespans(out / "recording.rrd")
        assert label == "the last landing" and recorded == pytest.approx(simulated, abs=0.05)
        calm = simulated if calm is None else calm
    assert simulated > calm
