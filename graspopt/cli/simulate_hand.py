"""``graspopt simulate OBJECT --hand NAME|FILE``: another hand's grasp executed in MuJoCo
from its own MJCF (:func:`graspopt.sim.simulate.simulate`).

A polygon runs the pipeline with the hand, then :func:`graspopt.sim.hand_run.simulate_hand`
(scheduled slip ramps against ``hand_load_factor``, the shake); a mesh runs its mesh route
(:func:`graspopt.pipeline.hand_mesh.grasp_mesh_hand`), then
:func:`graspopt.sim.hand_mesh.simulate_hand_mesh_report` (settled under the weight, the
shake with each push predicted by the servo model; ``--torques`` and ``--ramp`` pass
through). Exit 0 when the grasp was found, simulated and every push of the shake held.
"""

from __future__ import annotations

from ..errors import InvalidInputError

__all__ = ["hand_of", "simulate_hand_options", "run_hand"]


def hand_of(args):
    """``--hand`` as a hand other than the MDH (None: no ``--hand``, or ``--hand mdh``)."""
    from ..hand import MDH
    from ..pipeline.hand_run import as_hand
    from .inputs import fingertip_names

    if not args.hand:
        fingertip_names(args)  # --fingertips without --hand: refused
        return None
    hand = as_hand(args.hand, fingertip_names(args))
    return None if isinstance(hand, MDH) else hand


def simulate_hand_options(args, hand) -> None:
    """Refuse the options that do not apply: the MDH's ``--laws`` and ``--image`` with
    another hand; ``--torques`` and ``--ramp`` without one or on a polygon."""
    from .inputs import given
    from .mesh import is_mesh_argument

    # given, whatever the value (a default typed out is refused as any other value)
    mesh_only = [f for f in ("--torques", "--ramp") if given(args, f[2:])]
    if hand is None:
        if mesh_only:
            raise InvalidInputError(f"{', '.join(mesh_only)}: apply with --hand on a mesh "
                                    "(the MDH's mesh route is shake-tested with the "
                                    "report's torques)")
        return
    mdh_only = [f for f in ("--laws", "--image") if given(args, f[2:])]
    if mdh_only:
        raise InvalidInputError(f"{', '.join(mdh_only)}: apply to the MDH only, not to "
                                f"--hand {args.hand}")
    if mesh_only and not is_mesh_argument(args.object):
        raise InvalidInputError(f"{', '.join(mesh_only)}: apply to a mesh only; a polygon "
                                "with --hand is ramped along --directions")
    if is_mesh_argument(args.object) and given(args, "directions"):
        raise InvalidInputError("--directions: polygons only; a mesh with --hand is "
                                "shaken (and ramped along its weight with --ramp)")


def _exit(s) -> int:
    return 0 if s.success and s.shake is not None and s.shake.passed else 1


def run_hand(args, hand) -> int:
    """``graspopt simulate OBJECT --hand ...`` (the options checked by
    :func:`simulate_hand_options`); exit code 0 when simulated and every push held."""
    from ..sim.simulate import require_mujoco, simulate
    from .inputs import check_solver, load_object, load_task_file
    from .mesh import is_mesh_argument, mesh_task
    from .output import emit

    require_mujoco()
    if is_mesh_argument(args.object):
        from ..geometry.mesh import as_mesh
        from ..pipeline.hand_mesh import grasp_mesh_hand

        check_solver(args.solver, ["lp", "socp"], f"simulate MESH --hand {args.hand}")
        obj = as_mesh(args.object)
        r = grasp_mesh_hand(obj, hand, task=mesh_task(args.task, obj), mu=args.mu,
                            solver=args.solver)
        run = {"torques": args.torques, "ramp": bool(args.ramp)}
    else:
        from ..pipeline import run_pipeline
        from .grasp import hand_kinds

        obj = load_object(args.object)
        task = load_task_file(args.task) if args.task else None
        check_solver(args.solver, hand_kinds(task), f"simulate --hand {args.hand}")
        r = run_pipeline(obj, task=task, hand=hand, mu=args.mu, solver=args.solver)
        run = {"directions": args.directions, "solver": args.solver}
    s = simulate(obj, report=r, **run) if r.success else None
    emit(args, r.summary() + ("" if s is None else "\n" + s.summary()),
         {"grasp": r.to_dict(), "simulation": None if s is None else s.to_dict()})
    return 1 if s is None else _exit(s)
