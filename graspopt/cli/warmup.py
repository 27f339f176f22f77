"""``python -m graspopt.cli.warmup``: compile the kernels into the cache in the
foreground (the warm-up of :mod:`graspopt.cli.warm`, given the command's entry point)."""

from __future__ import annotations

import sys

from . import warm
from .command import main as entry

__all__ = ["run"]


def run(background: bool = False) -> int:
    """:func:`graspopt.cli.warm.main` with the command's :func:`~graspopt.cli.main`."""
    return warm.main(entry, background=background)


if __name__ == "__main__":
    sys.exit(run())
