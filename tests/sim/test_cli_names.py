"""``graspopt simulate`` takes bundled objects and tasks by name and checks its options."""

import pytest

pytest.importorskip("mujoco")

from graspopt.cli import main  # noqa: E402


def test_simulate_a_bundled_object_and_task_by_name(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # names, not paths: works from any folder
    assert main(["simulate", "triangle_345", "--task", "lift_300g", "--directions", "0"]) == 0
    assert "squeeze forces" in capsys.readouterr().out


@pytest.mark.parametrize(("argv", "needle"), [
    (["simulate", "nofile.json"], "no such object file"),
    (["simulate", "triangle_345", "--task", "nofile"], "no such task file"),
    (["simulate", "triangle_345", "--directions", "-1"], "--directions"),
    (["simulate", "triangle_345", "--mu", "abc"], "--mu"),
    (["simulate", "triangle_345", "--solver", "nope"], "solver"),
])
def test_simulate_bad_input_is_one_line_exit_2(argv, needle, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0]
