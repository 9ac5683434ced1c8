"""``wave-ocp``: one entry point, one module per sub-command (``wave_ocp/cmd_*.py``).

Each command module defines ``NAME``, ``HELP``, ``add_arguments(parser)`` and ``run(args) -> int``.
Bad input anywhere raises :class:`models.errors.InputError`; it becomes one line on stderr and
exit code 2, never a traceback.
"""
from __future__ import annotations

import argparse
import importlib
import os
import re
import signal
import sys

from wave_actuator_ocp import limits
from wave_actuator_ocp.models.errors import InputError

COMMANDS = ("simulate", "reproduce", "optimize", "verify", "sweep", "hydro", "ablate", "site")


class _Parser(argparse.ArgumentParser):
    """argparse with the project's one-line error convention (exit code 2)."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        # "-0.5" and "-0.5,1" are values (then rejected by range, with the field named), not
        # unknown options
        self._negative_number_matcher = re.compile(
            r"^-(\.?\d[\d.,eE+-]*|inf|infinity|nan)$", re.IGNORECASE)

    def error(self, message: str) -> None:  # noqa: D401
        print(f"wave-ocp: error: {message}", file=sys.stderr)
        raise SystemExit(2)


def build_parser() -> argparse.ArgumentParser:
    """Parser with every available sub-command."""
    parser = _Parser(prog="wave-ocp", description="Optimal control of wave-actuator boats.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name in COMMANDS:
        try:
            mod = importlib.import_module(f"wave_actuator_ocp.cmd_{name}")
        except ModuleNotFoundError as exc:
            if exc.name == f"wave_actuator_ocp.cmd_{name}":
                continue
            raise
        p = sub.add_parser(mod.NAME, help=mod.HELP, description=mod.HELP)
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run)
    return parser


def _interrupted(code: int) -> int:
    word = "terminated" if code == limits.exit_code(signum=signal.SIGTERM) else "interrupted"
    print(f"wave-ocp: {word}", file=sys.stderr)
    return code


def main(argv: list[str] | None = None) -> int:
    """Run ``wave-ocp``; returns the exit code: 130 after Ctrl-C (SIGINT), 143 after SIGTERM,
    with one line on stderr (:mod:`wave_actuator_ocp.limits`: never raised inside CasADi;
    an interrupt swallowed on the way still gives its exit code). Run as the program
    (``argv`` None), the process then ends at once, its exit handlers run and its output
    flushed (:func:`wave_actuator_ocp.limits.exit_now`: the interpreter's teardown would free
    the solver graphs, 0.2 s after one sea state, seconds after a sweep)."""
    with limits.interrupt_handlers():
        try:
            code = _main(argv)
        except KeyboardInterrupt as exc:
            code = _interrupted(limits.exit_code(exc))
        else:
            got = limits.received()
            if got is not None:
                code = _interrupted(limits.exit_code(signum=got))
    if argv is None:
        limits.exit_now(code)
    return code


def _main(argv: list[str] | None) -> int:
    args = build_parser().parse_args(argv)
    # the command line only writes files: no window, no GUI toolkit; matplotlib itself is
    # imported only where a figure is drawn (about 0.2 s), and then takes MPLBACKEND
    if "matplotlib" in sys.modules:
        sys.modules["matplotlib"].use("Agg")
    else:
        os.environ["MPLBACKEND"] = "Agg"
    from wave_actuator_ocp.result_dir import run_scope
    try:
        from wave_actuator_ocp.common import check_path_arguments
        check_path_arguments(args)  # every path given, before any work
        with run_scope():  # the output directory stays locked until the command ends
            return int(args._run(args) or 0)
    except InputError as exc:
        print(f"wave-ocp: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # pragma: no cover - output piped into head
        return 1


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
