"""The ``graspopt`` command: the whole grasping process, and its parts.

Exit codes: 0 success; 1 the process ran but a stage failed (the output says
which and why); 2 bad input (a bad object or task file, an unknown solver,
method or option value), printed as one line without a traceback; 130
interrupted (Ctrl-C); 141 standard output closed early (``| head``), quietly.

Objects and tasks are files, or the names of bundled ones
(``graspopt grasp triangle_345 --task lift_300g``).

Compiled kernels: on a fresh install (numba's cache empty) a one-shot command
runs its kernels uncompiled, says so in one line, and compiles them for later
runs in a low-priority background process. GRASPOPT_JIT=compile compiles in the
command itself, GRASPOPT_JIT=interpret never compiles, auto (the default) as
above; ``bench`` always compiles.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import warnings
from pathlib import Path

try:  # Ctrl-C while the command starts (numpy, scipy): exit 130 with one line, as in main
    import numpy as np

    from . import solvers
    from ._cli_input import (
        load_object,
        load_task_file,
        nonneg_float,
        numbers,
        positive_float,
        positive_int,
        safety_factor,
        solver_name,
    )
    from .errors import GraspOptError, InvalidInputError
except KeyboardInterrupt:
    if __name__ != "__main__" and Path(sys.argv[0]).stem != "graspopt":
        raise  # imported by a program of the user's: its Ctrl-C
    print("\ngraspopt: interrupted", file=sys.stderr)
    raise SystemExit(130) from None

__all__ = ["main", "build_parser"]

FORCE_METHODS = ("qp", "lp", "socp", "margin", "thesis")
MIC_METHODS = ("exact", "thesis", "lp", "geos")
PLANNERS = ("best", "roadmap", "shortcut", "thesis")
METRICS = ("time", "euclidean")
#: ``grasp --safety``'s default: graspopt.forces.torques.DEFAULT_SAFETY (not imported here,
#: to keep the parser light; tests/pipeline/test_safety_robust.py checks they agree).
GRASP_SAFETY = 2.0
FIGURE_TYPES = (".png", ".pdf", ".svg")


def _emit(args, human: str, data: dict) -> None:
    if args.json:
        from .pipeline import encode  # the one JSON encoder (report and CLI agree)

        text = json.dumps(encode(data), indent=1)
        if args.json == "-":
            print(text)
            return
        with open(args.json, "w") as f:
            f.write(text + "\n")
    print(human)


def _check_out(path: str | None, option: str, suffixes=None) -> None:
    """An output file: its folder exists, it is not a folder, the suffix is known."""
    if path is None or path == "-":
        return
    p = Path(path)
    if p.is_dir() or not p.name or p.name.lower() in (*FIGURE_TYPES, ".json"):
        raise InvalidInputError(f"{option}: {path!r} is a folder or has no file name; give a "
                                "file such as report" + (suffixes[0] if suffixes else ".json"))
    if not p.parent.is_dir() and str(p.parent) != "":
        raise InvalidInputError(f"{option}: the folder {str(p.parent)!r} does not exist")
    if suffixes and p.suffix.lower() not in suffixes:
        raise InvalidInputError(f"{option}: {path!r} must end in one of {', '.join(suffixes)}")


def _units_hint(obj, hand) -> str:
    """A hint when an object's size is far outside what the hand can hold."""
    reach = 2 * (hand.axis_radius + hand.crank_length)
    if obj.size > 3 * reach:
        return (f"object {obj.name} is {obj.size:.3g} m across, the hand spans {reach:.2g} m: "
                'if the file is in millimetres, add "units": "mm" to it')
    if obj.size < hand.tip_radius:
        return (f"object {obj.name} is {obj.size:.3g} m across, smaller than a fingertip "
                f"({hand.tip_radius:.3g} m): are its coordinates in metres?")
    return ""


def _grasp(args) -> int:
    from .forces.task import Task, task_wrenches
    from .hand import MDH
    from .pipeline import run_pipeline
    from .pipeline3d import is_mesh_argument, main_grasp_mesh
    from .plot import report_figure

    if is_mesh_argument(args.object):  # a mesh (.stl, .obj, .ply, .glb, a YCB name): 3-D
        return main_grasp_mesh(args)

    _check_out(args.plot, "--plot", FIGURE_TYPES)
    obj = load_object(args.object)
    task = load_task_file(args.task) if args.task else None
    if args.method is not None:
        t = Task.from_dict({k: v for k, v in (task or {}).items() if k != "limits"}) \
            if task else Task(mass=0.2, gravity=(0.0, 0.0, -1.0))
        if np.any(np.abs(task_wrenches(t)[0, 2:5]) > 1e-12):
            raise InvalidInputError(
                "--method applies to loads in the grasp plane only; this task's load leaves "
                "the plane (the default task lifts along the tubes) and is analysed in 3-D "
                "by the SOCP: drop --method, or give a task with gravity in the plane")
    r = run_pipeline(obj, task=task, mu=args.mu, solver=args.solver,
                     force_method=args.method or "qp",
                     planner=None if args.planner == "best" else args.planner,
                     path_metric=args.metric, safety=args.safety, robust=args.robust)
    _emit(args, r.summary(), r.to_dict())
    if not r.success:
        hint = _units_hint(obj, MDH.thesis())
        if hint:
            print(f"graspopt: hint: {hint}", file=sys.stderr)
    if args.plot:
        if r.success:
            report_figure(r).savefig(args.plot, dpi=110)
            print(f"figure written to {args.plot}")
        else:
            print("graspopt: no figure: the process did not complete", file=sys.stderr)
    return 0 if r.success else 1


def _mic(args) -> int:
    from .mic import maximal_inscribed_circle

    if args.solver and args.method != "lp":
        raise InvalidInputError("--solver applies to --method lp only (the other methods "
                                "solve no optimisation problem)")
    kw = {"solver": args.solver} if args.solver else {}
    m = maximal_inscribed_circle(load_object(args.object), method=args.method, **kw)
    human = (f"MIC ({m.method}): centre ({m.center[0]:.6g}, {m.center[1]:.6g}) m, radius "
             f"{m.radius:.6g} m, {len(m.contacts)} contacts, {m.separation}, largest gap "
             f"{np.degrees(m.max_gap):.3f} deg")
    data = {"center": m.center, "radius": m.radius, "separation": m.separation,
            "max_gap": m.max_gap, "method": m.method,
            "contacts": [{"point": c.point, "normal": c.normal, "kind": c.kind}
                         for c in m.contacts]}
    _emit(args, human, data)
    return 0


def _closure(args) -> int:
    from .closure import ferrari_canny, select_grasp

    mu = args.mu if args.mu is not None else (0.0 if args.fingers == 4 else 0.5)
    if args.fingers == 4 and mu != 0:
        raise InvalidInputError("--fingers 4 is the frictionless construction: drop --mu or "
                                "pass --mu 0")
    if args.fingers == 3 and mu == 0:
        raise InvalidInputError("--mu 0 needs --fingers 4 (three frictionless contacts never "
                                "close a planar object)")
    g = select_grasp(load_object(args.object), mu=mu, fingers=args.fingers, solver=args.solver)
    c = g.info["closure"]
    eps = ferrari_canny(g)
    human = (f"{g.info['construction']}: {g.k} contacts, closed {c.closed}, margin "
             f"{c.margin:.4g}, epsilon (L1) {eps:.4g}")
    _emit(args, human, {"points": g.points, "normals": g.normals, "closed": c.closed,
                        "margin": c.margin, "epsilon_l1": eps,
                        "construction": g.info["construction"]})
    return 0 if c.closed else 1


def _select_ik(args):
    from .closure import select_grasp
    from .hand import MDH, solve_ik

    obj = load_object(args.object)
    g = select_grasp(obj, mu=args.mu, solver=args.solver)
    hand = MDH.thesis()
    sols = solve_ik(hand, g, labelings=getattr(args, "labelings", "cyclic"), obj=obj)
    if not sols:
        hint = _units_hint(obj, hand)
        print("graspopt: no collision-free IK solution for the MIC grasp"
              + (f" ({hint})" if hint else ""), file=sys.stderr)
    return obj, g, hand, sols


def _ik(args) -> int:
    _, g, hand, sols = _select_ik(args)
    lines = [f"{len(sols)} collision-free IK solutions (ranked by torque per newton):"]
    for s in sols:
        lines.append(f"  theta {np.round(s.theta, 4).tolist()} rad, labeling {s.labeling}, "
                     f"mirrored {s.mirrored}, advantage {s.advantage:.4f} N m/N")
    _emit(args, "\n".join(lines), {"solutions": [
        {"theta": s.theta, "alpha": s.alpha, "labeling": list(s.labeling),
         "palm_pose": s.palm_pose, "mirrored": s.mirrored, "advantage": s.advantage}
        for s in sols]})
    return 0 if sols else 1


def _wrench(text: str) -> np.ndarray:
    return numbers(text, 3, "--wrench is three finite numbers 'fx,fy,mz' (N, N, N m)")


def _forces(args) -> int:
    from .forces import distribute_forces

    w = _wrench(args.wrench)
    if args.solver and args.method == "thesis":
        raise InvalidInputError("--solver does not apply to --method thesis (a closed-form "
                                "solve); choose qp, lp, socp or margin")
    _, g, hand, sols = _select_ik(args)
    if not sols:
        return 1
    d = distribute_forces(g, w, hand=hand, ik=sols[0], method=args.method, solver=args.solver)
    human = f"{d.method}: feasible {d.feasible} ({d.status}) {d.message}"
    if d.forces is not None:
        human += (f"\n  normal {np.round(d.normal, 4).tolist()} N, tangential "
                  f"{np.round(d.tangential, 4).tolist()} N\n  torques "
                  f"{np.round(d.torques, 4).tolist()} N m")
    _emit(args, human, {"feasible": d.feasible, "status": d.status, "forces": d.forces,
                        "torques": d.torques, "message": d.message})
    return 0 if d.feasible else 1


def _withstand(args) -> int:
    from .withstand import wrench_set

    W = np.array([_wrench(t) for t in args.wrench]) if args.wrench else np.zeros((0, 3))
    _, g, hand, sols = _select_ik(args)
    if not sols:
        return 1
    S = wrench_set(g, hand=hand, ik=sols[0], f_max=args.f_max)
    held = S.contains(W) if len(W) else np.zeros(0, bool)
    margin = S.margin(W) if len(W) else np.zeros(0)
    lines = [f"withstandable set: {len(S.vertices)} vertices, inscribed radius "
             f"{S.inscribed_radius:.4g}, volume {S.volume:.4g}"]
    for w, h, mg in zip(W, held, margin, strict=True):
        lines.append(f"  {w.tolist()}: {'held' if h else 'NOT held'} (margin {mg:.4g})")
    _emit(args, "\n".join(lines), {"held": held, "margin": margin, "vertices": S.vertices,
                                   "inscribed_radius": S.inscribed_radius})
    return 0


def _plan(args) -> int:
    from .hand import MDH
    from .planning import plan_path

    def angles(t, what):
        return numbers(t, 3, f"{what} is three finite joint angles 't0,t1,t2' (rad)")

    start, goal = angles(args.start, "start"), angles(args.goal, "goal")
    p = plan_path(MDH.thesis(), start, goal,
                  method=None if args.planner == "best" else args.planner, metric=args.metric)
    human = (f"path ({p.method}, {p.metric}): {len(p.waypoints)} waypoints, Euclidean "
             f"{p.length:.4f} rad, time {p.linf_length:.4f} rad, certified margin "
             f"{p.certified_margin * 1e3:.2f} mm")
    _emit(args, human, {"waypoints": p.waypoints, "length": p.length,
                        "linf_length": p.linf_length})
    return 0


def _demo(args) -> int:
    """Solve a small grasp-force SOCP on every installed backend."""
    from .closure import select_grasp
    from .forces import build_force_problem, force_model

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


def _solvers(args) -> int:
    for name, info in solvers.BACKENDS.items():
        mark = "yes" if info.installed else "no "
        print(f"{mark}  {name:22s} {' '.join(sorted(info.kinds)):12s} {info.install}")
    return 0


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors: ``graspopt: error: ...`` (as every other bad input)
    and exit 2."""

    def error(self, message: str):
        self.exit(2, f"graspopt: error: {message} (see '{self.prog} --help')\n")


def _version() -> str:
    from . import __version__

    return f"graspopt {__version__}"


def _add_part_parsers(cmd, common, mu) -> None:
    """The subcommands for the parts of the process (mic ... plan)."""
    p = common(cmd("mic", "the maximal inscribed circle and its contacts"))
    p.add_argument("--method", default="exact", choices=MIC_METHODS,
                   help="exact (default), thesis, lp (convex only; takes --solver), geos")
    p.set_defaults(fn=_mic)
    p = common(cmd("closure", "the MIC grasp and its force closure"))
    mu(p, None)
    p.add_argument("--fingers", type=int, default=3, choices=(3, 4),
                   help="3 frictional contacts (default), or 4 frictionless (needs --mu 0)")
    p.set_defaults(fn=_closure)
    p = common(cmd("ik", "all collision-free IK solutions of the MIC grasp"))
    mu(p)
    p.add_argument("--labelings", default="cyclic", choices=("cyclic", "all"),
                   help="finger-to-contact assignments: cyclic (default) or all")
    p.set_defaults(fn=_ik)
    p = common(cmd("forces", "contact forces and joint torques for a wrench"))
    mu(p)
    p.add_argument("--wrench", default="0,-1.962,0",
                   help="fx,fy,mz on the object in its plane (N, N, N m); default 0.2 kg's weight")
    p.add_argument("--method", default="qp", choices=FORCE_METHODS,
                   help="qp (default: minimum norm), lp, socp, margin, thesis")
    p.set_defaults(fn=_forces)
    p = common(cmd("withstand", "the set of wrenches the MIC grasp withstands"))
    mu(p)
    p.add_argument("--f-max", type=positive_float, default=None, dest="f_max",
                   help="largest normal force per contact (N); needed when the set is unbounded")
    p.add_argument("--wrench", action="append", help="fx,fy,mz to test (N, N, N m; repeatable)")
    p.set_defaults(fn=_withstand)
    p = common(cmd("plan", "a certified self-collision-free finger path"), obj=False,
               solver=False)
    p.add_argument("start", help="start joint angles t0,t1,t2 (rad)")
    p.add_argument("goal", help="goal joint angles t0,t1,t2 (rad)")
    p.add_argument("--planner", default="best", choices=PLANNERS,
                   help="best (default), roadmap, shortcut or thesis")
    p.add_argument("--metric", default="time", choices=METRICS, help="path metric (default time)")
    p.set_defaults(fn=_plan)


def build_parser() -> argparse.ArgumentParser:
    from ._cli_bench import add_bench_parser

    doc = __doc__.replace("``", "'")
    ap = _Parser(prog="graspopt", description=doc.split("\n\n")[0],
                 epilog=doc.split("\n\n", 1)[1],
                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--version", action="version", version=_version())
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def common(p, obj=True, solver=True):
        if obj:
            p.add_argument("object", help="object file (.json, .geojson, .wkt), the name of "
                                          "a bundled object (e.g. triangle_345); grasp: also "
                                          "a mesh (.stl, .obj, .ply, .glb) or a YCB name")
        if solver:
            p.add_argument("--solver", default=None, type=solver_name,
                           help="solver backend (default clarabel; 'graspopt solvers' lists them)")
        p.add_argument("--json", default=None, metavar="OUT",
                       help="also write the results as JSON to OUT ('-': JSON only, to stdout)")
        return p

    def mu(p, default=0.5):
        p.add_argument("--mu", type=nonneg_float, default=default,
                       help="friction coefficient (default "
                            + ("0.5; 0 with --fingers 4)" if default is None else f"{default})"))

    def cmd(name, text):
        return sub.add_parser(name, help=text, description=text)

    p = common(cmd("grasp", "the whole process: select, analyse, modify, reach"))
    p.add_argument("--task", default=None,
                   help="task JSON file or bundled task name (mass, com, gravity, accel, "
                        "ang_accel, inertia, disturbances, box, limits); default: lift 0.2 kg "
                        "with the palm horizontal at 1 m/s^2")
    p.add_argument("--mu", type=nonneg_float, default=None,
                   help="friction coefficient (default the task's limits.mu, else 0.5)")
    p.add_argument("--method", default=None, choices=FORCE_METHODS,
                   help="force method for loads in the grasp plane (default qp); loads "
                        "leaving the plane (the default task) use the 3-D SOCP")
    p.add_argument("--planner", default="best", choices=PLANNERS,
                   help="path planner (default best: straight line or roadmap, shortened)")
    p.add_argument("--metric", default="time", choices=METRICS, help="path metric (default time)")
    p.add_argument("--safety", type=safety_factor, default=GRASP_SAFETY, metavar="FACTOR",
                   help="joint torques that hold FACTOR (>= 1) times every task wrench "
                        f"(default {GRASP_SAFETY:g}; 'none': the torques that just balance "
                        "the load)")
    p.add_argument("--robust", action="store_true",
                   help="rank configurations and candidates by robust quality (slower)")
    p.add_argument("--plot", default=None, metavar="OUT.png",
                   help="write the report figure (.png, .pdf or .svg)")
    p.set_defaults(fn=_grasp)
    _add_part_parsers(cmd, common, mu)
    add_bench_parser(sub, positive_int)
    from .sim.cli import add_parser as _add_simulate  # imports no MuJoCo

    _add_simulate(sub)
    cmd("demo", "a small force SOCP on every solver").set_defaults(fn=_demo, json=None)
    cmd("solvers", "known solvers and whether they are installed"
        ).set_defaults(fn=_solvers, json=None)
    return ap


def _run(args) -> int:
    try:
        if getattr(args, "json", None):
            _check_out(args.json, "--json")
        return args.fn(args)
    except GraspOptError as e:
        msg = str(e).splitlines()[0] if str(e) else type(e).__name__
        print(f"graspopt: error: {msg}", file=sys.stderr)
        return 2
    except OSError as e:
        if isinstance(e, BrokenPipeError):
            raise
        print(f"graspopt: error: {e.strerror or e}"
              + (f": {e.filename}" if e.filename else ""), file=sys.stderr)
        return 2


def _one_line_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """Warnings on the command line: one line, ``graspopt: warning: ...``."""
    text = " ".join(str(message).split())
    print(f"graspopt: warning: {text} ({category.__name__})", file=file or sys.stderr)


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit code (see the module docstring)."""
    try:
        try:
            args = build_parser().parse_args(argv)
        except SystemExit as e:  # --help, --version (0) and usage errors (2): a return value
            return e.code if isinstance(e.code, int) else 0 if e.code is None else 2
        if not hasattr(args, "json"):
            args.json = None
        if argv is None:  # the command itself (not a call from Python): choose how the
            # kernels run before any is imported (uncompiled on a cold cache: graspopt._warm)
            from ._warm import choose

            try:
                choose(args.command)
            except ValueError as e:  # GRASPOPT_JIT=nonsense
                print(f"graspopt: error: {e}", file=sys.stderr)
                return 2
        with warnings.catch_warnings():
            warnings.showwarning = _one_line_warning
            code = _run(args)
        sys.stdout.flush()
        if argv is None:
            from ._warm import start_pending

            start_pending()  # the background compile choose() asked for, if any
        return code
    except KeyboardInterrupt:
        print("\ngraspopt: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # the reader went away (| head): say nothing, and keep Python's exit flush quiet
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        except (OSError, ValueError):
            pass
        return 141


if __name__ == "__main__":
    sys.exit(main())
