"""Every benchmark by the name ``python -m mission bench NAME`` runs it with."""

from __future__ import annotations

from bench.experiment import Experiment


def _experiments() -> dict[str, Experiment]:
    from bench import (
        appa_runtime,
        flight_costs,
        limits,
        milp_optimality,
        mtsplib,
        peers,
        recording,
        scale,
        sim_runtime,
        sitl_flights,
        sorties,
        startup,
        sweeps,
        terrain,
        viewer,
        wind,
    )
    from bench.paper import experiments as paper

    return {"appa": appa_runtime.EXPERIMENT, "flight-costs": flight_costs.EXPERIMENT,
            "milp": milp_optimality.EXPERIMENT, "mtsplib": mtsplib.EXPERIMENT, "peers": peers.EXPERIMENT,
            "recording": recording.EXPERIMENT, "limits": limits.EXPERIMENT, "scale": scale.EXPERIMENT,
            "sim": sim_runtime.EXPERIMENT, "sitl": sitl_flights.EXPERIMENT,
            "sorties": sorties.EXPERIMENT, "startup": startup.EXPERIMENT,
            "sweeps": sweeps.EXPERIMENT, "terrain": terrain.EXPERIMENT, "viewer": viewer.EXPERIMENT,
            "wind": wind.EXPERIMENT,
            **paper.EXPERIMENTS}


EXPERIMENTS: dict[str, Experiment] = _experiments()
