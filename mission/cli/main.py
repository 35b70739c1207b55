"""``python -m mission``: plan, generate and benchmark heterogeneous multi-UAV coverage missions.

The parser of every verb (each in its own module) and the error boundary: exit statuses, error lines, signals.
"""

from __future__ import annotations

import argparse
import logging
import os
import signal
import sys
import threading
import traceback
import warnings
from functools import lru_cache
from pathlib import Path

from mission.cli.bench import add_bench_parser
from mission.cli.export import add_export_parser
from mission.cli.fly import add_fly_parser
from mission.cli.generate import add_generate_parser
from mission.cli.options import EXIT_UNDER_COVERED, Terminated
from mission.cli.plan import add_plan_parser
from mission.cli.simulate import add_simulate_parser
from mission.cli.view import add_view_parser
from mission.errors import MissionError
from mission.model.limits import MESSAGE_LINE

# Each verb imports what it needs inside its run_* function, so that `--help` and a refusal start fast (no
# rerun, pandas, PuLP, HiGHS, scipy or shapely): `python -m mission bench startup` measures it.

__all__ = ["EXIT_INTERRUPTED", "EXIT_TERMINATED", "EXIT_UNDER_COVERED", "Terminated", "build_parser", "main"]

#: exit status after Ctrl-C (128 + SIGINT) and after SIGTERM (128 + SIGTERM), as shells report them
EXIT_INTERRUPTED = 130
EXIT_TERMINATED = 143


class _Parser(argparse.ArgumentParser):
    """argparse's parser (and its verbs', which take its class) refusing a bad option as every other refusal is:
    one line, ``error: PROG: MESSAGE (see PROG --help)``, exit status 2 (argparse prints its usage first)."""

    def error(self, message: str):
        _error(f"{self.prog}: {message} (see {self.prog} --help)")
        sys.exit(2)


@lru_cache(maxsize=1)
def build_parser() -> argparse.ArgumentParser:
    """The command line's parser, built once per process (about 20 ms: every verb and benchmark; a refly plan
    and callers of :func:`main` in one process parse with it again). Parsing leaves it unchanged."""
    parser = _Parser(prog="python -m mission",
                     description="Plan, simulate, record, export and benchmark surveys of separated fields by fleets "
                                 "of heterogeneous UAVs.")
    parser.add_argument("-v", "--verbose", action="count", default=0, help="log more (-v info, -vv debug)")
    verbs = parser.add_subparsers(dest="verb", required=True, metavar="VERB")
    add_plan_parser(verbs)
    add_export_parser(verbs)
    add_simulate_parser(verbs)
    add_generate_parser(verbs)
    add_bench_parser(verbs)
    add_view_parser(verbs)
    add_fly_parser(verbs)
    return parser


def _show_warning(message, category, filename, lineno, file=None, line=None):
    print(f"warning: {message}", file=sys.stderr)


#: the signals received (SIGINT, SIGTERM): one raised where no handler reaches it (a weakref's or a finalizer's
#: callback, where CPython prints "Exception ignored" and goes on) still ends the run as interrupted
_received: set[int] = set()


def _terminate(signum, frame):
    _received.add(signum)
    raise Terminated


def _interrupt(signum, frame):
    _received.add(signum)
    raise KeyboardInterrupt


def _error(message: str) -> None:
    """Print ``error: message`` as one line of bounded length."""
    line = " ".join(str(message).split())
    if len(line) > MESSAGE_LINE:
        line = line[: MESSAGE_LINE - 3] + "..."
    print(f"error: {line}", file=sys.stderr)


def _internal_error(exc: BaseException) -> None:
    """Report a bug: its traceback on stderr, then one line saying it is one."""
    traceback.print_exception(exc, file=sys.stderr)
    print(f"internal error ({type(exc).__name__}): this is a bug in python -m mission, not a problem with your "
          f"input; please report it with the traceback above", file=sys.stderr)


def _users_path(args: argparse.Namespace, exc: OSError) -> Path | None:
    """The file an ``OSError`` is about if the user named it on the command line (the scenario, DIR, ``--out``,
    a vehicles file) or it lies in a folder the user named (a file of the output folder, of its stage or of a
    folder in it); None for any other file, or none."""
    if not exc.filename or not isinstance(exc.filename, (str, bytes, os.PathLike)):
        return None
    path = Path(os.path.abspath(os.fsdecode(exc.filename)))
    for value in vars(args).values():
        for named in value if isinstance(value, (list, tuple)) else (value,):
            if isinstance(named, Path):
                named = Path(os.path.abspath(named))
                if path == named or named in (path.parent, path.parent.parent):
                    return Path(os.fsdecode(exc.filename))
    return None


def main(argv: list[str] | None = None) -> int:
    """Run the command line; exit status 0, 1 (a bug: traceback, also for an ``OSError`` on a file the user did
    not name), 2 (bad input: a :class:`MissionError`, or an ``OSError`` on a file the user named), 3 (--strict
    and a region under-covered), 130 (Ctrl-C) or 143 (SIGTERM)."""
    previous = {}
    _received.clear()
    try:
        if threading.current_thread() is threading.main_thread():
            previous = {signal.SIGTERM: signal.signal(signal.SIGTERM, _terminate),
                        signal.SIGINT: signal.signal(signal.SIGINT, _interrupt)}
        status = _main(argv)
        if signal.SIGTERM in _received or signal.SIGINT in _received:  # raised where it was swallowed
            raise Terminated if signal.SIGTERM in _received else KeyboardInterrupt
        return status
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except Terminated:
        print("terminated", file=sys.stderr)
        return EXIT_TERMINATED
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)


def _main(argv: list[str] | None) -> int:
    args = build_parser().parse_args(argv)
    logging.basicConfig(level=(logging.WARNING, logging.INFO, logging.DEBUG)[min(args.verbose, 2)],
                        format="%(levelname)s %(name)s: %(message)s")
    warnings.showwarning = _show_warning
    try:
        return args.run(args)
    except BrokenPipeError:
        # stdout was closed early (`... | head`): what was to be written is written; print nothing more.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except MissionError as exc:
        _error(str(exc))
        return 2
    except OSError as exc:
        path = _users_path(args, exc)
        if path is None:  # a library's own file, the tool's temporary files: a bug
            _internal_error(exc)
            return 1
        _error(f"{path}: {exc.strerror or exc}")
        return 2
    except Exception as exc:  # anything else is a bug, never shown as bad input
        _internal_error(exc)
        return 1
