"""The ``graspopt`` command: the whole grasping process, and its parts.

Exit codes: 0 success; 1 the process ran but a stage failed (the output says
which and why); 2 bad input (a bad object or task file, an unknown solver,
method or option value), printed as one line without a traceback; 130
interrupted (Ctrl-C); 141 standard output closed early (``| head``), quietly.

Objects and tasks are files, or the names of bundled ones
(``graspopt grasp triangle_345 --task lift_300g``).

Compiled kernels: a one-shot command runs its kernels uncompiled (faster for one
run: numba's import and cache cost more than they save), a large object file
(over 200 kB) compiled when numba's cache holds the kernels (library use, ``bench``
or ``python -m graspopt.cli.warmup`` compiled them); ``bench`` compiles.
GRASPOPT_JIT=compile compiles in every command (cached for later runs),
GRASPOPT_JIT=interpret never compiles, auto (the default) as above. Units printed:
lengths mm, forces N, torques N m, angles rad.
"""

from __future__ import annotations

import argparse
import os
import sys
import warnings

from ..errors import GraspOptError
from . import warm
from .inputs import nonneg_float, recording, solver_name
from .mesh import refuse_mesh
from .output import check_out, one_line_warning

__all__ = ["main", "build_parser", "command_of", "ALL"]


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors: ``graspopt: error: ...`` (as every other bad input)
    and exit 2."""

    def error(self, message: str):
        self.exit(2, f"graspopt: error: {message} (see '{self.prog} --help')\n")

    def add_argument(self, *args, **kwargs):
        """argparse's, an option's action recording that it was given
        (:func:`~graspopt.cli.inputs.given`): the refusals ask whether an option was
        given, not whether its value differs from its default."""
        action = super().add_argument(*args, **kwargs)
        if action.option_strings and not isinstance(
                action, argparse._HelpAction | argparse._VersionAction):
            action.__class__ = recording(type(action))
        return action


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
                       help="solver backend (default: clarabel for LPs and SOCPs, daqp for QPs of "
                            "at most 100,000 entries in A; 'graspopt solvers' lists them)")
    p.add_argument("--json", default=None, metavar="OUT",
                   help="also write the results as JSON to OUT ('-': JSON only, to stdout)")
    return p


def _mu(p, default=0.5):
    p.add_argument("--mu", type=nonneg_float, default=default,
                   help="friction coefficient (default "
                        + ("0.5; 0 with --fingers 4)" if default is None else f"{default})"))


#: ``build_parser``'s default: every subcommand with its arguments
ALL = "*"


def _subcommands() -> dict:
    """name -> (help, description, ``fill(parser)``), in the order ``--help`` lists them;
    ``fill`` adds the subcommand's arguments (and reads the layers' registries)."""
    from .bench import BENCH_DESCRIPTION, BENCH_HELP, fill_bench
    from .grasp import GRASP_HELP, fill_grasp
    from .parts import PARTS, SOLVER_PARTS
    from .simulate import SIMULATE_DESCRIPTION, SIMULATE_HELP, fill_simulate  # no MuJoCo

    def part(fill):
        return lambda p: fill(p, _common, _mu)

    table = {"grasp": (GRASP_HELP, GRASP_HELP, lambda p: fill_grasp(p, _common))}
    table |= {name: (text, text, part(fill)) for name, (text, fill) in PARTS.items()}
    table["bench"] = (BENCH_HELP, BENCH_DESCRIPTION, fill_bench)
    table["simulate"] = (SIMULATE_HELP, SIMULATE_DESCRIPTION, fill_simulate)
    table |= {name: (text, text, part(fill)) for name, (text, fill) in SOLVER_PARTS.items()}
    return table


def build_parser(command: str | None = ALL) -> argparse.ArgumentParser:
    """The command's parser, with the arguments of ``command`` (default :data:`ALL`: of
    every subcommand; another name or None: of that one, or none, which is all that
    ``--help``, ``--version`` or that subcommand need). Adding a subcommand's arguments
    reads the layers' registries (:mod:`graspopt.cli.names`)."""
    doc = __doc__.replace("``", "'")
    ap = _Parser(prog="graspopt", description=doc.split("\n\n")[0],
                 epilog=doc.split("\n\n", 1)[1],
                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--version", action="version", version=_version())
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, (text, description, fill) in _subcommands().items():
        p = sub.add_parser(name, help=text, description=description)
        if command in (ALL, name):
            fill(p)
    return ap


def command_of(argv: list[str]) -> str | None:
    """The subcommand an argument list names: its first positional argument (the
    command's own options take no values), or None."""
    return next((a for a in argv if not a.startswith("-")), None)


def _run(args) -> int:
    try:
        if getattr(args, "json", None):
            check_out(args.json, "--json")
        # grasp and simulate take meshes (grasp MESH: the 3-D route; simulate MESH: shake)
        if getattr(args, "object", None) and getattr(args, "command", "") not in (
                "grasp", "simulate"):
            refuse_mesh(args.object, f"graspopt {args.command}")  # one line, not a decode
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
    command = ALL
    if argv is None:  # the command itself (not a call from Python): choose how the kernels
        # run before the parser imports any layer (one-shot commands uncompiled: .warm),
        # and build only the arguments of the subcommand named
        command = command_of(sys.argv[1:])
        helps = "-h" in sys.argv or "--help" in sys.argv
        try:
            warm.choose(None if helps else command, sys.argv[1:])  # None: uncompiled
        except ValueError as e:  # GRASPOPT_JIT=nonsense (--help, --version import no layer)
            if command is not None:
                print(f"graspopt: error: {e}", file=sys.stderr)
                return 2
    try:
        args = build_parser(command).parse_args(argv)
    except SystemExit as e:  # --help, --version (0) and usage errors (2): a return value
        return e.code if isinstance(e.code, int) else 0 if e.code is None else 2
    if not hasattr(args, "json"):
        args.json = None
    with warnings.catch_warnings():
        warnings.showwarning = one_line_warning
        code = _run(args)
    sys.stdout.flush()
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
