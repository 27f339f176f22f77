"""The README is true: the main job prints what it shows; it refers only to files of the
repository; the numbers it quotes beside a results file are in that file.

The same checks for every page of the documentation site, and the code blocks of the
README and the pages run on their own, are in ``tests/test_docs.py``, which reuses the
machinery here (each function takes the text it checks).
"""

from __future__ import annotations

import contextlib
import io
import os
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def code_blocks(lang: str, text: str = README) -> list[tuple[int, str]]:
    """(line number, source) of every fenced ``lang`` block of ``text``, in order."""
    return [(text[: m.start()].count("\n") + 2, m.group(1))
            for m in re.finditer(rf"^```{lang}\n(.*?)^```", text, re.S | re.M)]


def _numbers(text: str) -> list[float]:
    return [float(x) for x in re.findall(r"-?\d+(?:\.\d+)?", text)]


def test_the_main_job_prints_what_the_readme_shows(monkeypatch):
    """The README's command 1 and the output block after it agree (numbers to 1%)."""
    from graspopt.cli import main

    setup = code_blocks("bash")[0][1]
    cmd = next(ln for ln in setup.splitlines() if "graspopt grasp" in ln)
    argv = cmd.split("graspopt grasp", 1)[1].split()
    argv = [a for a in argv if a != "--plot" and not a.endswith(".png")]
    shown = re.search(r"The main\s+job above prints:\n\n```\n(.*?)```", README, re.S).group(1)
    monkeypatch.chdir(ROOT)
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["grasp", *argv]) == 0
    got = buf.getvalue()
    # run without --plot: the block's last line, the figure's, is left out
    want = [ln for ln in shown.splitlines() if not ln.startswith("figure written to ")]
    assert len(want) == len(shown.splitlines()) - 1, "the block shows the figure's line"
    for want_line, got_line in zip(want, got.splitlines(), strict=True):
        assert re.sub(r"-?\d+(?:\.\d+)?", "#", want_line) == \
            re.sub(r"-?\d+(?:\.\d+)?", "#", got_line), (want_line, got_line)
        # finger labels and indices (0, 1, 2) are left out, the rest compared as multisets:
        # a relabelled hand (the same configuration turned by 120 deg) is a tie
        def key(line):
            return sorted(x for x in _numbers(line) if x not in (0.0, 1.0, 2.0))

        for a, b in zip(key(want_line), key(got_line), strict=True):
            assert abs(a - b) <= 0.01 * max(abs(a), abs(b)) + 0.006, (want_line, got_line)


# -- files the README names ------------------------------------------------------------

#: paths the README names that commands create (not files of the repository)
OUTPUTS = {"grasp_report.png", "bench-runs/", "my-run/"}
TOP = r"(?:problems|docs|benchmarks|notebooks|graspopt|tests|\.ci)"
PATH = re.compile(rf"(?<![\w./~-])(\.\./[\w./-]+|/(?:work|home|tmp)/[\w./-]+|{TOP}/[\w./*-]*)"
                  r"|\]\(([^)\s]+)\)")


def named_paths(text: str) -> list[tuple[str, bool]]:
    """(path, whether a Markdown link target) of every repository path ``text`` names,
    anchors (``#...``) dropped; URLs, command outputs and placeholders left out."""
    out = []
    for m in PATH.finditer(text):
        path = (m.group(1) or m.group(2)).rstrip(".,:;")
        if "://" in path or path in OUTPUTS or "<" in path or path.startswith("#"):
            continue
        out.append((path.split("#", 1)[0], m.group(2) is not None))
    return out


def test_the_readme_refers_only_to_files_of_the_repository():
    """Every repository path the README names exists; none points outside (``../``)."""
    bad = [path for path, _ in named_paths(README)
           if path.startswith(("../", "/")) or not list(ROOT.glob(path.rstrip("/")))]
    assert not bad, f"README names files that are not in the repository: {sorted(set(bad))}"


# -- measured numbers --------------------------------------------------------------------

#: Numbers in README sentences that cite a results file but are not measurements:
#: parameters, settings and counts of the set-up, each matched in its context (a regex
#: over the prose that must cover the number) and given its reason.
NOT_MEASURED = [
    (r"relative 1e-6|to 1e-6|1e-7 of the size|d > 1e-7|GEOS needs\s+for a 1e-6",
     "tolerances (settings)"),
    (r"up to 24 edges", "the compiled enumeration's size limit"),
    (r"10 to 10,000 vertices|10,000-vertex", "sizes of the benchmark's polygons"),
    (r"3,000 Halton nodes, 16 neighbours|its 8th query", "roadmap settings"),
    (r"5% Euclidean, 2% time|within 2% go", "shortening tolerances (settings)"),
    (r"steps of 1/128", "the thesis's sweep step"),
    (r"delta = 0\.05", "the thesis's densification factor"),
    (r"On 51 queries", "the benchmark's query count (printed by it too)"),
    (r"five of the\s+eight octants|other three", "counts of a derivation (tested)"),
    (r"78 YCB scans at 21 heights|pybullet's 1,000 random meshes", "data-set counts"),
    (r"144 wrenches on each", "wrenches per object (a setting, printed too)"),
    (r"rank W = 3|3 frictional|fingers=4|Theorem 1", "three or four fingers"),
    (r"6-D", "the dimension of spatial wrenches"),
    (r"256-gon", "a library object's name"),
    (r"of 3,000 to 4,000 vertices", "sizes of polylabel's lake fixtures"),
    (r"45\.9 N for the thesis's hand", "tau_max / l_f of the thesis's hand (a parameter)"),
    (r"from 256 wrenches on", "the routing threshold (a setting)"),
    (r"up to 8 generators|20 contacts|3\^20 sums", "grasp sizes chosen (settings)"),
]

RESULTS = re.compile(r"benchmarks/results/[\w./-]+")
_NUM = r"(\d{1,3}(?:,\d{3})+|\d+(?:\.\d+)?(?:e-?\d+)?)"
#: a unit after a number: physical ones must match the file's (or its table's header)
_UNIT = r"(?:\s?(ms|us|s|N m|N|rad|mm|%|x|times)(?![\w]))?"
NUMBER = re.compile(rf"(?<![\w.^/-]){_NUM}(th|st|nd|rd)?(?![\w.]*\d){_UNIT}")
FILE_NUMBER = re.compile(rf"(?<![\w.-]){_NUM}(?![\w.]*\d|-[a-z]){_UNIT}")
PHYSICAL = {"ms", "us", "s", "N m", "N", "rad", "mm", "%"}


def _paragraphs(text: str) -> list[str]:
    """Prose paragraphs and list items, code blocks removed."""
    text = re.sub(r"^```.*?^```", "", text, flags=re.S | re.M)
    out = []
    for para in re.split(r"\n\s*\n", text):
        out += [p for p in re.split(r"\n(?=- )", para) if p.strip()]
    return out


def _file_numbers(paths: list[Path]) -> list[tuple[str, str, bool]]:
    """(number, unit after it, whether in a table row) of every number a file printed,
    not counting parts of names, versions or hyphenated words ("2-core")."""
    out = []
    for p in paths:
        for line in p.read_text().splitlines():
            table = line.lstrip().startswith("|")
            out += [(m.group(1).replace(",", ""), m.group(2) or "", table)
                    for m in FILE_NUMBER.finditer(line)]
    return out


def _printed(value: str, unit: str, file_numbers) -> bool:
    """Whether ``value`` (as the README writes it, with ``unit``) is one the file printed:
    equal, or the file's number rounded to the README's digits; a physical unit must be
    the file's too (or the number sits in a table, whose header carries the unit)."""
    v = value.replace(",", "")
    dec = len(v.split(".")[1]) if "." in v and "e" not in v else 0
    x = float(v)
    for f, funit, table in file_numbers:
        if unit in PHYSICAL and not (funit == unit or table):
            continue
        y = float(f)
        if f == v or (dec and round(y, dec) == x) or (not dec and "e" not in v and
                                                       "." not in f and y == x):
            return True
        if not dec and "e" not in v and round(y) == x and "." in f and abs(y) >= 10:
            return True
    return False


def _exempt_spans(prose: str) -> list[tuple[int, int]]:
    return [m.span() for pat, _ in NOT_MEASURED for m in re.finditer(pat, prose)]


def claims(text: str = README) -> list[tuple[str, str, str, list[Path]]]:
    """(number, unit, paragraph, cited files) for each number of a paragraph of ``text``
    citing results files (code spans, powers of ten and exempt contexts left out)."""
    out = []
    for para in _paragraphs(text):
        cited = RESULTS.findall(para)
        if not cited:
            continue
        files = []
        for c in cited:
            p = ROOT / c.rstrip(".`):,")
            files += sorted(p.rglob("*.md")) if p.is_dir() else [p]
        prose = " ".join(re.sub(r"`[^`]*`", " ", para).split())  # code spans: names
        prose = re.sub(r"10\^-?\d+", " ", prose)  # powers of ten: sizes chosen, not measured
        prose = re.sub(r"(\d)-(\d)", r"\1 to \2", prose)  # ranges: both ends are claims
        prose = re.sub(r"(Figs?|section|Theorem|eq\.?|Table)\s+[\d.a-z]+(\s+to\s+[\d.a-z]+)?",
                       " ", prose)
        spans = _exempt_spans(prose)
        for m in NUMBER.finditer(prose):
            if not any(a <= m.start() and m.end() <= b for a, b in spans):
                out.append((m.group(1), m.group(3) or "", para, files))
    return out


def test_cited_results_files_exist():
    missing = sorted({c for _, _, para, _ in claims() for c in RESULTS.findall(para)
                      if not (ROOT / c.rstrip(".`):,")).exists()})
    assert not missing, missing


def test_every_number_quoted_beside_a_results_file_is_in_that_file():
    """A number in a README paragraph that cites ``benchmarks/results/...`` must be one
    the cited file printed (to the README's rounding), unless whitelisted above as not
    a measurement."""
    bad = []
    for value, unit, para, files in claims():
        if not _printed(value, unit, _file_numbers([f for f in files if f.exists()])):
            bad.append(f"{value} {unit}".strip() + f" in: {' '.join(para.split())[:80]}...")
    assert not bad, "README numbers not in the results they cite:\n" + "\n".join(bad)


def test_the_number_check_can_fail():
    assert _printed("0.29", "s", [("0.291", "s", False)])
    assert _printed("1,008", "", [("1008", "", False)])
    assert _printed("0.67", "ms", [("0.67", "", True)])  # a table cell: unit in the header
    assert not _printed("0.4", "s", [("0.29", "s", False)])
    assert not _printed("34", "x", [("10.6", "x", False)])
    assert not _printed("2", "s", [("2", "%", False)])  # "about 2 s" is not "within 2%"


@pytest.mark.skipif(os.environ.get("GRASPOPT_README_ONLY") == "1", reason="quick mode")
def test_notebooks_named_by_the_readme_exist():
    for name in re.findall(r"notebooks/[\w_]+\.ipynb", README):
        assert (ROOT / name).exists(), name
