"""Re-run benchmark scripts on two trees, interleaved, and compare their tables cell by cell.

The machine's speed drifts (a shared 2-core host), so a benchmark re-run on new code
is compared with the old code run in the same minutes, not with a committed file of
another day. For each script, the rounds run ``old, new, old, new, ...``; each table
cell that is a number becomes the ratio new / old of the medians over the rounds,
and each cell that is text (an answer: an object name, a status, an agreement) is
compared for identity.

Run: ``python benchmarks/side_by_side.py --old DIR --new DIR --scripts closure.py
pipeline_latency.py [--rounds 2] [--keep DIR] [--out FILE]``, or tabulate outputs
already written by such rounds with ``--tabulate DIR`` (files ``NAME_old_K.md`` and
``NAME_new_K.md``).
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import script_main  # noqa: E402


def _rows(path: Path) -> list[list[str]]:
    return [[c.strip() for c in line.strip().strip("|").split("|")]
            for line in path.read_text().splitlines()
            if line.startswith("|") and not line.startswith("|---")]


def _number(cell: str) -> float | None:
    try:
        return float(cell.split()[0].replace(",", ""))
    except (ValueError, IndexError):
        return None


def compare(old: list[Path], new: list[Path]) -> tuple[list[str], int, int]:
    """The table of new/old ratios, the number of answer cells and how many differ."""
    tables_old, tables_new = [_rows(p) for p in old], [_rows(p) for p in new]
    out, answers, differ = [], 0, 0
    for k, row in enumerate(tables_old[0]):
        cells = []
        for j, cell in enumerate(row):
            o = [_number(t[k][j]) for t in tables_old]
            n = [_number(t[k][j]) for t in tables_new]
            texts_new = {t[k][j] for t in tables_new}
            if k == 0 or j == 0 or None in o + n:
                if k > 0:
                    answers += 1
                    differ += texts_new != {cell}
                cells.append(cell if texts_new == {cell} else f"{cell} / {sorted(texts_new)}")
            elif statistics.median(o) == 0:
                cells.append("0" if statistics.median(n) == 0 else "from 0")
            else:
                cells.append(f"{statistics.median(n) / statistics.median(o):.2f}x")
        out.append("| " + " | ".join(cells) + " |")
        if k == 0:
            out.append("|" + "---|" * len(row))
    return out, answers, differ


def _tables(keep: Path, names: list[str], rounds: int) -> str:
    lines = []
    for name in names:
        stem = Path(name).stem
        old = sorted(keep.glob(f"{stem}_old_*.md"))[:rounds]
        new = sorted(keep.glob(f"{stem}_new_*.md"))[:rounds]
        if not old or len(old) != len(new):
            raise SystemExit(f"side_by_side: no matching old/new outputs of {stem} in {keep}")
        if any(len(_rows(p)) != len(_rows(old[0])) for p in old + new):
            raise SystemExit(f"side_by_side: {stem}: the tables differ in shape; "
                             "compare the files by hand")
        table, answers, differ = compare(old, new)
        lines += [f"## {stem} ({len(old)} rounds each)", "",
                  f"Answer cells (text, not times): {answers}, differing: {differ}.", "",
                  *table, ""]
    return "\n".join(lines)


def run(old: str | None, new: str | None, scripts: list[str], rounds: int,
        keep: str | None, tabulate: str | None) -> str:
    if tabulate:
        names = scripts or sorted({p.name.split("_old_")[0] for p in
                                   Path(tabulate).glob("*_old_*.md")})
        return _head(names, rounds, "tabulated from " + tabulate) + _tables(
            Path(tabulate), names, rounds)
    if not (old and new and scripts):
        raise SystemExit("side_by_side: give --old, --new and --scripts (or --tabulate DIR)")
    dest = Path(keep or "/tmp/side_by_side")
    dest.mkdir(parents=True, exist_ok=True)
    for i in range(1, rounds + 1):
        for name in scripts:
            for side, tree in (("old", old), ("new", new)):
                env = dict(os.environ, PYTHONPATH=tree)
                outp = dest / f"{Path(name).stem}_{side}_{i}.md"
                subprocess.run([sys.executable, str(Path(tree) / "benchmarks" / name),
                                "--out", str(outp)], cwd=tree, env=env, check=True,
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return _head(scripts, rounds, f"old = {_rev(old)}, new = {_rev(new)}") + _tables(
        dest, scripts, rounds)


def _rev(tree: str) -> str:
    """The tree's commit (short), or its folder's name when it is not a git checkout."""
    r = subprocess.run(["git", "-C", tree, "rev-parse", "--short", "HEAD"],
                       capture_output=True, text=True)
    return r.stdout.strip() or Path(tree).name


def _head(names, rounds, what) -> str:
    return "\n".join([
        "# Side by side: benchmark re-runs against the old code in the same minutes", "",
        f"python {sys.version.split()[0]}; scripts {', '.join(names)}; {rounds} interleaved "
        f"rounds ({what}). Each time cell is new / old of the medians over the rounds "
        "(below 1: the new code is faster); text cells are answers and must be equal.", "", ""])


def main(argv=None) -> int:
    options = [("--old", {"default": None}), ("--new", {"default": None}),
               ("--scripts", {"nargs": "*", "default": []}),
               ("--rounds", {"type": int, "default": 2}),
               ("--keep", {"default": None}), ("--tabulate", {"default": None})]
    return script_main(__doc__, run, options, argv)


if __name__ == "__main__":
    sys.exit(main())
