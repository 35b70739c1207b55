"""The console's plan table says which figure it prints: with sorties, the planner's sortie model and the
missions cut at whole sweep lines are two labelled numbers, not one number that disagrees with plan.json."""

from mission.cli.report import plan_table, sim_table
from mission.formats.plan_file import PlanFile


def _document(**extra) -> dict:
    document = {"scenario": "s", "planner": "best", "seed": 0, "runtime_s": 1.0, "status": "feasible",
                "costs": "flight", "objective": "landed", "makespan_s": 1815.5,
                "cost_rounds": {"rounds": 2, "chosen_round": 2, "predicted_s": [1500.0, 1570.0],
                                "flown_s": [1600.0, 1576.9]},
                "uavs": [{"id": "Q", "order": ["F"], "finish_s": 1815.5,
                          "sorties": [{"regions": ["F#1"], "lines": [[0, 9]], "takeoff_s": 0.0, "landed_s": 900.0,
                                       "flight_s": 900.0}]}]}
    document.update(extra)
    return document


def test_with_sorties_both_the_sortie_model_and_the_cut_missions_are_printed_and_labelled():
    """The numbers the issue found disagreeing (cost_rounds.flown_s 1576.9 s, makespan_s 1815.5 s) both appear,
    each with what it is, and the headline says it is the last landing."""
    text = plan_table(_document())
    assert "1815.5 s predicted" in text and "until every UAV landed" in text
    assert "sortie model, cutting fields anywhere: 1576.9 s" in text
    assert "whole sweep lines, as flown: 1815.5 s" in text


def test_without_sorties_there_is_one_makespan_line():
    """A plan without batteries has one number: no sortie line."""
    document = _document()
    document["uavs"][0].pop("sorties")
    assert "sortie model" not in plan_table(document)


def _simulated(**extra) -> dict:
    sim = {"makespan_s": 1830.0, "coverage": {"F": 0.995}, "coverage_min": 0.98, "under_covered": [],
           "uavs": [{"id": "Q", "takeoff_s": 0.0, "finish_s": 1700.0, "landed_s": 1830.0, "distance_m": 12345.6,
                     "regions": [{"id": "F", "enter_s": 60.0, "leave_s": 1690.0}],
                     "sorties": [{"takeoff_s": 0.0, "landed_s": 900.0, "flight_s": 900.0, "reserve_s": 120.0},
                                 {"takeoff_s": 1000.0, "landed_s": 1830.0, "flight_s": 830.0, "reserve_s": None}]}]}
    sim.update(extra)
    return _document(sim=sim,
                     regions=[{"id": "F", "uav": "Q", "sweep_angle_deg": 12.5, "turns": 8, "sweep_length_m": 4321.0}])


def test_a_plan_file_and_its_document_print_the_same_tables():
    """The tables read the typed plan.json (PlanFile); a document (what simulate still hands in) is read through
    PlanFile.from_document and prints the very same text, the region table, sim rows and sorties included."""
    document = _simulated()
    plan = PlanFile.from_document(document)
    assert plan_table(plan) == plan_table(document)
    assert "sweep angle [deg]" in plan_table(plan) and "12.5" in plan_table(plan)
    text = sim_table(plan)
    assert text == sim_table(document)
    assert "coverage: every region >= 98% (lowest 99.50%)" in text
    assert "sorties Q: 0.0-15.0 min (15.0 min, 2.0 left); 16.7-30.5 min (13.8 min)" in text
    assert "+0.8%" in text  # the landed objective: the landing at 1830 s against 1815.5 s predicted


def test_an_under_covered_region_is_named():
    """A region below the threshold is named with its coverage, from the typed plan."""
    document = _simulated(coverage={"F": 0.912}, under_covered=["F"])
    assert "coverage FAILED: F 91.2% (below 98%)" in sim_table(PlanFile.from_document(document))


def test_a_plan_over_its_time_limit_says_where_the_time_went():
    """``plan`` prints a note when planning took longer than ``--time-limit`` allows (5 % + 0.5 s), naming the
    costs' build, the exact timing and the search with their seconds; within the tolerance, or without a limit,
    nothing."""
    from types import SimpleNamespace

    from mission.cli.plan import time_limit_note
    from mission.pipeline import CostRounds

    def result(runtime):
        return SimpleNamespace(plan=SimpleNamespace(runtime=runtime),
                               scenario=SimpleNamespace(regions=[0] * 300, uavs=[0] * 20, windy=False),
                               rounds=CostRounds((1.0,), (1.0,), 0, costs_s=1.2, search_s=2.0, timing_s=14.8))

    assert time_limit_note(result(10.9), 10.0) is None  # within 1.05 x 10 + 0.5
    assert time_limit_note(result(18.0), None) is None
    note = time_limit_note(result(18.0), 10.0)
    assert note.startswith("note: --time-limit 10 s: planning took 18.0 s")
    assert "300 fields for 20 UAVs took 1.2 s" in note and "exactly 14.8 s" in note and "search 2.0 s" in note


def test_a_plan_whose_direction_search_was_coarsened_says_so_within_its_limit_or_not():
    """When the direction search was made cheaper to fit the limit, ``plan``'s note says how (and what the full
    search does) whether or not the limit was kept; at the full search and within the limit, no note."""
    from types import SimpleNamespace

    from mission.cli.plan import time_limit_note
    from mission.pipeline import CostRounds
    from mission.stages.direction_search import FULL_SEARCH, DirectionSearch

    def result(runtime, search):
        return SimpleNamespace(plan=SimpleNamespace(runtime=runtime),
                               scenario=SimpleNamespace(regions=[0] * 1000, uavs=[0] * 50, windy=False),
                               rounds=CostRounds((1.0,), (1.0,), 0, costs_s=15.0, search_s=12.0, timing_s=25.0,
                                                 search=search))

    assert time_limit_note(result(59.0, FULL_SEARCH), 60.0) is None
    kept = time_limit_note(result(59.0, DirectionSearch(0, 8)), 60.0)
    assert kept == ("note: --time-limit 60 s: the sweep direction search tried only the 8 candidate directions of "
                    "lowest bound and refined 0 of its best candidate directions (2 and every candidate without a "
                    "limit) to time 1000 fields' sweeps exactly in it")
    one = time_limit_note(result(59.0, DirectionSearch(0, 1, 2)), 60.0)
    assert ("search tried only the candidate direction of lowest bound (every candidate and 2 of the best refined "
            "without a limit), timing only 2 flying orders") in one
    assert "timing only 2 flying orders of each field" in one
    over = time_limit_note(result(70.0, DirectionSearch(1)), 60.0)
    assert over.startswith("note: --time-limit 60 s: planning took 70.0 s") and "search refined 1 of its best" in over
