"""``python -m mission generate``: write a random scenario to stdout, or with ``--out`` to a file (with
``--terrain``, beside its synthetic elevation model)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from mission.cli.options import finite, seed, uninterrupted
from mission.errors import MissionError, OptionError, ScenarioError
from planner.instances import InstanceSpec


def add_generate_parser(verbs) -> None:
    from mission.model.choices import FIELD_AREA_RANGE, FIELD_GAP
    from mission.model.choices import FIELD_KINDS as KINDS
    from mission.model.limits import MAX_REGIONS, MAX_UAVS

    defaults = InstanceSpec(regions=1, uavs=1)
    low, high = (a / 1e4 for a in FIELD_AREA_RANGE)
    p = verbs.add_parser("generate", help="write a random scenario (paper Sect. 5.1, or field outlines) to stdout",
                         description="Draw a random instance as in the paper's Sect. 5.1: UUniFast areas, uniform "
                                     "centres in a square field, drag factors uniform in [d - delta, d + delta]. "
                                     "With --shapes, the regions are field outlines (polygons, some with holes) "
                                     f"of {low:g}-{high:g} ha placed without overlaps around the base; the fleet "
                                     "and drag factors are drawn as in the paper.")
    p.add_argument("--regions", type=int, required=True, help=f"number of regions m (at most {MAX_REGIONS})")
    p.add_argument("--uavs", type=int, required=True, help=f"number of UAVs n (at most {MAX_UAVS})")
    p.add_argument("--shapes", nargs="*", choices=KINDS, default=None, metavar="KIND",
                   help=f"draw field outlines of these kinds, all of them without a list ({', '.join(KINDS)}: "
                        "convex quadrilateral, L, U, with a pond, curved terrace, comb with two holes); every kind "
                        "appears when there are at least as many regions as kinds")
    p.add_argument("--area-range", type=finite, nargs=2, default=None, metavar=("LO", "HI"),
                   help=f"with --shapes: field area range, ha (default {low:g} {high:g})")
    p.add_argument("--gap", type=finite, default=None, metavar="M",
                   help=f"with --shapes: clearance between fields and from the base, m (default {FIELD_GAP:g})")
    p.add_argument("--area-ratio", type=finite, default=None, metavar="U",
                   help=f"system area ratio u: total region area / field area (default {defaults.area_ratio}; "
                        "not with --shapes)")
    p.add_argument("--drag", type=finite, default=defaults.drag, metavar="D",
                   help=f"system drag factor d: mean V_ij / Vmax_i (default {defaults.drag})")
    p.add_argument("--seed", type=seed, default=0, help="random seed (default 0)")
    p.add_argument("--field-size", type=finite, default=None, metavar="M",
                   help=f"side of the square field, m, base at its centre (default {defaults.field_size:g}; with "
                        "--shapes: room for 8 times the fields' expected total area, at least 2000)")
    p.add_argument("--speed-range", type=finite, nargs=2, default=defaults.speed_range, metavar=("LO", "HI"),
                   help="UAV max speed range, m/s (default %(default)s)")
    p.add_argument("--width-range", type=finite, nargs=2, default=defaults.width_range, metavar=("LO", "HI"),
                   help="UAV scan width range, m (default %(default)s)")
    p.add_argument("--altitude-range", type=finite, nargs=2, default=defaults.altitude_range,
                   metavar=("LO", "HI"), help="UAV altitude range, m (default %(default)s)")
    p.add_argument("--unscannable", type=finite, default=0.0, metavar="F",
                   help="fraction of (UAV, region) pairs with V_ij = 0; each region keeps one UAV (default 0)")
    p.add_argument("--origin", type=geodetic, default=None, metavar="LAT,LON[,ALT]",
                   help="the geodetic position of the local frame's (0, 0): degrees and metres above the ellipsoid; "
                        "with it, plans of the scenario export autopilot files (default: none)")
    p.add_argument("--out", type=scenario_path, default=None, metavar="FILE.yaml",
                   help="write the scenario to this file instead of stdout (its folder is created; a file there is "
                        "replaced only if this tool wrote it, and the folder's manifest records what it wrote)")
    p.add_argument("--terrain", action="store_true",
                   help="with --out FILE.yaml and --origin: also write a synthetic hilly elevation model FILE.tif "
                        "beside it (GeoTIFF, EPSG:4326, 10 m samples, rolling hills of about 80 m on a 1-3 %% "
                        "regional slope, no slope over 20 %%, the ground at (0, 0) at the origin's ALT, covering "
                        "every region and the base with 500 m to spare) and put terrain: {dem: FILE.tif, follow: "
                        "true} into the scenario; without --origin it is refused (the hills need a place)")
    p.add_argument("--name", default=None,
                   help="scenario name (default gen-m<M>-n<N>-s<SEED>, with --shapes fields-m<M>-n<N>-s<SEED>)")
    p.set_defaults(run=run_generate)


def scenario_path(text: str) -> Path:
    """``--out``: a scenario file name ending in ``.yaml`` or ``.yml``."""
    path = Path(text)
    if path.suffix.lower() not in (".yaml", ".yml") or not path.stem:
        raise argparse.ArgumentTypeError(f"expected a FILE.yaml or FILE.yml, got {text!r}")
    return path


def geodetic(text: str) -> tuple[float, float, float]:
    """``LAT,LON[,ALT]``: degrees within [-90, 90] and [-180, 180], metres within a scenario's ``origin.alt``
    bounds (default 0)."""
    from mission.model.limits import MAX_ALTITUDE, MAX_ORIGIN_ALT

    parts = text.split(",")
    if len(parts) not in (2, 3):
        raise argparse.ArgumentTypeError(f"expected LAT,LON or LAT,LON,ALT, got {text!r}")
    lat, lon, alt = (finite(v) for v in (*parts, "0")[:3])
    for name, value, low, high in (("latitude", lat, -90, 90), ("longitude", lon, -180, 180),
                                   ("altitude", alt, -MAX_ALTITUDE, MAX_ORIGIN_ALT)):
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"{name} {value:g} outside [{low:g}, {high:g}]")
    return lat, lon, alt


def run_generate(args) -> int:
    with uninterrupted():
        import numpy as np

        from mission.inputs.files import load_yaml
        from mission.inputs.generate import FieldSpec, GenerateError, check_counts, field_scenario_yaml, scenario_yaml
        from mission.inputs.scenario_file import parse_scenario
        from mission.model.limits import MAX_INPUT_BYTES
        from planner.instances import random_instance

    shaped = args.shapes is not None
    if not shaped:
        for option, value in (("--area-range", args.area_range), ("--gap", args.gap)):
            if value is not None:
                raise OptionError("generate", f"{option}: only with --shapes")
    elif args.area_ratio is not None:
        raise OptionError("generate", "--area-ratio: with --shapes the field areas come from --area-range")
    if args.terrain and args.out is None:
        raise OptionError("generate", "--terrain: needs --out FILE.yaml (the elevation model is written beside it)")
    if args.terrain and args.origin is None:
        raise OptionError("generate", "--terrain: needs --origin LAT,LON[,ALT] (where the hills lie, and the "
                                      "ground's height at (0, 0))")
    dem = f"{args.out.stem}.tif" if args.terrain else None
    defaults = InstanceSpec(regions=1, uavs=1)
    try:  # the options checked together (counts, ranges)
        check_counts(args.regions, args.uavs)
        spec = InstanceSpec(regions=args.regions, uavs=args.uavs,
                            area_ratio=defaults.area_ratio if args.area_ratio is None else args.area_ratio,
                            drag=args.drag,
                            field_size=defaults.field_size if args.field_size is None else args.field_size,
                            speed_range=tuple(args.speed_range), width_range=tuple(args.width_range),
                            altitude_range=tuple(args.altitude_range), unscannable=args.unscannable)
        fields = None
        if shaped:
            area_range = FieldSpec().area_range if args.area_range is None else tuple(a * 1e4 for a in args.area_range)
            fields = FieldSpec(kinds=tuple(dict.fromkeys(args.shapes)) or FieldSpec().kinds, area_range=area_range,
                               gap=FieldSpec().gap if args.gap is None else args.gap, field_size=args.field_size)
    except ValueError as exc:
        raise OptionError("generate", str(exc)) from None
    rng = np.random.default_rng(args.seed)
    try:
        if fields is not None:
            name = args.name or f"fields-m{args.regions}-n{args.uavs}-s{args.seed}"
            text = field_scenario_yaml(spec, fields, rng, name, args.origin, terrain=dem)
        else:
            name = args.name or f"gen-m{args.regions}-n{args.uavs}-s{args.seed}"
            text = scenario_yaml(random_instance(spec, rng), name, args.origin, terrain=dem)
    except GenerateError as exc:  # no room for the fields
        raise OptionError("generate", str(exc)) from None
    if len(text.encode()) > MAX_INPUT_BYTES:
        raise MissionError(f"generate: --regions: the scenario would be {len(text.encode()) / 1e6:.1f} MB, larger "
                           f"than the {MAX_INPUT_BYTES / 1e6:g} MB a scenario file may be (fewer regions or UAVs)")
    document = load_yaml(text, "<generated>")
    if dem is not None:  # the DEM is not written yet: the rest is checked here, the DEM is read back below
        document = {k: v for k, v in document.items() if k != "terrain"}
    try:  # what is written is what `plan` reads
        scenario = parse_scenario(document, f"{name}.yaml")
    except ScenarioError as exc:
        raise OptionError("generate", f"these options give a scenario `plan` would refuse: {exc}") from None
    if args.out is None:
        sys.stdout.write(text)
        return 0
    write_scenario(args.out, text, dem, scenario, args.origin, args.seed)
    return 0


def write_scenario(out: Path, text: str, dem: str | None, scenario, origin, seed: int) -> None:
    """Write ``text`` to ``out`` and, with ``dem``, the synthetic DEM over ``scenario`` (read back and checked to
    cover every region and the base) beside it: staged and renamed into place together, recorded in the
    folder's manifest; nothing is written if any of it fails."""
    from mission.formats.output import no_file, refuse_foreign, staged_directory, write_checked

    folder = out.parent
    names = [out.name] + ([dem] if dem is not None else [])
    refuse_foreign(folder, names)  # before the DEM's work
    grid = None
    if dem is not None:
        from mission.inputs.generate import terrain_grid

        grid = terrain_grid(scenario, origin, seed)
    with staged_directory(folder, replaces=no_file) as staging:
        write_checked(staging / out.name, text.encode("utf-8"))
        if grid is not None:
            check_dem(staging / dem, grid, scenario, origin)


def check_dem(path: Path, grid, scenario, origin) -> None:
    """Write ``grid`` to ``path`` and read it back: it must give a height at every region vertex and the base."""
    import numpy as np

    from mission.formats.output import write_checked
    from mission.inputs.dem import MAX_ELEVATION, MIN_ELEVATION, DemError, geotiff_bytes, read_dem
    from mission.model.geodesy import Origin
    from mission.model.terrain import Terrain

    write_checked(path, geotiff_bytes(grid, path))
    try:
        dem = read_dem(path)
    except DemError as exc:  # hills round an origin altitude near the ends of the heights a DEM may have
        raise MissionError(f"generate: --terrain: the hills round --origin's altitude {origin[2]:g} m would leave "
                           f"{MIN_ELEVATION:g} to {MAX_ELEVATION:g} m AMSL, the heights an elevation model may have "
                           f"({exc.path.name}): give an altitude nearer sea level") from None
    terrain = Terrain(dem, Origin(*origin))
    points = np.array([scenario.base] + [xy for r in scenario.regions for xy in r.polygon.exterior.coords])
    if not np.isfinite(terrain.height(points[:, 0], points[:, 1])).all():
        raise MissionError(f"generate: {path.name}: the elevation model does not cover the scenario (a bug)")
