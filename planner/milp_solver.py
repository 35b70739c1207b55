"""Running the MILP's solver (:mod:`planner.milp`): CBC as a controlled subprocess, HiGHS in process, and the
one translation of their statuses.

CBC runs as a subprocess in a process group of its own, with its model, start and solution files (``.mps``,
``.mst``, ``.sol``) in a private temporary folder: a little before the deadline it is told to stop (``-sec`` in
CPU seconds, as the bundled CBC 2.10.3 can crash counting wall seconds under short limits, and SIGINT on the
wall clock, on which CBC stops and writes its best solution) and at the deadline it is killed if it has not
stopped; it is killed, and its folder removed, whenever the call ends (solved, stopped, an exception, Ctrl-C,
SIGTERM, interpreter exit), and it dies with the process on Linux (``PR_SET_PDEATHSIG``) even when that is
SIGKILLed. HiGHS runs in process with its own wall-clock ``time_limit`` and stops on Ctrl-C.
"""

from __future__ import annotations

import atexit
import logging
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
import warnings
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

from planner.portfolio import die_with_parent

if TYPE_CHECKING:  # PuLP (and HiGHS) are imported only when a model is solved
    import pulp

log = logging.getLogger(__name__)

#: the solvers :func:`run_solver` runs
SOLVERS = ("cbc", "highs")


@contextmanager
def _silent_stdout():
    """Discard what C code writes to file descriptor 1 (HiGHS prints a banner when first constructed)."""
    sys.stdout.flush()
    saved, sink = os.dup(1), os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(sink, 1)
        yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)
        os.close(sink)


def _highs_warm(**options):
    """PuLP's HiGHS interface, silent, plus a MIP start taken from the variables' initial values."""
    import pulp

    class _HiGHSWarm(pulp.HiGHS):
        def createAndConfigureSolver(self, lp):  # noqa: N802 (PuLP's name)
            with _silent_stdout():
                super().createAndConfigureSolver(lp)

        def callSolver(self, lp):  # noqa: N802 (PuLP's name)
            import highspy

            start = highspy.HighsSolution()
            start.col_value = [float(v.varValue) if v.varValue is not None else 0.0 for v in lp.variables()]
            start.value_valid = True
            lp.solverModel.setSolution(start)
            lp.solverModel.HandleKeyboardInterrupt = True  # solve() (not run()) then stops on Ctrl-C
            lp.solverModel.solve()

    return _HiGHSWarm(**options)


def translate_status(solver: str, raw: str, has_incumbent: bool) -> str:
    """The planner's status (``"optimal" | "feasible" | "no solution"``) for a backend's status string.

    ``raw`` is CBC's ``Result - ...`` log line text or HiGHS's model status name. Raises ``RuntimeError`` for a
    status that contradicts the model (which always contains a feasible plan) or that is unknown.
    """
    if solver == "cbc":
        proved = raw.startswith("Optimal solution found")
        stopped = raw.startswith(("Stopped on", "User ctrl-c", "Problem is stopped"))
    else:
        proved = raw == "kOptimal"
        stopped = raw in ("kTimeLimit", "kInterrupt", "kIterationLimit", "kSolutionLimit")
    if proved and has_incumbent:
        return "optimal"
    if stopped:
        return "feasible" if has_incumbent else "no solution"
    raise RuntimeError(f"{solver} ended with status {raw!r}, which a plan-containing model cannot have")


_CBC_RESULT = re.compile(r"^Result - (.*)$", re.M)
_CBC_BOUND = re.compile(r"^(?:Lower bound|Objective value):\s*(\S+)", re.M)


#: CBC is asked to stop (``-sec`` CPU s, SIGINT on the wall clock) this share of its time (+ 0.5 s, at most
#: half its time or 5 s) before the deadline, so that it writes its best solution (it can take a second to
#: react on a loaded machine); it is killed at the deadline
CBC_MARGIN = 0.1
#: process groups of the CBC subprocesses running now, killed at interpreter exit
_RUNNING: set[int] = set()


def run_solver(lp: pulp.LpProblem, solver: str, gap: float, threads: int,
               time_limit: float | None) -> tuple[str, float]:
    """Solve ``lp`` in place with ``solver`` (``"cbc"`` or ``"highs"``) to the relative ``gap`` on ``threads``
    within ``time_limit`` wall s, from its variables' initial values; returns the backend's raw status and its
    lower bound on the objective."""
    if solver == "highs":
        highs_solver = _highs_warm(msg=False, timeLimit=time_limit, gapRel=gap, gapAbs=1e-6, threads=threads,
                                   mip_feasibility_tolerance=1e-9)
        lp.solve(highs_solver)
        highs = lp.solverModel
        raw = str(highs.getModelStatus()).rsplit(".", 1)[-1]
        bound = highs.getInfo().mip_dual_bound
        return raw, float(bound)
    return run_cbc(lp, gap, threads, time_limit)


def run_cbc(lp: pulp.LpProblem, gap: float, threads: int, time_limit: float | None) -> tuple[str, float]:
    """Solve ``lp`` with PuLP's bundled CBC in a subprocess stopped at ``time_limit`` wall s (module
    docstring); returns CBC's status line text and its lower bound on the objective.

    Raises ``pulp.PulpSolverError`` if CBC fails without a status.
    """
    import pulp

    deadline = None if time_limit is None else time.monotonic() + time_limit
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # PuLP 3.3 deprecates its bundled CBC
        cbc = pulp.PULP_CBC_CMD(msg=False, gapRel=gap, gapAbs=1e-6, threads=threads, warmStart=True,
                                timeMode="cpu", options=["integerT 1e-9"])
    folder = Path(tempfile.mkdtemp(prefix="milp-cbc-"))
    try:
        with _terminate_as_exit():
            mps, start, solution, log_path = (folder / name for name in ("model.mps", "start.mst", "model.sol",
                                                                         "cbc.log"))
            columns, column_names, row_names, _ = lp.writeMPS(str(mps), rename=1)
            cbc.writesol(str(start), lp, columns, column_names, row_names)
            args = [cbc.path, str(mps), "-mips", str(start)]
            margin = 0.0
            if deadline is not None:
                budget = max(deadline - time.monotonic(), 0.0)
                margin = min(CBC_MARGIN * budget + 0.5, 0.5 * budget, 5.0)
                args += ["-sec", f"{max(budget - margin, 0.01):.3f}"]
            for option in cbc.options + cbc.getOptions():
                args += ["-" + option.split()[0], *option.split()[1:]]
            args += ["-solve", "-printingOptions", "all", "-solution", str(solution)]
            with open(log_path, "w") as log_file:
                finished = _run_group(args, log_file, folder, deadline, margin)
            text = log_path.read_text(errors="replace")
            if not finished:
                log.info("milp: cbc killed at the wall-clock deadline")
                return "Stopped on wall-clock deadline (cbc killed)", -math.inf
            raw = _cbc_status(text)
            if solution.exists():
                _, values, *_ = cbc.readsol_MPS(str(solution), lp, columns, column_names, row_names)
                if values:
                    lp.assignVarsVals(values)
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    values = {}
    for match in _CBC_BOUND.finditer(text):
        values[match.group(0).split(":")[0]] = match.group(1)
    bound = values.get("Lower bound", values.get("Objective value") if raw.startswith("Optimal") else None)
    try:
        bound = float(bound) if bound is not None else -math.inf
    except ValueError:
        bound = -math.inf
    log.debug("cbc: %s, bound %s", raw, bound)
    return raw, bound


def _cbc_status(text: str) -> str:
    """CBC's ``Result - ...`` text, or ``Problem is stopped`` (a time limit hit before branch and bound).

    Raises ``pulp.PulpSolverError`` if the log has neither (CBC failed).
    """
    import pulp

    result = _CBC_RESULT.search(text)
    if result:
        return result.group(1).strip()
    if re.search(r"^Problem is stopped", text, re.M):
        return "Problem is stopped (time limit before branch and bound)"
    last = text.strip().splitlines()[-1:] or ["no output"]
    raise pulp.PulpSolverError(f"cbc ended without a result ({last[0][:200]})")


def _run_group(args: list[str], out, folder: Path, deadline: float | None, margin: float) -> bool:
    """Run ``args`` in a new process group (output to ``out``, working folder ``folder``) until it exits or
    the ``deadline`` (``time.monotonic()`` s) passes: SIGINT (CBC then stops and writes its best solution)
    ``margin`` s before, SIGKILL at it. True if it exited before the SIGKILL. The group is killed whenever
    this returns or raises."""
    process = subprocess.Popen(args, stdout=out, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, cwd=folder,
                               start_new_session=True, preexec_fn=die_with_parent)
    _RUNNING.add(process.pid)
    try:
        if deadline is None:
            process.wait()
            return True
        try:
            process.wait(timeout=max(deadline - margin - time.monotonic(), 0.0))
            return True
        except subprocess.TimeoutExpired:
            _signal_group(process.pid, signal.SIGINT)
        try:
            process.wait(timeout=max(deadline - time.monotonic(), 0.0))
            return True
        except subprocess.TimeoutExpired:
            return False
    finally:
        _signal_group(process.pid, signal.SIGKILL)
        process.wait()
        _RUNNING.discard(process.pid)


def _signal_group(pgid: int, signum: int) -> None:
    try:
        os.killpg(pgid, signum)
    except (ProcessLookupError, PermissionError):
        pass


@atexit.register
def _kill_running() -> None:
    """Kill every CBC process group still running (interpreter exit)."""
    for pgid in list(_RUNNING):
        _signal_group(pgid, signal.SIGKILL)


@contextmanager
def _terminate_as_exit():
    """While inside, SIGTERM (if its action is the default, in the main thread) raises ``SystemExit(143)``,
    so ``finally`` blocks kill the solver and remove its files before the process ends."""
    if threading.current_thread() is not threading.main_thread() or \
            signal.getsignal(signal.SIGTERM) is not signal.SIG_DFL:
        yield
        return

    def terminate(signum, frame):
        raise SystemExit(128 + signum)

    signal.signal(signal.SIGTERM, terminate)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)

