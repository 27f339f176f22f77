"""graspopt.data: the bundled libraries found from any folder, by a documented lookup."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from graspopt import data
from graspopt.bench import load_set
from graspopt.errors import InvalidInputError

ROOT = Path(__file__).resolve().parents[1]


def test_the_repository_libraries_are_found_from_any_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("GRASPOPT_DATA", raising=False)
    root = data.data_root()
    assert (root / "objects").is_dir() and (root / "ycb" / "sections.json").is_file()
    names = data.object_names()
    assert names == sorted(p.stem for p in (ROOT / "problems/objects").glob("*.json"))
    assert data.task_names() == ["lift_300g"]
    assert data.object_path("triangle_345").read_text() == \
        (ROOT / "problems/objects/triangle_345.json").read_text()
    assert len(load_set("builtin")) == len(names)
    assert len(load_set("ycb", limit=3)) == 3


def test_resolve_paths_names_and_repository_style_paths(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    own = tmp_path / "mine.json"
    own.write_text("{}")
    assert data.resolve(str(own)) == str(own)  # an existing file is itself
    for arg in ("triangle_345", "triangle_345.json", "problems/objects/triangle_345.json"):
        assert Path(data.resolve(arg)).name == "triangle_345.json"
    assert Path(data.resolve("lift_300g", "tasks")).name == "lift_300g.json"
    with pytest.raises(InvalidInputError, match="triangle_345"):  # the message lists names
        data.resolve("no_such_thing")
    with pytest.raises(InvalidInputError, match="folder"):
        data.resolve(str(tmp_path))


def test_the_environment_variable_comes_first_and_a_missing_library_says_what_to_do(
        tmp_path, monkeypatch):
    lib = tmp_path / "lib"
    (lib / "objects").mkdir(parents=True)
    shutil.copy(ROOT / "problems/objects/square.json", lib / "objects" / "only.json")
    monkeypatch.setenv("GRASPOPT_DATA", str(lib))
    assert data.data_root() == lib and data.object_names() == ["only"]
    with pytest.raises(InvalidInputError, match="sections.json is missing"):
        load_set("ycb")
    monkeypatch.setattr(data, "_candidates", lambda: [tmp_path / "nowhere"])
    with pytest.raises(InvalidInputError, match="GRASPOPT_DATA"):
        data.data_root()


def test_the_wheel_ships_every_library_file():
    """setup.py copies these folders into the package: none of problems/ is left out."""
    import ast

    tree = ast.parse((ROOT / "setup.py").read_text())
    libs = next(ast.literal_eval(n.value) for n in ast.walk(tree)
                if isinstance(n, ast.Assign) and getattr(n.targets[0], "id", "") == "LIBRARIES")
    shipped = {p for lib in libs for p in (ROOT / "problems" / lib).glob("*.json")}
    assert shipped == set((ROOT / "problems").rglob("*.json"))
    for p in shipped:
        json.loads(p.read_text())
