"""The subcommands for the parts of the process: ``mic``, ``closure``, ``ik``,
``forces``, ``withstand``, ``plan``, and the two about solvers (``demo``, ``solvers``).

Each ``run_*`` takes the parsed arguments and returns the exit code (0 done, 1 the
part ran and failed); :data:`PARTS` and :data:`SOLVER_PARTS` register them.
"""

from __future__ import annotations

import sys

import numpy as np

from .. import solvers
from ..errors import GraspOptError, InvalidInputError
from . import names
from .inputs import check_solver, given, load_object, numbers, positive_float, units_hint
from .output import emit, mm, plain

__all__ = ["PARTS", "SOLVER_PARTS", "run_mic", "run_closure", "run_ik",
           "run_forces", "run_withstand", "run_plan", "run_demo", "run_solvers", "select_ik"]


def run_mic(args) -> int:
    from ..mic import maximal_inscribed_circle

    if given(args, "solver") and args.method != "lp":
        raise InvalidInputError("--solver applies to --method lp only (the other methods "
                                "solve no optimisation problem)")
    check_solver(args.solver, ["lp"], "mic --method lp")
    kw = {"solver": args.solver} if args.solver else {}
    m = maximal_inscribed_circle(load_object(args.object), method=args.method, **kw)
    human = (f"MIC ({m.method}): centre ({mm(m.center[0])}, {mm(m.center[1])}) mm, radius "
             f"{mm(m.radius)} mm, {len(m.contacts)} contacts, {m.separation}, largest gap "
             f"{m.max_gap:.4f} rad")
    data = {"center": m.center, "radius": m.radius, "separation": m.separation,
            "max_gap": m.max_gap, "method": m.method,
            "contacts": [{"point": c.point, "normal": c.normal, "kind": c.kind}
                         for c in m.contacts]}
    emit(args, human, data)
    return 0


def run_closure(args) -> int:
    from ..closure import ferrari_canny, select_grasp

    mu = args.mu if args.mu is not None else (0.0 if args.fingers == 4 else 0.5)
    if args.fingers == 4 and mu != 0:
        raise InvalidInputError("--fingers 4 is the frictionless construction: drop --mu or "
                                "pass --mu 0")
    if args.fingers == 3 and mu == 0:
        raise InvalidInputError("--mu 0 needs --fingers 4 (three frictionless contacts never "
                                "close a planar object)")
    check_solver(args.solver, ["lp"], "closure")
    g = select_grasp(load_object(args.object), mu=mu, fingers=args.fingers, solver=args.solver)
    c = g.info["closure"]
    eps = ferrari_canny(g)
    human = (f"{g.info['construction']}: {g.k} contacts, closed {c.closed}, margin "
             f"{c.margin:.4g}, epsilon (L1) {eps:.4g} (both dimensionless)")
    emit(args, human, {"points": g.points, "normals": g.normals, "closed": c.closed,
                       "margin": c.margin, "epsilon_l1": eps,
                       "construction": g.info["construction"]})
    return 0 if c.closed else 1


def select_ik(args):
    """The MIC grasp of ``args.object`` and its collision-free IK solutions with the
    thesis's hand: ``(object, grasp, hand, solutions)``; says so when there are none."""
    from ..closure import select_grasp
    from ..hand import MDH, solve_ik

    command = getattr(args, "command", None) or "this command"
    check_solver(args.solver, ["lp"], f"{command} (the grasp's closure)")
    obj = load_object(args.object)
    g = select_grasp(obj, mu=args.mu, solver=args.solver)
    hand = MDH.thesis()
    sols = solve_ik(hand, g, labelings=getattr(args, "labelings", "cyclic"), obj=obj)
    if not sols:
        hint = units_hint(obj, hand)
        print("graspopt: no collision-free IK solution for the MIC grasp"
              + (f" ({hint})" if hint else ""), file=sys.stderr)
    return obj, g, hand, sols


def run_ik(args) -> int:
    _, g, hand, sols = select_ik(args)
    lines = [f"{len(sols)} collision-free IK solutions (ranked by torque per newton):"]
    for s in sols:
        lines.append(f"  theta {np.round(s.theta, 4).tolist()} rad, labeling {s.labeling}, "
                     f"mirrored {s.mirrored}, advantage {s.advantage:.4f} N m/N")
    emit(args, "\n".join(lines), {"solutions": [
        {"theta": s.theta, "alpha": s.alpha, "labeling": list(s.labeling),
         "palm_pose": s.palm_pose, "mirrored": s.mirrored, "advantage": s.advantage}
        for s in sols]})
    return 0 if sols else 1


def _wrench(text: str) -> np.ndarray:
    return numbers(text, 3, "--wrench is three finite numbers 'fx,fy,mz' (N, N, N m)")


def run_forces(args) -> int:
    from ..forces import distribute_forces

    w = _wrench(args.wrench)
    if given(args, "solver") and args.method == "thesis":
        raise InvalidInputError("--solver does not apply to --method thesis (a closed-form "
                                "solve); choose qp, lp, socp or margin")
    check_solver(args.solver, ["lp", names.FORCE_KINDS[args.method]],
                 f"forces --method {args.method}")
    _, g, hand, sols = select_ik(args)
    if not sols:
        return 1
    d = distribute_forces(g, w, hand=hand, ik=sols[0], method=args.method, solver=args.solver)
    human = f"{d.method}: feasible {d.feasible} ({plain(d.status)})" + (
        f" {d.message}" if d.message else "")
    if d.forces is not None:
        human += (f"\n  normal {np.round(d.normal, 4).tolist()} N, tangential "
                  f"{np.round(d.tangential, 4).tolist()} N\n  torques "
                  f"{np.round(d.torques, 4).tolist()} N m")
    emit(args, human, {"feasible": d.feasible, "status": d.status, "forces": d.forces,
                       "torques": d.torques, "message": d.message})
    return 0 if d.feasible else 1


def run_withstand(args) -> int:
    from ..withstand import wrench_set

    W = np.array([_wrench(t) for t in args.wrench]) if args.wrench else np.zeros((0, 3))
    _, g, hand, sols = select_ik(args)
    if not sols:
        return 1
    S = wrench_set(g, hand=hand, ik=sols[0], f_max=args.f_max)
    held = S.contains(W) if len(W) else np.zeros(0, bool)
    margin = S.margin(W) if len(W) else np.zeros(0)
    lines = [f"withstandable set: {len(S.vertices)} vertices, inscribed radius "
             f"{S.inscribed_radius:.4g} N, volume {S.volume:.4g} N^3 (wrenches scaled "
             f"to (fx, fy, mz / L) N, L = {mm(S.length)} mm)"]
    for w, h, mg in zip(W, held, margin, strict=True):
        lines.append(f"  {w.tolist()} (N, N, N m): {'held' if h else 'NOT held'} (margin "
                     f"{mg:.4g} N)")
    emit(args, "\n".join(lines), {"held": held, "margin": margin, "vertices": S.vertices,
                                  "inscribed_radius": S.inscribed_radius,
                                  "volume": S.volume, "length": S.length})
    return 0


def run_plan(args) -> int:
    from ..hand import MDH
    from ..planning import plan_path

    def angles(t, what):
        return numbers(t, 3, f"{what} is three finite joint angles 't0,t1,t2' (rad)")

    start, goal = angles(args.start, "start"), angles(args.goal, "goal")
    p = plan_path(MDH.thesis(), start, goal,
                  method=None if args.planner == "best" else args.planner, metric=args.metric)
    human = (f"path ({p.method}, {p.metric}): {len(p.waypoints)} waypoints, Euclidean "
             f"{p.length:.4f} rad, time {p.linf_length:.4f} rad, certified margin "
             f"{p.certified_margin * 1e3:.2f} mm")
    emit(args, human, {"waypoints": p.waypoints, "length": p.length,
                       "linf_length": p.linf_length})
    return 0


def run_demo(args) -> int:
    """Solve a small grasp-force SOCP on every installed backend."""
    from ..closure import select_grasp
    from ..forces import build_force_problem, force_model

    g = select_grasp([[0, 0], [0.08, 0], [0, 0.06]])
    fp = build_force_problem(force_model(g), [0, -9.81 * 0.2, 0], "socp")
    print("min total squeeze holding 0.2 kg in the grasp plane, mu = 0.5 (SOCP):")
    for name in solvers.available_solvers("socp"):
        try:
            r = solvers.solve(fp.problem, solver=name)
        except GraspOptError as e:  # a backend that fails is a row, not the end of the demo
            print(f"  {name:18s} failed: {str(e).splitlines()[0] if str(e) else type(e).__name__}")
            continue
        print(f"  {name:18s} {r.status.value:18s} squeeze {r.objective:9.5f} N   residual "
              f"{r.primal_residual():.1e}   {r.solve_time * 1e3:7.2f} ms")
    return 0


def run_solvers(args) -> int:
    for name, info in solvers.BACKENDS.items():
        mark = "yes" if info.installed else "no "
        print(f"{mark}  {name:22s} {' '.join(sorted(info.kinds)):12s} {info.install}")
    return 0


def _fill_mic(p, common, mu) -> None:
    common(p)
    p.add_argument("--method", default="exact", choices=names.mic_methods(),
                   help="exact (default), thesis, lp (convex only; takes --solver), geos")
    p.set_defaults(fn=run_mic)


def _fill_closure(p, common, mu) -> None:
    common(p)
    mu(p, None)
    p.add_argument("--fingers", type=int, default=3, choices=(3, 4),
                   help="3 frictional contacts (default), or 4 frictionless (needs --mu 0)")
    p.set_defaults(fn=run_closure)


def _fill_ik(p, common, mu) -> None:
    common(p)
    mu(p)
    p.add_argument("--labelings", default="cyclic", choices=("cyclic", "all"),
                   help="finger-to-contact assignments: cyclic (default) or all")
    p.set_defaults(fn=run_ik)


def _fill_forces(p, common, mu) -> None:
    common(p)
    mu(p)
    p.add_argument("--wrench", default="0,-1.962,0",
                   help="fx,fy,mz on the object in its plane (N, N, N m); default 0.2 kg's weight")
    p.add_argument("--method", default="qp", choices=names.force_methods(),
                   help="qp (default: minimum norm), lp, socp, margin, thesis")
    p.set_defaults(fn=run_forces)


def _fill_withstand(p, common, mu) -> None:
    common(p)
    mu(p)
    p.add_argument("--f-max", type=positive_float, default=None, dest="f_max",
                   help="largest normal force per contact (N); needed when the set is unbounded")
    p.add_argument("--wrench", action="append", help="fx,fy,mz to test (N, N, N m; repeatable)")
    p.set_defaults(fn=run_withstand)


def _fill_plan(p, common, mu) -> None:
    common(p, obj=False, solver=False)
    p.add_argument("start", help="start joint angles t0,t1,t2 (rad)")
    p.add_argument("goal", help="goal joint angles t0,t1,t2 (rad)")
    p.add_argument("--planner", default="best", choices=names.planners(),
                   help="best (default), roadmap, shortcut or thesis")
    p.add_argument("--metric", default=names.DEFAULT_METRIC, choices=names.metrics(),
                   help="path metric (default time)")
    p.set_defaults(fn=run_plan)


def _fill_demo(p, common, mu) -> None:
    p.set_defaults(fn=run_demo, json=None)


def _fill_solvers(p, common, mu) -> None:
    p.set_defaults(fn=run_solvers, json=None)


#: The subcommands for the parts of the process, in the order ``--help`` lists them:
#: name -> (help, ``fill(parser, common, mu)``). ``fill`` adds the arguments (reading the
#: layers' registries, :mod:`.names`); ``common(p, obj, solver)`` adds the object,
#: ``--solver`` and ``--json``, ``mu(p, default)`` the friction coefficient.
PARTS = {
    "mic": ("the maximal inscribed circle and its contacts", _fill_mic),
    "closure": ("the MIC grasp and its force closure", _fill_closure),
    "ik": ("all collision-free IK solutions of the MIC grasp", _fill_ik),
    "forces": ("contact forces and joint torques for a wrench", _fill_forces),
    "withstand": ("the set of wrenches the MIC grasp withstands", _fill_withstand),
    "plan": ("a certified self-collision-free finger path", _fill_plan),
}

#: ``demo`` and ``solvers`` (no object, no JSON), as :data:`PARTS`.
SOLVER_PARTS = {
    "demo": ("a small force SOCP on every solver", _fill_demo),
    "solvers": ("known solvers and whether they are installed", _fill_solvers),
}
