"""MkDocs hooks.

- The notebooks of ``notebooks/`` are the site's tutorials. They stay where the test suite
  runs them, outside ``docs/``; the site adds them as pages ``notebooks/<name>.ipynb``
  (mkdocs-jupyter renders them with their stored outputs, without executing them).
- The docstrings' Sphinx roles (``:func:`graspopt.as_mesh```) become code, linked to the
  reference entry when there is one (mkdocs-autorefs resolves the link, or leaves the code).
"""

from __future__ import annotations

import ast
import functools
import re
from pathlib import Path

from mkdocs.plugins import event_priority
from mkdocs.structure.files import File

ROOT = Path(__file__).resolve().parents[1]

#: a Sphinx role as the docstring renders it: the name in a code element or in backticks
ROLE = re.compile(r":(?:func|meth|class|mod|attr|data|exc|obj):"
                  r"(?:<code>~?([^<]+)</code>|`~?([^`]+)`)")


@event_priority(100)  # before mkdocs-jupyter's, which turns them into pages
def on_files(files, config):
    for nb in sorted((ROOT / "notebooks").glob("*.ipynb")):
        files.append(File(f"notebooks/{nb.name}", str(ROOT), config["site_dir"],
                          config["use_directory_urls"]))
    return files


@functools.cache
def _lazy() -> dict[str, str]:
    """graspopt's public name -> its module (``_LAZY`` of ``graspopt/__init__.py``, read
    from the source: the build needs no installed graspopt)."""
    tree = ast.parse((ROOT / "graspopt" / "__init__.py").read_text())
    for node in tree.body:
        if isinstance(node, ast.AnnAssign | ast.Assign):
            targets = [node.target] if isinstance(node, ast.AnnAssign) else node.targets
            if any(isinstance(t, ast.Name) and t.id == "_LAZY" for t in targets):
                return ast.literal_eval(node.value)
    return {}


def _identifier(name: str) -> str:
    """``graspopt.X`` of a lazy public name -> where its entry is (``graspopt.mic.X``)."""
    head, _, rest = name.removeprefix("graspopt.").partition(".")
    if name.startswith("graspopt.") and head in _lazy():
        return f"graspopt{_lazy()[head]}.{head}" + (f".{rest}" if rest else "")
    return name


def on_page_content(html, page, config, files):
    def link(m: re.Match) -> str:
        name = m.group(1) or m.group(2)
        ident = _identifier(name.removesuffix("()"))
        return f'<autoref identifier="{ident}" optional><code>{name}</code></autoref>'

    return ROLE.sub(link, html)
