"""``graspopt simulate OBJECT``: the pipeline's grasp executed and checked in MuJoCo.

Registration (in :func:`graspopt.cli.build_parser`): :data:`SIMULATE_HELP` and
:func:`fill_simulate`; they import nothing of MuJoCo, so the command list works on a
plain install.
"""

from __future__ import annotations

__all__ = ["SIMULATE_HELP", "SIMULATE_DESCRIPTION", "fill_simulate", "run", "run_mesh"]


def _count(text: str) -> int:
    """A whole number >= 0 (argparse type)."""
    import argparse

    try:
        n = int(text)
    except ValueError:
        n = -1
    if n < 0:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 0, got {text!r}")
    return n


#: ``simulate``'s line in ``--help``
SIMULATE_HELP = "execute the grasp in MuJoCo and check the predictions (needs graspopt[sim])"
#: ``simulate --help``'s description
SIMULATE_DESCRIPTION = (
    "Run the pipeline on OBJECT (as 'graspopt grasp' does), then execute its grasp in "
    "MuJoCo with the thesis's hand: close the fingers with the commanded torques, apply the "
    "task's load, and compare what the simulation does with what the analysis predicted "
    "(contact places, squeeze forces, whether the object is held), then load it along "
    "--directions planar directions until it slips and compare that load with the "
    "predicted largest one, under each torque law of --laws. Exit 0 when the object is "
    "held and every check passes, 1 otherwise. A mesh (.stl, .obj, .ply, ... or a YCB "
    "name) runs the 3-D route and shake-tests its grasp with the commanded torques "
    "(DexGraspBench's protocol: 1 g pushes along +-x, +-y, +-z for 2 s each, held when "
    "the object moves under 5 cm and turns under 15 deg; exit 0 when every push held). "
    "With --hand another hand runs from its own MJCF under the servo law (a polygon: slip "
    "ramps and the shake; a mesh: its mesh route, the shake with each push predicted, "
    "--torques and --ramp); exit 0 when its grasp is simulated and every push held. "
    "Needs the optional extra: pip install "
    "'graspopt[sim]'. Units printed: lengths mm, forces N.")


def fill_simulate(p) -> None:
    """``simulate``'s arguments."""
    from .inputs import add_hand_arguments, nonneg_float, solver_name

    p.add_argument("object", help="object file (.json, .geojson, .wkt) or the name of a "
                                  "bundled object (e.g. triangle_345)")
    p.add_argument("--task", default=None, help="task file or the name of a bundled task "
                                                "(e.g. lift_300g; default the pipeline's lift)")
    p.add_argument("--mu", type=nonneg_float, default=None,
                   help="friction coefficient (default 0.5)")
    p.add_argument("--directions", type=_count, default=6,
                   help="slip tests along this many planar force directions (0: none)")
    p.add_argument("--laws", default="scheduled,fixed",
                   help="torque laws of the slip tests: scheduled, fixed or both")
    p.add_argument("--image", default=None, metavar="OUT.png",
                   help="write a picture (needs EGL or OSMesa; MUJOCO_GL=egl)")
    p.add_argument("--solver", default=None, type=solver_name,
                   help="solver backend (see 'graspopt solvers')")
    p.add_argument("--json", default=None, metavar="OUT",
                   help="also write JSON to OUT ('-' for standard output instead)")
    add_hand_arguments(p, "the grasp runs in the hand's own MJCF under the servo law "
                          "(the shake; a polygon's slip ramps along --directions)")
    p.add_argument("--torques", default="report", choices=("report", "squeeze", "shake"),
                   help="with --hand on a mesh: the commanded torques, report (the task "
                        "load's, default) or squeeze (the least squeeze under which the "
                        "servo model holds the weight and the shake's pushes; shake: its "
                        "older name, the same torques)")
    p.add_argument("--ramp", action="store_true",
                   help="with --hand on a mesh: also ramp the load along the weight until "
                        "slip, against the servo model's multiple of the weight")
    p.set_defaults(fn=run)


def run_mesh(args) -> int:
    """``graspopt simulate MESH``: the 3-D pipeline's grasp shake-tested
    (:func:`graspopt.sim.shake.shake_test`, the report's commanded torques); exit code 0
    when every push held, 1 otherwise. The polygon options that do not apply to a mesh
    (``--directions``, ``--laws``, ``--image``) are refused when given."""
    import json

    from ..errors import InvalidInputError
    from ..geometry.mesh import as_mesh
    from ..pipeline import run_pipeline_3d
    from ..sim.shake import shake_test
    from ..sim.simulate import require_mujoco
    from .inputs import check_solver, given
    from .mesh import mesh_task
    from .output import write_json

    polygon = [f for f in ("--directions", "--laws", "--image") if given(args, f[2:])]
    if polygon:  # given, whatever the value (a default typed out too)
        raise InvalidInputError(f"{', '.join(polygon)}: polygons only; a mesh is shake-tested "
                                "(graspopt.sim.shake), give it without these options")
    require_mujoco()
    check_solver(args.solver, ["lp", "socp"], "simulate MESH (6-D forces)")
    m = as_mesh(args.object)
    r = run_pipeline_3d(m, task=mesh_task(args.task, m), mu=args.mu, solver=args.solver)
    s = shake_test(r) if r.success else None
    text = r.summary() + ("\n" + s.summary() if s is not None else "")
    doc = {"grasp": r.to_dict(), "shake": None if s is None else s.to_dict()}
    if not (args.json and write_json(args, json.dumps(doc, indent=1))):
        print(text)
    return 0 if s is not None and s.passed else 1


def run(args) -> int:
    """Run the subcommand; exit code 0 held and every check passed, 1 otherwise."""
    from .mesh import is_mesh_argument
    from .simulate_hand import hand_of, run_hand, simulate_hand_options

    hand = hand_of(args)
    simulate_hand_options(args, hand)
    if hand is not None:  # another hand: its own MJCF
        return run_hand(args, hand)
    if is_mesh_argument(args.object):  # a mesh (a file or a YCB name): the shake test
        return run_mesh(args)
    from ..data import resolve
    from ..sim.simulate import simulate
    from .grasp import grasp_kinds
    from .inputs import check_solver, load_object, load_task_file
    from .output import emit

    laws = tuple(s.strip() for s in args.laws.split(",") if s.strip())
    load_object(args.object)  # checked here: a bad file is one line, exit 2
    task = load_task_file(args.task) if args.task else None
    check_solver(args.solver, grasp_kinds(task, None), "simulate (the grasp's process)")
    r = simulate(resolve(args.object, "objects"), task=task, mu=args.mu,
                 directions=args.directions,
                 laws=laws, image=args.image, solver=args.solver)
    emit(args, r.summary(), r.to_dict())
    if args.image and r.success:
        print(f"picture written to {args.image}")
    return 0 if r.success and r.execution.get("held") else 1
