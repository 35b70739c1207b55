"""Hybrid genetic search for ``best`` (``LocalSearchParams.population > 0``, time limit only, no sorties).

A population of local optima (each descended by :meth:`~planner.search.local_search.Search.descend`) evolves
as in Vidal's HGS:

- **Parents** by binary tournament on the *biased fitness*: the rank by (makespan, sum of finish times) plus
  ``1 - elite / size`` times the rank by diversity contribution (mean broken-pairs distance to the ``close``
  nearest individuals; a region's pair is broken when its UAV or its successor differs).
- **Crossover** ``"ox"``: order crossover of the two giant tours (routes joined in UAV order), cut back into
  routes by the min-max :func:`~planner.search.split.split`; ``"lox"``: the same with the linear order
  crossover; ``"routes"``: the child keeps parent A's routes of a random half of the UAVs and parent B's
  routes of the others, without A's regions, and the regions left out go back by cheapest insertion (where
  the makespan grows least); ``"mixed"``: ``lox`` or ``routes`` at random.
- **Education**: descent, then ruin-and-recreate perturbations, each kept when not worse, until ``polish`` in a
  row bring no improvement (a short iterated local search).
- **Survivors**: past ``2 mu`` individuals, clones and then the worst biased fitness go until ``mu`` remain.
- **Restart**: after ``stale`` generations without a new best, all but the best are rebuilt from scratch.

Every child is a plan in which each region is flown by a UAV that can scan it (inf insertion costs are never
taken, Split never uses an inf segment), so the best individual is a valid plan at any time.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from planner.search.route_state import RouteState, choose
from planner.search.ruin_recreate import insert_cheapest, ruin_recreate
from planner.search.split import split_with_leftovers

#: individuals whose diversity contribution is averaged (HGS's ``nClose``)
CLOSE = 3


@dataclass
class Individual:
    """A local optimum: routes, ``[n]`` finish times (s), and per region its UAV and successor node."""

    routes: list[list[int]]
    finish: np.ndarray
    owner: np.ndarray = field(repr=False)
    succ: np.ndarray = field(repr=False)

    @property
    def key(self) -> tuple:
        return tuple(map(tuple, self.routes))

    @property
    def rank_key(self) -> tuple[float, float]:
        return float(self.finish.max()), float(self.finish.sum())


@dataclass
class Evolution:
    """What :func:`evolve` found: the best routes and ``[n]`` finish times (s) and its counters."""

    routes: list[list[int]]
    finish: np.ndarray
    generations: int = 0
    restarts: int = 0
    moves: int = 0


def capture(state: RouteState) -> Individual:
    """The state's plan as an :class:`Individual` (copied)."""
    return Individual([list(r) for r in state.routes], state.finish.copy(), state.owner.copy(), state.succ.copy())


def load(state: RouteState, routes) -> None:
    """Put ``routes`` into ``state`` (finish times recomputed)."""
    for i, route in enumerate(routes):
        state.set_route(i, route)
    state.refresh()


def order_crossover(first, second, rng: np.random.Generator, linear: bool = False) -> np.ndarray:
    """OX of two ``[m]`` permutations: a random slice of ``first`` in place, the rest in ``second``'s order
    from the slice's end on (cyclically), or with ``linear`` from the first position on (LOX: a region of
    ``second`` stays near its place, so near the UAV that flew it)."""
    first, second = np.asarray(first), np.asarray(second)
    m = first.size
    i, j = sorted(rng.choice(m + 1, size=2, replace=False))
    child = np.empty(m, dtype=np.intp)
    child[i:j] = first[i:j]
    taken = np.zeros(m, dtype=bool)
    taken[first[i:j]] = True
    shift = 0 if linear else j
    order = np.roll(second, -shift)
    free = np.roll(np.arange(m), -shift)
    child[free[(free < i) | (free >= j)]] = order[~taken[order]]
    return child


def route_crossover(state: RouteState, first: Individual, second: Individual, rng: np.random.Generator) -> None:
    """Load into ``state`` A's routes of a random half of the UAVs, B's of the others less A's regions, and
    reinsert the regions neither kept."""
    n = state.n
    keep = rng.permutation(n)[: max(1, n // 2)]
    kept = np.zeros(n, dtype=bool)
    kept[keep] = True
    placed = np.zeros(state.m, dtype=bool)
    for i in np.flatnonzero(kept):
        placed[first.routes[i]] = True
    routes = [list(first.routes[i]) if kept[i] else [k for k in second.routes[i] if not placed[k]]
              for i in range(n)]
    load(state, routes)
    insert_cheapest(state, np.flatnonzero(~state.present), rng)


def ox_split(state: RouteState, first: Individual, second: Individual, rng: np.random.Generator,
             linear: bool = False) -> None:
    """Load into ``state`` the Split of the order crossover (``linear``: LOX) of the parents' giant tours
    (regions Split cannot place reinserted)."""
    tour = order_crossover(np.concatenate([np.asarray(r, dtype=np.intp) for r in first.routes]),
                           np.concatenate([np.asarray(r, dtype=np.intp) for r in second.routes]), rng, linear)
    routes, left = split_with_leftovers(state.problem, tour)
    load(state, routes)
    if left:
        insert_cheapest(state, left, rng)


def lox_split(state: RouteState, first: Individual, second: Individual, rng: np.random.Generator) -> None:
    """:func:`ox_split` with the linear order crossover."""
    ox_split(state, first, second, rng, linear=True)


def mixed(state: RouteState, first: Individual, second: Individual, rng: np.random.Generator) -> None:
    """:func:`lox_split` or :func:`route_crossover`, at random."""
    (lox_split if rng.random() < 0.5 else route_crossover)(state, first, second, rng)


CROSSOVERS = {"ox": ox_split, "lox": lox_split, "routes": route_crossover, "mixed": mixed}
"""The crossovers by name (``LocalSearchParams.crossover``)."""


def broken_pairs(owners: np.ndarray, succs: np.ndarray) -> np.ndarray:
    """``[p, p]`` share of regions whose UAV or successor differ between two of ``p`` plans (``[p, m]`` arrays)."""
    return ((owners[:, None, :] != owners[None, :, :]) | (succs[:, None, :] != succs[None, :, :])).mean(axis=2)


def biased_fitness(people: list[Individual], elite: int) -> np.ndarray:
    """``[p]`` HGS biased fitness (lower is better): cost rank plus weighted diversity rank, both in [0, 1]."""
    p = len(people)
    if p == 1:
        return np.zeros(1)
    distance = broken_pairs(np.array([x.owner for x in people]), np.array([x.succ for x in people]))
    np.fill_diagonal(distance, np.inf)
    close = min(CLOSE, p - 1)
    diversity = np.sort(distance, axis=1)[:, :close].mean(axis=1)
    order = sorted(range(p), key=lambda i: people[i].rank_key)
    cost_rank = np.empty(p)
    cost_rank[order] = np.arange(p) / (p - 1)
    div_rank = np.empty(p)
    div_rank[np.argsort(-diversity, kind="stable")] = np.arange(p) / (p - 1)
    return cost_rank + (1.0 - min(elite, p) / p) * div_rank


def better(a: Individual, b: Individual) -> bool:
    """True when ``a`` beats ``b`` on (makespan, sum of finish times)."""
    return choose(np.array([a.finish.max()]), np.array([a.finish.sum()]), float(b.finish.max()),
                  float(b.finish.sum())) is not None


class Population:
    """The HGS loop over ``search``'s state (see the module docstring); :meth:`run` until ``stop()``."""

    def __init__(self, search, rng: np.random.Generator, mu: int, crossover: str = "ox", polish: int = 0,
                 ruin_max: int = 10, stale: int = 0):
        if crossover not in CROSSOVERS:
            raise ValueError(f"crossover must be one of {', '.join(CROSSOVERS)}, got {crossover!r}")
        self.search, self.state, self.rng = search, search.state, rng
        self.mu, self.polish, self.ruin_max = mu, polish, ruin_max
        self.cross = CROSSOVERS[crossover]
        self.elite = max(1, mu // 5)
        self.stale = stale or max(50, 10 * mu)
        self.people: list[Individual] = []
        self.moves = self.generations = self.restarts = 0

    def educate(self, stop) -> Individual:
        """Descend the state, polish it by perturbations kept when not worse until ``polish`` in a row fail to
        improve it, and return it as an individual."""
        st = self.state
        self.moves += self.search.descend(stop)
        current, failed = capture(st), 0
        while failed < self.polish and not stop():
            ruin_recreate(st, self.rng, self.ruin_max)
            self.moves += self.search.descend(stop)
            trial = capture(st)
            failed = 0 if better(trial, current) else failed + 1
            if not better(current, trial):
                current = trial
            else:
                load(st, current.routes)
        return current

    def random_individual(self, stop) -> Individual:
        """A plan rebuilt from scratch by cheapest insertion in random order, educated."""
        load(self.state, [[] for _ in range(self.state.n)])
        insert_cheapest(self.state, np.arange(self.state.m), self.rng)
        return self.educate(stop)

    def add(self, person: Individual) -> None:
        """Add ``person``; past ``2 mu`` individuals, cut back to ``mu`` (clones first, then the worst)."""
        self.people.append(person)
        if len(self.people) <= 2 * self.mu:
            return
        while len(self.people) > self.mu:
            keys = [x.key for x in self.people]
            clones = [i for i, k in enumerate(keys) if k in keys[:i]]
            if clones:
                self.people.pop(clones[0])
                continue
            fitness = biased_fitness(self.people, self.elite)
            best = min(range(len(self.people)), key=lambda i: self.people[i].rank_key)
            fitness[best] = -np.inf  # the best plan always survives
            self.people.pop(int(np.argmax(fitness)))

    def tournament(self, fitness: np.ndarray) -> Individual:
        """The fitter (lower ``fitness``) of two individuals drawn at random."""
        a, b = self.rng.choice(len(self.people), size=2, replace=len(self.people) < 2)
        return self.people[a if fitness[a] <= fitness[b] else b]

    def run(self, start: Individual, stop, on_best=None) -> Evolution:
        """Evolve from ``start`` (already educated) until ``stop()``; ``on_best(individual)`` at every new best."""
        best = start

        def bred(person: Individual) -> bool:
            nonlocal best
            self.add(person)
            if not better(person, best):
                return False
            best = person
            if on_best:
                on_best(best)
            return True

        self.people, since = [start], 0
        while not stop():
            if len(self.people) < self.mu:  # the first individuals, and after a restart
                bred(self.random_individual(stop))
                continue
            if since >= self.stale:
                self.restarts += 1
                self.people, since = [best], 0
                continue
            fitness = biased_fitness(self.people, self.elite)
            first, second = self.tournament(fitness), self.tournament(fitness)
            self.cross(self.state, first, second, self.rng)
            self.generations += 1
            since = 0 if bred(self.educate(stop)) else since + 1
        return Evolution([list(r) for r in best.routes], best.finish.copy(), self.generations, self.restarts,
                         self.moves)
