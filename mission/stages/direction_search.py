"""How much of the sweep direction search a field's exact patterns run: all of it without a time limit, coarser
step by step when a time limit cannot afford the exact timing of every field otherwise
(:meth:`mission.stages.costs.FlightCosts.coarser`)."""

from __future__ import annotations

from dataclasses import dataclass

from mission.stages.sweeps import REFINE

#: the candidate directions of lowest lower bound the coarser searches try, none refined, step by step (over 450
#: fields of a generated 1000-field survey, a field's exact patterns in 0.35, 0.27 and 0.22 of the full search's time,
#: the sweeps 0.68, 1.27 and 2.51 % slower; with one candidate 0.20 and 4.1 %, not worth it)
CANDIDATE_STEPS = (8, 4, 2)
#: the candidates of the cheapest searches :meth:`DirectionSearch.coarser` comes to
COARSEST_CANDIDATES = CANDIDATE_STEPS[-1]
#: the flying orders the cheapest search times per field: one and the same path backwards
#: (:func:`mission.stages.patterns.order_and_reverse`)
COARSEST_ORDERS = 2
#: the candidates of the one step past the coarsest, which only an exact timing running past its deadline takes
#: (:meth:`DirectionSearch.coarser` ``past_deadline``): over 450 fields of a generated 1000-field survey one
#: candidate, two flying orders, timed a field in 0.8 of the coarsest's time, the sweeps 1.8 % slower again
PAST_DEADLINE_CANDIDATES = 1


@dataclass(frozen=True)
class DirectionSearch:
    """How much of the direction search :func:`mission.stages.sweeps.best_sweeps` runs: ``refine`` of the best
    candidates refined, only the ``candidates`` directions of lowest bound tried (None: all); coarser under a tight
    time limit. ``orders``: of the flying orders a field's exact patterns time, only that many, one and its reverse
    (None: all; the cheapest step: a field's patterns cost more than its search there)."""

    refine: int = REFINE
    candidates: int | None = None
    orders: int | None = None

    def coarser(self, *, past_deadline: bool = False) -> DirectionSearch | None:
        """The next cheaper search: one direction fewer refined, then fewer candidates tried, as
        :data:`CANDIDATE_STEPS` lists them, then :data:`COARSEST_ORDERS` flying orders timed; None from the last
        (the coarsest; ``past_deadline``: from the one step further, :data:`PAST_DEADLINE_CANDIDATES`)."""
        if self.refine > 0:
            return DirectionSearch(self.refine - 1, self.candidates, self.orders)
        fewer = [c for c in CANDIDATE_STEPS if self.candidates is None or c < self.candidates]
        if fewer:
            return DirectionSearch(0, fewer[0], self.orders)
        if self.orders is None or self.orders > COARSEST_ORDERS:
            return DirectionSearch(0, self.candidates, COARSEST_ORDERS)
        if past_deadline and self.candidates > PAST_DEADLINE_CANDIDATES:
            return DirectionSearch(0, PAST_DEADLINE_CANDIDATES, self.orders)
        return None

    def coarsest(self, *, past_deadline: bool = False) -> DirectionSearch:
        """The cheapest search :meth:`coarser` comes to from this one (``past_deadline``: the one step further)."""
        search = self
        while (coarser := search.coarser(past_deadline=past_deadline)) is not None:
            search = coarser
        return search

    @property
    def directions(self) -> DirectionSearch:
        """This search without its cap on the flying orders: what lays out the sweeps."""
        return DirectionSearch(self.refine, self.candidates)


#: the search a plan without a time limit runs
FULL_SEARCH = DirectionSearch()
#: time per field of a field's exact patterns (the direction search and the patterns' timing) with each search
#: :meth:`DirectionSearch.coarser` steps through, against the full one's (over 450 fields of a generated 1000-field
#: survey: 56.5, 42.0, 30.1, 20.0, 15.0 and 12.2 ms; two flying orders timed instead of all: 0.12 of the full search's
#: time against 0.22; one candidate then, past a deadline, 0.8 of that): a coarser search's exact timing estimated
#: before it is timed
SEARCH_TIME = {FULL_SEARCH: 1.0, DirectionSearch(1): 0.74, DirectionSearch(0): 0.53, DirectionSearch(0, 8): 0.35,
               DirectionSearch(0, 4): 0.27, DirectionSearch(0, 2): 0.22, DirectionSearch(0, 2, 2): 0.12,
               DirectionSearch(0, 1, 2): 0.096}


def relative_time(search: DirectionSearch, to: DirectionSearch) -> float:
    """The expected ratio of ``search``'s time per field to ``to``'s (:data:`SEARCH_TIME`)."""
    return SEARCH_TIME.get(search, 1.0) / SEARCH_TIME.get(to, 1.0)
