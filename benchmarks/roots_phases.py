"""Where the triangle IK's compiled root finder spends its time, phase by phase.

``roots_small`` (``graspopt/hand/_triangle_jit.py``) on the 3,000 triangles of
``benchmarks/candidates.py``'s triangle case (1,000 candidates of triangle_345, the cyclic
labellings), for a git revision's kernel and this tree's. Each kernel's source is
compiled four times (numba, uncached), with phases switched off by editing its
``_arc_roots``: all of it; without the golden-section searches of the dips (the
Lipschitz proofs still run); without the dips (no proof, no search); without the dips
and the bisections (the arcs and the samples only). The differences are each phase's
time: the samples (and the arcs), the bisections of the sign changes, the proofs, the
searches. Times are the smallest thread CPU time over the rounds, the variants
interleaved (the machine is shared). Then the calls each phase makes (this tree's
kernel run uncompiled, its functions counted): bisections, proofs (held or not), searches
and what they found, evaluations of g of each kind.

Run: ``python benchmarks/roots_phases.py [--base-rev REV] [--rounds 15] [--out FILE]``
from the repository root.
"""

from __future__ import annotations

import collections
import importlib.util
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

if __package__ in (None, ""):
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from common import script_main  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
KERNEL = "graspopt/hand/_triangle_jit.py"
#: the variants: name, the edits' switches (SKIP_EXT: no search; SKIP_DIP: no dip at all;
#: SKIP_BIS: no bisection of a sign change)
VARIANTS = (("all", ()), ("no searches", ("SKIP_EXT",)), ("no dips", ("SKIP_DIP",)),
            ("samples only", ("SKIP_DIP", "SKIP_BIS")))


def _source(rev: str | None) -> str:
    if rev is None:
        return (ROOT / KERNEL).read_text()
    return subprocess.run(["git", "-C", str(ROOT), "show", f"{rev}:{KERNEL}"], check=True,
                          capture_output=True, text=True).stdout


def _edit(src: str, skips: tuple) -> str:
    """The kernel's source, uncached, with ``_arc_roots``' phases behind switches."""
    src = src.replace("from .._jit import njit", "from numba import njit")
    src = src.replace("from .._libm import", "from graspopt._libm import")
    src = src.replace("cache=True, ", "")
    flags = "".join(f"{k} = {k in skips}\n" for k in ("SKIP_BIS", "SKIP_DIP", "SKIP_EXT"))
    head = "@njit(nogil=True)\ndef _arc_roots("
    edits = [(head, flags + "\n\n" + head),
             ("            if np.sign(ga) * np.sign(gb) < 0 or (gb == 0 and ga != 0):\n",
              "            if (np.sign(ga) * np.sign(gb) < 0 or (gb == 0 and ga != 0)) "
              "and not SKIP_BIS:\n"),
             ("        for i in range(1, k - 1):\n            ab, sg",
              "        for i in range(1, k - 1):\n            if SKIP_DIP:\n                break\n"
              "            ab, sg"),
             ("(nothing to find)\n", "(nothing to find)\n            if SKIP_EXT:\n"
              "                continue\n")]
    for old, new in edits:
        if src.count(old) != 1:
            raise RuntimeError(f"the kernel's source has changed: {old!r}")
        src = src.replace(old, new)
    return src


def _module(src: str, name: str):
    path = Path(tempfile.mkdtemp()) / f"{name}.py"
    path.write_text(src)
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _triangles():
    """The candidates' 3,000 triangles (``ik_roots._candidates``'s) and rho."""
    from ik_roots import _candidates

    import graspopt as go

    H = go.MDH.thesis()
    return np.ascontiguousarray(_candidates()), H.axis_radius / H.crank_length


def _counts(L, rho) -> dict:
    """This tree's kernel run uncompiled, its calls counted (by caller)."""
    src = (ROOT / KERNEL).read_text().replace("from .._jit import njit",
                                              "def njit(*a, **k):\n    return (lambda f: f) "
                                              "if not a or not callable(a[0]) else a[0]")
    src = src.replace("from .._libm import", "from graspopt._libm import")
    mod = _module(src, "roots_counted")
    cnt: collections.Counter = collections.Counter()
    ctx = ["top"]

    def wrap(name):
        f = getattr(mod, name)

        def w(*a):
            cnt[(name, ctx[-1])] += 1
            if name not in ("above", "_extremum", "_bisect"):
                return f(*a)
            ctx.append(name)
            try:
                r = f(*a)
            finally:
                ctx.pop()
            if name == "above":
                cnt[("above held", bool(r))] += 1
            if name == "_extremum":
                cnt[("search found", int(r - a[12]))] += 1
            return r
        setattr(mod, name, w)

    for n in ("_gf", "_g", "_side", "_g_all", "_g_fast", "lipschitz", "above", "_extremum",
              "_bisect", "_arc_roots"):
        if hasattr(mod, n):
            wrap(n)
    mod.roots_small(L, rho, 32, 64)
    return dict(cnt)


def run(base_rev: str | None = None, rounds: int = 15) -> str:
    rev = base_rev or subprocess.run(["git", "-C", str(ROOT), "merge-base", "HEAD", "main"],
                                     check=True, capture_output=True,
                                     text=True).stdout.strip()
    L, rho = _triangles()
    mods = {}
    for side, r in (("before", rev), ("after", None)):
        src = _source(r)
        for i, (name, skips) in enumerate(VARIANTS):
            m = _module(_edit(src, skips), f"roots_{side}_{i}")
            m.roots_small(L, rho, 32, 64)
            mods[(side, name)] = m
    best = dict.fromkeys(mods, np.inf)
    for _ in range(rounds):
        for key, m in mods.items():
            t0 = time.thread_time()
            m.roots_small(L, rho, 32, 64)
            best[key] = min(best[key], time.thread_time() - t0)
    ms = {k: 1e3 * v for k, v in best.items()}
    lines = ["# The triangle root finder's time by phase", "",
             f"python {platform.python_version()}, numpy {np.__version__}, "
             f"{platform.machine()}, 2 cores shared with other jobs; before = `{KERNEL}` at "
             f"`{rev[:12]}`, after = this tree; `roots_small` on the {len(L):,} triangles of "
             f"`candidates.py`'s triangle case; the smallest thread CPU time of {rounds} "
             "interleaved rounds per variant (ms).", "",
             "| phase | before ms | after ms |", "|---|---|---|"]
    rows = [("the arcs and the samples", "samples only", None),
            ("the bisections of the sign changes", "no dips", "samples only"),
            ("the dips' Lipschitz proofs", "no searches", "no dips"),
            ("the dips' golden-section searches", "all", "no searches"),
            ("all of `roots_small`", "all", None)]
    for label, a, b in rows:
        vals = [ms[(s, a)] - (ms[(s, b)] if b else 0.0) for s in ("before", "after")]
        lines.append(f"| {label} | {vals[0]:.1f} | {vals[1]:.1f} |")
    cnt = _counts(L, rho)
    lines += ["", "## The calls (this tree's kernel, uncompiled, counted by caller)", "",
              "| call | caller | count |", "|---|---|---|"]
    for (name, where), v in sorted(cnt.items(), key=lambda kv: (str(kv[0][0]),
                                                                  str(kv[0][1]))):
        lines.append(f"| `{name}` | {where} | {v:,} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    options = [("--base-rev", {"default": None, "help": "the before revision (default: the "
                               "merge-base of HEAD and main)"}),
               ("--rounds", {"type": int, "default": 15, "help": "interleaved rounds"})]
    return script_main(__doc__, run, options, argv)


if __name__ == "__main__":
    sys.exit(main())
