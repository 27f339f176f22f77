"""Campaign 3: bad files: task JSON, polygon files, mesh files (STL, PLY, OBJ).

Each file is written to a temporary folder and read by the public reader
(``graspopt.forces.load_task``, ``go.as_object``, ``go.as_mesh``) and by the command's
readers (``graspopt.cli.inputs``: ``load_task_file``, ``load_object``). A bad file must
be a GraspOptError (the command's readers: a GraspOptError or the one-line exit of
``SystemExit``); a repairable mesh (reversed faces, a few duplicated faces, a solid
nested in a solid) must give the solid's volume (else ``silent wrong``).
"""

from __future__ import annotations

import functools
import json
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
from campaign_common import Outcome, judge

import graspopt as go

BOX = (0.04, 0.06, 0.1)  # m


def _cli(fn: Callable[[str], Any], path: str) -> Any:
    """A command reader: its SystemExit (the command's one-line refusal) as a
    GraspOptError, so that it counts as a refusal."""
    try:
        return fn(path)
    except SystemExit as e:
        raise go.InvalidInputError(f"command refused: {e}") from None


def _task_files(d: Path) -> Iterator[tuple[str, str, bool]]:
    good = {"mass": 0.3, "com": [0, 0, 0], "gravity": [0, 0, -1], "limits": {"mu": 0.5}}
    yield "valid.json", json.dumps(good), True
    yield "nan.json", json.dumps(good).replace("0.3", "NaN"), False
    yield "inf.json", json.dumps(good).replace("0.3", "Infinity"), False
    yield "negative_mass.json", json.dumps({**good, "mass": -1}), False
    yield "string_mass.json", json.dumps({**good, "mass": "x"}), False
    yield "bool_mass.json", json.dumps({**good, "mass": True}), False
    yield "com_4d.json", json.dumps({**good, "com": [0, 0, 0, 0]}), False
    yield "fmin_over_fmax.json", json.dumps({**good, "limits": {"f_min": 5, "f_max": 1}}), False
    yield "unknown_limit.json", json.dumps({**good, "limits": {"fmax": 5}}), False
    yield "limits_list.json", json.dumps({**good, "limits": [1, 2]}), False
    yield "not_json.json", "{mass: 0.3", False
    yield "empty.json", "", False
    yield "array.json", "[1, 2, 3]", False
    yield "deep.json", "[" * 100_000 + "]" * 100_000, False
    yield "deep_mass.json", '{"mass": ' + "[" * 100_000 + "0.3" + "]" * 100_000 + "}", False
    yield "binary.json", "\udcff\udcfe", False


def _polygon_files() -> Iterator[tuple[str, str, bool]]:
    sq = [[0, 0], [0.05, 0], [0.05, 0.05], [0, 0.05]]
    yield "valid.json", json.dumps({"exterior": sq}), True
    yield "valid.wkt", "POLYGON ((0 0, 0.05 0, 0.05 0.05, 0 0.05, 0 0))", True
    yield "valid.geojson", json.dumps({"type": "Polygon", "coordinates": [sq + [sq[0]]]}), True
    yield "nan.json", json.dumps({"exterior": sq}).replace("0.05", "NaN", 1), False
    yield "inf.geojson", json.dumps({"type": "Polygon", "coordinates": [
        sq + [sq[0]]]}).replace("0.05", "Infinity", 1), False
    yield "bowtie.wkt", "POLYGON ((0 0, 1 1, 1 0, 0 1, 0 0))", False
    yield "garbage.wkt", "POLYGON ((0 0, 1", False
    yield "point.wkt", "POINT (0 0)", False
    yield "strings.json", json.dumps({"exterior": [["a", "b"], [1, 0], [0, 1]]}), False
    yield "ragged.json", json.dumps({"exterior": [[0, 0], [1], [0, 1, 2]]}), False
    yield "two_points.json", json.dumps({"exterior": [[0, 0], [1, 0]]}), False
    yield "huge.json", json.dumps({"exterior": (np.array(sq) * 1e200).tolist()}), False
    yield "hole_outside.json", json.dumps({"exterior": sq, "holes": [
        [[1, 1], [2, 1], [2, 2]]]}), False
    yield "empty.json", "", False
    yield "deep.json", '{"exterior": ' + "[" * 100_000 + "]" * 100_000 + "}", False


def _box_arrays() -> tuple[np.ndarray, np.ndarray]:
    import trimesh

    b = trimesh.creation.box(BOX).subdivide().subdivide()  # 192 faces: 1 is 0.5 %
    return np.asarray(b.vertices, float), np.asarray(b.faces, np.int64)


def _write_mesh(path: Path, V: np.ndarray, F: np.ndarray) -> None:
    """An ASCII mesh file written by hand (trimesh's writers drop NaN rows)."""
    fmt = path.suffix
    if fmt == ".obj":
        lines = [f"v {x!r} {y!r} {z!r}" for x, y, z in V.tolist()]
        lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in F.tolist()]
    elif fmt == ".ply":
        lines = ["ply", "format ascii 1.0", f"element vertex {len(V)}", "property double x",
                 "property double y", "property double z", f"element face {len(F)}",
                 "property list uchar int vertex_indices", "end_header"]
        lines += [f"{x!r} {y!r} {z!r}" for x, y, z in V.tolist()]
        lines += [f"3 {a} {b} {c}" for a, b, c in F.tolist()]
    else:  # STL
        Vl = V.tolist()
        lines = ["solid s"]
        for f in F.tolist():
            lines += ["facet normal 0 0 0", "outer loop",
                      *[f"vertex {Vl[i][0]!r} {Vl[i][1]!r} {Vl[i][2]!r}" for i in f],
                      "endloop", "endfacet"]
        lines.append("endsolid s")
    path.write_text("\n".join(lines) + "\n")


def _mesh_variants() -> Iterator[tuple[str, np.ndarray, np.ndarray, float | None, bool]]:
    """(label, V, F, the volume a valid one must have (m^3), indexed formats only)."""
    V, F = _box_arrays()
    vol = float(np.prod(BOX))
    yield "valid", V, F, vol, False
    Vn = V.copy()
    Vn[2, 1] = np.nan
    yield "nan_vertex", Vn, F, None, False
    Vi = V.copy()
    Vi[5, 0] = np.inf
    yield "inf_vertex", Vi, F, None, False
    Fm = F.copy()
    Fm[3, 2] = len(V) + 7
    yield "missing_vertex", V, Fm, None, True
    Fr = F.copy()
    Fr[[0, 4, 7]] = Fr[[0, 4, 7]][:, ::-1]
    yield "reversed_faces", V, Fr, vol, False
    yield "inside_out", V, F[:, ::-1], vol, False
    yield "duplicated_face", V, np.vstack([F, F[:1]]), vol, False
    yield "many_duplicated", V, np.vstack([F, F[:40]]), None, False
    yield "huge_coordinates", V * 1e200, F, None, False
    V2, F2 = V + [0.02, 0.01, 0.03], F + len(V)
    yield "overlapping_bodies", np.vstack([V, V2]), np.vstack([F, F2]), None, False
    Vs, Fs = V * 0.5, F + len(V)
    yield "solid_in_solid", np.vstack([V, Vs]), np.vstack([F, Fs]), vol, False
    Vf = V.copy()
    Vf[:, 2] = 0.0
    yield "flat", Vf, F, None, False


def _mesh_cases(d: Path) -> Iterator[Outcome]:
    for label, V, F, vol, indexed in _mesh_variants():
        for fmt in (".obj", ".ply") if indexed else (".stl", ".obj", ".ply"):
            p = d / f"{label}{fmt}"
            _write_mesh(p, V, F)

            def check(m, vol=vol):
                got = m.volume()
                return "" if abs(got - vol) <= 1e-9 * vol else \
                    f"volume {got:.6g} m^3, the solid's {vol:.6g}"

            yield judge(f"as_mesh({p.name})", functools.partial(go.as_mesh, str(p)),
                        vol is not None, check)
    for name, text in (("empty.stl", ""), ("garbage.ply", "ply\nnonsense\n"),
                       ("garbage.obj", "v a b c\nf 1 2 3\n"), ("binary.stl", "\x00" * 300)):
        p = d / name
        p.write_text(text)
        yield judge(f"as_mesh({name})", functools.partial(go.as_mesh, str(p)), False)
    yield judge("as_mesh(no such file)", functools.partial(go.as_mesh, str(d / "no.stl")),
                False)
    yield judge("as_mesh(units=['mm'])", functools.partial(go.as_mesh, _box_arrays(),
                                                           units=["mm"]), False)


def file_cases(mode: str) -> Iterator[Outcome]:
    """Every bad file through the public and the command's readers."""
    from graspopt.cli.inputs import load_object, load_task_file
    from graspopt.forces import load_task

    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        for name, text, ok in _task_files(d):
            p = d / f"task_{name}"
            p.write_text(text, errors="surrogateescape")
            yield judge(f"load_task({p.name})", functools.partial(load_task, str(p)), ok)
            yield judge(f"cli load_task_file({p.name})",
                        functools.partial(_cli, load_task_file, str(p)), ok)
        for name, text, ok in _polygon_files():
            p = d / f"poly_{name}"
            p.write_text(text)
            yield judge(f"as_object({p.name})", functools.partial(go.as_object, str(p)), ok)
            yield judge(f"cli load_object({p.name})",
                        functools.partial(_cli, load_object, str(p)), ok)
        yield from _mesh_cases(d)
