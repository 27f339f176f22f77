"""What every benchmark script shares: its command line and where the report goes, and
the before tree of a side-by-side run (a ``git archive`` of a revision, and a worker
process that imports the code of that tree)."""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def script_main(doc: str, run: Callable[..., str], options: Sequence[tuple] = (),
                argv: Sequence[str] | None = None) -> int:
    """Parse ``--out`` and the script's ``options`` ((flag, argparse kwargs) pairs),
    call ``run`` with the parsed options as keywords, print the report and write it to
    ``--out`` when given."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    for flag, kw in options:
        ap.add_argument(flag, **kw)
    ap.add_argument("--out", default=None, help="also write the report to this file")
    args = vars(ap.parse_args(argv))
    out = args.pop("out")
    report = run(**args)
    print(report)
    if out:
        with open(out, "w") as f:
            f.write(report + "\n")
    return 0


def export_tree(rev: str, dest: Path) -> Path:
    """A clean tree of ``rev`` extracted into ``dest`` (git archive: no worktree, the
    repository untouched); returns ``dest``."""
    tar = subprocess.run(["git", "-C", str(ROOT), "archive", rev], check=True,
                         capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(dest)], input=tar, check=True)
    return dest


def run_in_tree(tree: Path, module: str, call: str):
    """``module.call`` (a benchmark script under ``benchmarks/`` and a call expression on
    it) in a fresh process importing graspopt from ``tree``; its JSON-printed value."""
    env = dict(os.environ, PYTHONPATH=str(tree))
    code = (f"import sys, json; sys.path.insert(0, {str(ROOT / 'benchmarks')!r}); "
            f"import {module} as c; print(json.dumps(c.{call}))")
    r = subprocess.run([sys.executable, "-c", code], env=env, cwd=str(tree),
                       capture_output=True, text=True)
    if r.returncode:
        raise RuntimeError(f"{module}.{call} in {tree} failed:\n{r.stderr[-2000:]}")
    return json.loads(r.stdout.strip().splitlines()[-1])
