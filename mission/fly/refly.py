"""``fly --refly``: a scenario and plan of the gaps the flown tracks left, written as ``plan`` writes its own.

The gaps of an under-covered region are its polygon minus the camera footprints of every flown track (strips
too thin to fly left out, :func:`sim.coverage.unseen_parts`); each becomes a region ``<id>~gapN`` of a new scenario
``DIR/refly/refly.yaml`` (the flown scenario written back whole, :func:`~mission.inputs.scenario_file.scenario_yaml`,
with the gaps as its regions: the same origin, base, fleet with its cameras, batteries and formats, scan speeds),
planned by the library pipeline (:func:`mission.pipeline.plan_mission`) and written as ``plan`` writes its folder
(:func:`mission.plan_folder.write_plan_folder`), so ``python -m mission fly DIR/refly`` flies it.
"""

from __future__ import annotations

from pathlib import Path

import shapely

from sim.coverage import footprints, unseen_parts

#: gap pieces smaller than this, m^2, are not worth a flight
MIN_GAP_M2 = 1.0


def gap_regions(scenario, tracks, under_covered) -> list[dict]:
    """Scenario ``regions:`` entries (local m) of the parts of ``under_covered`` no flown track saw."""
    widths = {u.id: u.scan_width for u in scenario.uavs}
    swaths = [s for uid, track in tracks.items() for s in footprints(track, widths[uid])]
    seen = [shapely.union_all(swaths)] if swaths else []  # once, for every region
    entries = []
    for region in scenario.regions:
        if region.id not in under_covered:
            continue
        gaps = unseen_parts(region.polygon, seen, min(widths[u] for u in region.scan_speed))
        parts = [p for p in (shapely.simplify(g, 0.05) for g in gaps) if p.geom_type == "Polygon"
                 and p.area >= MIN_GAP_M2]
        for k, part in enumerate(parts):
            entry = {"id": f"{region.id}~gap{k + 1}",
                     "polygon": [[round(x, 2), round(y, 2)] for x, y in part.exterior.coords[:-1]],
                     "scan_speed": dict(region.scan_speed)}
            holes = [[[round(x, 2), round(y, 2)] for x, y in ring.coords[:-1]] for ring in part.interiors]
            if holes:
                entry["holes"] = holes
            entries.append(entry)
    return entries


def refly_scenario(scenario, regions: list[dict]) -> dict:
    """The scenario document of the gaps: ``scenario`` written back whole, named ``<name>-refly``, with
    ``regions`` as its regions."""
    from mission.inputs.scenario_file import scenario_document

    return {**scenario_document(scenario), "name": f"{scenario.name}-refly", "regions": regions}


def write_refly(folder: Path, scenario, result, options, *, pictures: bool = True) -> list[Path]:
    """Write ``folder/refly.yaml`` and its plan into ``folder`` (plan.json, mission files, the pictures if
    ``pictures``; no recording), planned by ``options.planner`` with ``options.seed`` (under ``plan``'s default
    time limit for a large survey); the files written."""
    from mission.fly.recovery import plan_again
    from mission.formats.output import staged_directory
    from mission.inputs.scenario_file import document_yaml, load_scenario
    from mission.plan_folder import write_plan_folder

    regions = gap_regions(scenario, result.tracks, result.document["under_covered"])
    if not regions:
        return []
    path = folder / "refly.yaml"
    with staged_directory(folder) as staging:
        (staging / path.name).write_text("# the gaps left by `python -m mission fly`: fly them with `python -m "
                                         f"mission fly {folder}`\n"
                                         + document_yaml(refly_scenario(scenario, regions)), encoding="utf-8")
    gaps = load_scenario(path)
    planned = plan_again(gaps, options)
    written = write_plan_folder(folder, planned, recording=False, pictures=pictures)
    return [path, written.plan]
