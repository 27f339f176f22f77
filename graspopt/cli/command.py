"""The ``graspopt`` command: the whole grasping process, and its parts.

Exit codes: 0 success; 1 the process ran but a stage failed (the output says
which and why); 2 bad input (a bad object or task file, an unknown solver,
method or option value), printed as one line without a traceback; 130
interrupted (Ctrl-C); 141 standard output closed early (``| head``), quietly.

Objects and tasks are files, or the names of bundled ones
(``graspopt grasp triangle_345 --task lift_300g``).

Compiled kernels: on a fresh install (numba's cache empty) a one-shot command
runs its kernels uncompiled, says so in one line, and compiles them for later
runs in a low-priority background process. GRASPOPT_JIT=compile compiles in the
command itself, GRASPOPT_JIT=interpret never compiles, auto (the default) as
above; ``bench`` always compiles.
"""

from __future__ import annotations

import argparse
import os
import sys
import warnings

from ..errors import GraspOptError
from . import warm
from .inputs import nonneg_float, positive_int, solver_name
from .output import check_out, one_line_warning

__all__ = ["main", "build_parser", "command_of"]


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors: ``graspopt: error: ...`` (as every other bad input)
    and exit 2."""

    def error(self, message: str):
        self.exit(2, f"graspopt: error: {message} (see '{self.prog} --help')\n")


def _version() -> str:
    from .. import __version__

    return f"graspopt {__version__}"


def _common(p, obj=True, solver=True):
    """The object argument, ``--solver`` and ``--json`` of a subcommand."""
    if obj:
        p.add_argument("object", help="object file (.json, .geojson, .wkt), the name of "
                                      "a bundled object (e.g. triangle_345); grasp: also "
                                      "a mesh (.stl, .obj, .ply, .glb) or a YCB name")
    if solver:
        p.add_argument("--solver", default=None, type=solver_name,
                       help="solver backend (default clarabel; 'graspopt solvers' lists them)")
    p.add_argument("--json", default=None, metavar="OUT",
                   help="also write the results as JSON to OUT ('-': JSON only, to stdout)")
    return p


def _mu(p, default=0.5):
    p.add_argument("--mu", type=nonneg_float, default=default,
                   help="friction coefficient (default "
                        + ("0.5; 0 with --fingers 4)" if default is None else f"{default})"))


def build_parser() -> argparse.ArgumentParser:
    """The command's parser; reading the options' choices imports the layers
    (:mod:`graspopt.cli.names`)."""
    from .bench import add_bench_parser
    from .grasp import add_grasp_parser
    from .parts import add_part_parsers, add_solver_parsers
    from .simulate import add_parser as add_simulate_parser  # imports no MuJoCo

    doc = __doc__.replace("``", "'")
    ap = _Parser(prog="graspopt", description=doc.split("\n\n")[0],
                 epilog=doc.split("\n\n", 1)[1],
                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--version", action="version", version=_version())
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def cmd(name, text):
        return sub.add_parser(name, help=text, description=text)

    add_grasp_parser(cmd, _common)
    add_part_parsers(cmd, _common, _mu)
    add_bench_parser(sub, positive_int)
    add_simulate_parser(sub)
    add_solver_parsers(cmd)
    return ap


def command_of(argv: list[str]) -> str | None:
    """The subcommand an argument list asks for (the first positional argument: the
    command's own options take no values), or None for ``--help`` and ``--version``."""
    if "-h" in argv or "--help" in argv:
        return None
    return next((a for a in argv if not a.startswith("-")), None)


def _run(args) -> int:
    try:
        if getattr(args, "json", None):
            check_out(args.json, "--json")
        return args.fn(args)
    except GraspOptError as e:
        msg = str(e).splitlines()[0] if str(e) else type(e).__name__
        print(f"graspopt: error: {msg}", file=sys.stderr)
        return 2
    except OSError as e:
        if isinstance(e, BrokenPipeError):
            raise
        print(f"graspopt: error: {e.strerror or e}"
              + (f": {e.filename}" if e.filename else ""), file=sys.stderr)
        return 2


def _parse_and_run(argv: list[str] | None) -> int:
    if argv is None:  # the command itself (not a call from Python): choose how the kernels
        # run before the parser imports any layer (uncompiled on a cold cache: .warm)
        try:
            warm.choose(command_of(sys.argv[1:]))
        except ValueError as e:  # GRASPOPT_JIT=nonsense
            print(f"graspopt: error: {e}", file=sys.stderr)
            return 2
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as e:  # --help, --version (0) and usage errors (2): a return value
        return e.code if isinstance(e.code, int) else 0 if e.code is None else 2
    if not hasattr(args, "json"):
        args.json = None
    with warnings.catch_warnings():
        warnings.showwarning = one_line_warning
        code = _run(args)
    sys.stdout.flush()
    if argv is None:
        warm.start_pending()  # the background compile choose() asked for, if any
    return code


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit code (see the module docstring)."""
    try:
        return _parse_and_run(argv)
    except KeyboardInterrupt:
        print("\ngraspopt: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # the reader went away (| head): say nothing, and keep Python's exit flush quiet
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        except (OSError, ValueError):
            pass
        return 141
