"""The house's rules, checked: import-linter's contracts in pyproject.toml (layers, no
cycles, private modules) are kept; docs/architecture.md's layer table is the layers
contract; docs/architecture.md names every module of the package."""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "graspopt"
ARCHITECTURE = ROOT / "docs" / "architecture.md"

LINT = ("import sys; from importlinter.cli import lint_imports_command; "
        "sys.exit(lint_imports_command())")


def _contracts() -> list[dict]:
    with open(ROOT / "pyproject.toml", "rb") as f:
        return tomllib.load(f)["tool"]["importlinter"]["contracts"]


def test_the_import_contracts_are_kept():
    """``lint-imports`` from this interpreter on this checkout: every contract kept, or
    the test fails with import-linter's report of the broken one."""
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    r = subprocess.run([sys.executable, "-c", LINT, "--no-cache", "--no-logo"], cwd=ROOT,
                       env=env, capture_output=True, text=True, timeout=300)
    report = r.stdout + r.stderr
    assert r.returncode == 0, "import-linter: a contract is broken\n" + report
    kept = re.search(r"Contracts: (\d+) kept, (\d+) broken", report)
    assert kept and int(kept[1]) == len(_contracts()) and kept[2] == "0", report


def _doc_layers() -> list[str]:
    """The layer column of docs/architecture.md's table under "## Layers", highest first
    (the table lists them from the bottom up, as they are read)."""
    text = ARCHITECTURE.read_text()
    section = text.split("## Layers", 1)[1].split("\n## ", 1)[0]
    rows = [ln for ln in section.splitlines() if ln.startswith("|")][2:]  # header, rule
    layers = []
    for row in rows:
        cell = row.split("|")[1]
        names = re.findall(r"`([^`]+)`", cell)
        assert names, f"a layer row without a layer name: {row}"
        layers.append(" | ".join(names))
    return layers[::-1]


def test_the_architecture_table_is_the_layers_contract():
    (layers,) = [c["layers"] for c in _contracts() if c["type"] == "layers"]
    want = [" | ".join(sorted(s.strip() for s in layer.split("|"))) for layer in layers]
    got = [" | ".join(sorted(s.strip().removesuffix(".py").removesuffix("/")
                             for s in layer.split("|"))) for layer in _doc_layers()]
    assert got == want, ("docs/architecture.md's layer table (bottom row first) differs from "
                         f"pyproject.toml's layers contract:\n doc:      {got}\n contract: {want}")


def _modules() -> list[str]:
    """Every module of the package as a path below graspopt/ (packages as ``name/``)."""
    out = []
    for f in sorted(PACKAGE.rglob("*.py")):
        rel = f.relative_to(PACKAGE).as_posix()
        if "__pycache__" in rel or rel == "__init__.py":
            continue
        out.append(rel[: -len("__init__.py")] if rel.endswith("/__init__.py") else rel)
    return out


def test_the_architecture_names_every_module():
    """Each module appears in docs/architecture.md as `path` below graspopt/ (``cli/warm.py``;
    a package as ``cli/``): a new module without its line in the map fails here."""
    text = ARCHITECTURE.read_text()
    named = set(re.findall(r"`([^`\s]+)`", text))
    missing = [m for m in _modules() if m not in named]
    assert not missing, ("docs/architecture.md does not name these modules of graspopt/ "
                         f"(add each, with what it owns): {missing}")


def test_the_architecture_states_its_rules():
    """The rules are in the repository's own page, not deferred to a file outside it."""
    text = ARCHITECTURE.read_text()
    assert "../shared" not in text and "## Rules" in text
