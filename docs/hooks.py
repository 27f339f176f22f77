"""MkDocs hooks: the notebooks of ``notebooks/`` are the site's tutorials.

They stay where the test suite runs them, outside ``docs/``; the site adds them as pages
``notebooks/<name>.ipynb`` (mkdocs-jupyter renders them with their stored outputs, without
executing them).
"""

from __future__ import annotations

from pathlib import Path

from mkdocs.plugins import event_priority
from mkdocs.structure.files import File

ROOT = Path(__file__).resolve().parents[1]


@event_priority(100)  # before mkdocs-jupyter's, which turns them into pages
def on_files(files, config):
    for nb in sorted((ROOT / "notebooks").glob("*.ipynb")):
        files.append(File(f"notebooks/{nb.name}", str(ROOT), config["site_dir"],
                          config["use_directory_urls"]))
    return files
