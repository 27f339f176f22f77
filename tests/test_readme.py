"""The README is true: its snippets run as written, in order; the main job prints what
it shows; it refers only to files of the repository; its measured numbers are in
the results files it cites.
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


def code_blocks(lang: str) -> list[tuple[int, str]]:
    """(line number, source) of every fenced ``lang`` block, in order."""
    return [(README[: m.start()].count("\n") + 2, m.group(1))
            for m in re.finditer(rf"^```{lang}\n(.*?)^```", README, re.S | re.M)]


def test_every_python_snippet_runs_in_order(monkeypatch):
    """One namespace, top to bottom, from the repository root, as a reader would paste them."""
    import matplotlib

    matplotlib.use("Agg")
    monkeypatch.chdir(ROOT)
    blocks = code_blocks("python")
    assert len(blocks) >= 7
    ns: dict = {"__name__": "__readme__"}
    for line, src in blocks:
        try:
            exec(compile(src, f"README.md:{line}", "exec"), ns)  # noqa: S102
        except Exception as e:  # noqa: BLE001
            pytest.fail(f"README snippet at line {line} fails: {type(e).__name__}: {e}")
    # the running example goes all the way: grasp, IK, forces
    assert ns["g"].info["closure"].closed
    assert len(ns["sols"]) > 0 and ns["d"].feasible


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
    for want_line, got_line in zip(shown.splitlines(), got.splitlines(), strict=True):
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


def test_the_readme_refers_only_to_files_of_the_repository():
    """Every repository path the README names exists; none points outside (``../``)."""
    bad = []
    for m in PATH.finditer(README):
        path = (m.group(1) or m.group(2)).rstrip(".,:;")
        if "://" in path or path in OUTPUTS or "<" in path:
            continue
        if path.startswith(("../", "/")) or not list(ROOT.glob(path.rstrip("/"))):
            bad.append(path)
    assert not bad, f"README names files that are not in the repository: {sorted(set(bad))}"


# -- measured numbers --------------------------------------------------------------------

#: Numbers in README sentences that cite a results file but are not measurements:
#: parameters, settings and counts of the set-up. Each needs its reason.
NOT_MEASURED = {
    "1e-6": "the residual tolerance of the solver layer",
    "1e-7": "the closure threshold / the search tolerance",
    "24": "the compiled enumeration's size limit (edges and reflex vertices)",
    "10": "vertex counts of the noisy stars and convex polygons (10 to 10,000)",
    "10,000": "vertex counts of the noisy stars and convex polygons (10 to 10,000)",
    "3,000": "roadmap nodes (a setting)",
    "16": "roadmap neighbours (a setting)",
    "8th": "the query from which the roadmap table answers (a setting)",
    "5%": "the Euclidean shortening tolerance (a setting)",
    "2%": "the time shortening tolerance (a setting)",
    "1/128": "the thesis's sweep step",
    "0.05": "the thesis's densification factor",
    "0.3": "the benchmark's load in kg (a setting)",
    "45.9": "the fingertip force limit of the thesis hand (3.5 N m / 0.0762 m)",
    "2": "the second of the set-up commands / 2-D",
    "3": "three fingers / three contacts",
    "6": "6-D wrenches",
    "78": "the YCB scans (a data-set count)",
    "21": "the slicing heights of the YCB scans (a data-set setting)",
    "1,000": "pybullet's random meshes (a data-set count)",
    "144": "wrenches per object in the force benchmark (a setting, printed by it too)",
}

RESULTS = re.compile(r"benchmarks/results/[\w./-]+")
NUMBER = re.compile(r"(?<![\w.^/-])(\d{1,3}(?:,\d{3})+|\d+(?:\.\d+)?(?:e-?\d+)?)"
                    r"(%|x|th|st|nd|rd)?(?![\w.]*\d)")


def _paragraphs(text: str) -> list[str]:
    """Prose paragraphs and list items, code blocks and code spans removed."""
    text = re.sub(r"^```.*?^```", "", text, flags=re.S | re.M)
    out = []
    for para in re.split(r"\n\s*\n", text):
        out += [p for p in re.split(r"\n(?=- )", para) if p.strip()]
    return out


def _file_numbers(paths: list[Path]) -> list[str]:
    out = []
    for p in paths:
        out += re.findall(r"\d+(?:\.\d+)?(?:e-?\d+)?", p.read_text().replace(",", ""))
    return out


def _printed(value: str, file_numbers: list[str]) -> bool:
    """Whether ``value`` (as the README writes it) is one the file printed: equal, or the
    file's number rounded to the README's digits."""
    v = value.replace(",", "")
    dec = len(v.split(".")[1]) if "." in v and "e" not in v else 0
    x = float(v)
    for f in file_numbers:
        y = float(f)
        if f == v or (dec and round(y, dec) == x) or (not dec and "e" not in v and
                                                       "." not in f and y == x):
            return True
        if not dec and "e" not in v and round(y) == x and "." in f and abs(y) >= 10:
            return True
    return False


def claims() -> list[tuple[str, str, list[Path]]]:
    """(number, paragraph, cited files) for each number of a paragraph citing results."""
    out = []
    for para in _paragraphs(README):
        cited = RESULTS.findall(para)
        if not cited:
            continue
        files = []
        for c in cited:
            p = ROOT / c.rstrip(".`):,")
            files += sorted(p.rglob("*.md")) if p.is_dir() else [p]
        prose = re.sub(r"`[^`]*`", " ", para)  # code spans: names, not numbers
        prose = re.sub(r"10\^-?\d+", " ", prose)  # powers of ten: sizes chosen, not measured
        prose = re.sub(r"(\d)-(\d)", r"\1 to \2", prose)  # ranges: both ends are claims
        prose = re.sub(r"(Figs?|section|Theorem|eq\.?|Table)\s+[\d.a-z]+(\s+to\s+[\d.a-z]+)?",
                       " ", prose)
        for m in NUMBER.finditer(prose):
            out.append((m.group(1) + (m.group(2) or ""), para, files))
    return out


def test_cited_results_files_exist():
    missing = sorted({c for _, para, _ in claims() for c in RESULTS.findall(para)
                      if not (ROOT / c.rstrip(".`):,")).exists()})
    assert not missing, missing


def test_every_number_quoted_beside_a_results_file_is_in_that_file():
    """A number in a README paragraph that cites ``benchmarks/results/...`` must be one
    the cited file printed (to the README's rounding), unless whitelisted above as not
    a measurement."""
    bad = []
    for value, para, files in claims():
        if value in NOT_MEASURED or value.rstrip("%x") in NOT_MEASURED:
            continue
        nums = _file_numbers([f for f in files if f.exists()])
        if not _printed(value.rstrip("%x").rstrip("thsndr") or value, nums):
            bad.append(f"{value!r} in: {' '.join(para.split())[:90]}...")
    assert not bad, "README numbers not in the results they cite:\n" + "\n".join(bad)


def test_the_number_check_can_fail(tmp_path):
    assert _printed("0.29", ["0.291"]) and _printed("1,008", ["1008"])
    assert not _printed("0.4", ["0.29"]) and not _printed("34", ["10.6"])


@pytest.mark.skipif(os.environ.get("GRASPOPT_README_ONLY") == "1", reason="quick mode")
def test_notebooks_named_by_the_readme_exist():
    for name in re.findall(r"notebooks/[\w_]+\.ipynb", README):
        assert (ROOT / name).exists(), name
