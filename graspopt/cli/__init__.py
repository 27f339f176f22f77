"""The ``graspopt`` command, one package at the top of the house.

:func:`main` is the console script's entry point (``graspopt.cli:main``) and
``python -m graspopt.cli`` runs it. The modules: :mod:`.command` (the parser and
:func:`main`), :mod:`.output` (what a subcommand prints and writes),
:mod:`.inputs` (checked option values, object and task files), :mod:`.names`
(the options' choices, read from the layers' registries), :mod:`.parts` (the
subcommands for the parts of the process), :mod:`.grasp` and :mod:`.mesh` (the
whole process on a section and on a mesh), :mod:`.bench`, :mod:`.simulate`,
:mod:`.warm` (the cold-start warm-up, which is given its entry point) and
:mod:`.warmup` (that warm-up in the foreground: ``python -m graspopt.cli.warmup``).

Nothing below this package imports it. Importing it imports neither numba nor
the kernels: the layers are imported when the parser is built, after the
command chose how its kernels run (:func:`graspopt.cli.warm.choose`).
"""

from __future__ import annotations

import sys
from pathlib import Path

try:  # Ctrl-C while the command starts (numpy, scipy): exit 130 with one line, as in main
    from .command import build_parser, main
except KeyboardInterrupt:
    # the command itself (the console script, or ``python -m graspopt.cli`` while its package
    # is imported), not a program of the user's that imports graspopt.cli: one line
    if sys.argv[:1] != ["-m"] and Path(sys.argv[0]).stem != "graspopt":
        raise
    print("\ngraspopt: interrupted", file=sys.stderr)
    raise SystemExit(130) from None

__all__ = ["main", "build_parser"]

#: names once kept as copies in the command module, now read from the layers (:mod:`.names`)
_REGISTRIES = {"FORCE_METHODS": "force_methods", "MIC_METHODS": "mic_methods",
               "PLANNERS": "planners", "METRICS": "metrics", "GRASP_SAFETY": "grasp_safety"}


def __getattr__(name: str):
    if name in _REGISTRIES:
        from . import names

        return getattr(names, _REGISTRIES[name])()
    raise AttributeError(f"module 'graspopt.cli' has no attribute {name!r}")
