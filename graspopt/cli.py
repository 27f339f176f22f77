"""The ``graspopt`` command."""

from __future__ import annotations

import argparse
import sys

import numpy as np

from . import solvers
from .errors import GraspOptError

__all__ = ["main"]


def _demo(args: argparse.Namespace) -> int:
    """Solve a small grasp-force SOCP on every installed backend."""
    # three contacts on a 5 cm circle, friction 0.5, hold a 1 kg object's weight in the plane
    ang = np.deg2rad([90.0, 210.0, 330.0])
    p = 0.05 * np.c_[np.cos(ang), np.sin(ang)]
    n = -p / 0.05
    t = np.c_[-n[:, 1], n[:, 0]]
    G = np.zeros((3, 6))
    cones = []
    for i in range(3):
        G[:2, 2 * i : 2 * i + 2] = np.eye(2)
        G[2, 2 * i : 2 * i + 2] = [-p[i, 1], p[i, 0]]
        A = np.zeros((2, 6))
        A[0, 2 * i : 2 * i + 2] = -0.5 * n[i]
        A[1, 2 * i : 2 * i + 2] = -t[i]
        cones.append((A, np.zeros(2)))
    weight = np.array([0.0, -9.81, 0.0])
    prob = solvers.ConicProblem.from_blocks(np.concatenate(n), eq=(G, -weight), soc=cones,
                                            name="demo")
    print("min total normal force holding 9.81 N, mu = 0.5, three fingers (SOCP):")
    kind = prob.kind
    for name in solvers.available_solvers(kind):
        r = solvers.solve(prob, solver=name)
        print(f"  {name:18s} {r.status.value:20s} total normal {r.objective:9.5f} N   "
              f"residual {r.primal_residual():.1e}   {r.solve_time * 1e3:7.2f} ms")
    return 0


def _solvers(args: argparse.Namespace) -> int:
    for name, info in solvers.BACKENDS.items():
        mark = "yes" if info.installed else "no "
        print(f"{mark}  {name:22s} {' '.join(sorted(info.kinds)):12s} {info.install}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="graspopt", description=__doc__)
    sub = ap.add_subparsers(dest="command", required=True)
    sub.add_parser("demo", help="solve a small grasp-force problem on every installed solver")
    sub.add_parser("solvers", help="list known solvers and whether they are installed")
    return ap


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit code (2 for bad input)."""
    ap = build_parser()
    args = ap.parse_args(argv)
    try:
        return {"demo": _demo, "solvers": _solvers}[args.command](args)
    except GraspOptError as e:
        print(f"graspopt: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
