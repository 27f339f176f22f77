"""The ``graspopt`` command: the whole grasping process, and its parts.

Exit codes: 0 success, 1 the process ran but a stage failed (the output says
which and why), 2 bad input (a bad object or task file, an unknown solver or
method), printed as one line without a traceback.
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from . import solvers
from .errors import GraspOptError, InvalidInputError

__all__ = ["main", "build_parser"]


def _emit(args, human: str, data: dict) -> None:
    from .pipeline import _jsonable

    if args.json:
        text = json.dumps(_jsonable(data), indent=1)
        if args.json == "-":
            print(text)
        else:
            with open(args.json, "w") as f:
                f.write(text + "\n")
            print(human)
    else:
        print(human)


def _grasp(args) -> int:
    from .pipeline import report_figure, run_pipeline
    from .pipeline3d import is_mesh_argument, main_grasp_mesh

    if is_mesh_argument(args.object):  # a mesh (.stl, .obj, .ply, .glb, a YCB name): 3-D
        return main_grasp_mesh(args)

    r = run_pipeline(args.object, task=args.task, mu=args.mu, solver=args.solver,
                     force_method=args.method, planner=args.planner, path_metric=args.metric)
    _emit(args, r.summary(), r.to_dict())
    if args.plot:
        if r.success:
            report_figure(r).savefig(args.plot, dpi=110)
            print(f"figure written to {args.plot}")
        else:
            print("no figure: the process did not complete", file=sys.stderr)
    return 0 if r.success else 1


def _mic(args) -> int:
    from .mic import maximal_inscribed_circle

    kw = {"solver": args.solver} if args.method == "lp" and args.solver else {}
    m = maximal_inscribed_circle(args.object, method=args.method, **kw)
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

    g = select_grasp(args.object, mu=args.mu, fingers=args.fingers, solver=args.solver)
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
    from .geometry import as_object
    from .hand import MDH, solve_ik

    obj = as_object(args.object)
    g = select_grasp(obj, mu=args.mu, solver=args.solver)
    hand = MDH.thesis()
    sols = solve_ik(hand, g, labelings=getattr(args, "labelings", "cyclic"), obj=obj)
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


def _triple(text: str, what: str) -> np.ndarray:
    """Three comma-separated numbers, or InvalidInputError naming ``what`` they are."""
    try:
        v = np.array([float(x) for x in text.split(",")])
    except ValueError:
        v = np.zeros(0)
    if v.shape != (3,):
        raise InvalidInputError(f"{what}, got {text!r}")
    return v


def _wrench(text: str) -> np.ndarray:
    return _triple(text, "a wrench is 'fx,fy,mz' (N, N, N m)")


def _forces(args) -> int:
    from .forces import distribute_forces

    _, g, hand, sols = _select_ik(args)
    if not sols:
        print("no collision-free IK solution for the MIC grasp", file=sys.stderr)
        return 1
    w = _wrench(args.wrench)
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

    _, g, hand, sols = _select_ik(args)
    if not sols:
        print("no collision-free IK solution for the MIC grasp", file=sys.stderr)
        return 1
    S = wrench_set(g, hand=hand, ik=sols[0], f_max=args.f_max)
    W = np.array([_wrench(t) for t in args.wrench]) if args.wrench else np.zeros((0, 3))
    held = S.contains(W) if len(W) else np.zeros(0, bool)
    lines = [f"withstandable set: {len(S.vertices)} vertices, inscribed radius "
             f"{S.inscribed_radius:.4g}, volume {S.volume:.4g}"]
    for w, h, mg in zip(W, held, S.margin(W) if len(W) else [], strict=True):
        lines.append(f"  {w.tolist()}: {'held' if h else 'NOT held'} (margin {mg:.4g})")
    _emit(args, "\n".join(lines), {"held": held, "vertices": S.vertices,
                                   "inscribed_radius": S.inscribed_radius})
    return 0


def _plan(args) -> int:
    from .hand import MDH
    from .planning import plan_path

    def angles(t):
        return _triple(t, "joint angles are 't0,t1,t2' (rad)")

    p = plan_path(MDH.thesis(), angles(args.start), angles(args.goal), method=args.planner,
                  metric=args.metric)
    human = (f"path ({p.method}, {p.metric}): {len(p.waypoints)} waypoints, Euclidean "
             f"{p.length:.4f} rad, time {p.linf_length:.4f} rad, certified margin "
             f"{p.certified_margin * 1e3:.2f} mm")
    _emit(args, human, {"waypoints": p.waypoints, "length": p.length,
                        "linf_length": p.linf_length})
    return 0


def _bench(args) -> int:
    import time
    from pathlib import Path

    from .bench import load_set, read_rows, run_benchmark, write_report

    probs = load_set(args.set, limit=args.limit)
    out = Path(args.out)
    csv_path = out / f"{Path(args.set).stem}.csv"

    def progress(done, total):
        print(f"\r  {done}/{total} problems", end="", file=sys.stderr, flush=True)

    t0 = time.perf_counter()
    run_benchmark(probs, csv_path, stages=tuple(args.stages.split(",")), workers=args.workers,
                  scheduler=args.scheduler, progress=progress)
    dt = time.perf_counter() - t0
    print(file=sys.stderr)
    rows = read_rows(csv_path)
    rep = write_report(rows, out / f"{Path(args.set).stem}.md",
                       f"Benchmark: {args.set} ({len(probs)} problems)", wall_time=dt)
    print(f"{len(rows)} rows in {csv_path}; report {rep} ({dt:.1f} s this run)")
    return 0


def _demo(args) -> int:
    """Solve a small grasp-force SOCP on every installed backend."""
    from .closure import select_grasp
    from .forces import build_force_problem, force_model

    g = select_grasp([[0, 0], [0.08, 0], [0, 0.06]])
    fp = build_force_problem(force_model(g), [0, -9.81 * 0.2, 0], "socp")
    print("min total squeeze holding 0.2 kg in the grasp plane, mu = 0.5 (SOCP):")
    for name in solvers.available_solvers("socp"):
        r = solvers.solve(fp.problem, solver=name)
        print(f"  {name:18s} {r.status.value:18s} squeeze {r.objective:9.5f} N   residual "
              f"{r.primal_residual():.1e}   {r.solve_time * 1e3:7.2f} ms")
    return 0


def _solvers(args) -> int:
    for name, info in solvers.BACKENDS.items():
        mark = "yes" if info.installed else "no "
        print(f"{mark}  {name:22s} {' '.join(sorted(info.kinds)):12s} {info.install}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="graspopt", description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True)

    def common(p, obj=True):
        if obj:
            p.add_argument("object", help="object file (.json, .geojson, .wkt; grasp: also a "
                           "mesh .stl/.obj/.ply/.glb or a YCB name)")
        p.add_argument("--solver", default=None, help="solver name (see 'graspopt solvers')")
        p.add_argument("--json", default=None, metavar="OUT",
                       help="also write JSON to OUT ('-' for standard output instead)")
        return p

    p = common(sub.add_parser("grasp", help="the whole process: select, analyse, reach"))
    p.add_argument("--task", default=None, help="task JSON (mass, com, gravity, ..., limits)")
    p.add_argument("--mu", type=float, default=None, help="friction coefficient (default 0.5)")
    p.add_argument("--method", default="qp", help="force method: qp, lp, socp, margin, thesis")
    p.add_argument("--planner", default=None, help="path planner: default or 'thesis'")
    p.add_argument("--metric", default="time", help="path metric: time or euclidean")
    p.add_argument("--plot", default=None, metavar="OUT.png", help="write the report figure")
    p.set_defaults(fn=_grasp)
    p = common(sub.add_parser("mic", help="the maximal inscribed circle and its contacts"))
    p.add_argument("--method", default="exact", help="exact, thesis, lp, geos")
    p.set_defaults(fn=_mic)
    p = common(sub.add_parser("closure", help="the MIC grasp and its closure"))
    p.add_argument("--mu", type=float, default=0.5)
    p.add_argument("--fingers", type=int, default=3)
    p.set_defaults(fn=_closure)
    p = common(sub.add_parser("ik", help="all IK solutions of the MIC grasp"))
    p.add_argument("--mu", type=float, default=0.5)
    p.add_argument("--labelings", default="cyclic", help="cyclic or all")
    p.set_defaults(fn=_ik)
    p = common(sub.add_parser("forces", help="contact forces and torques for a wrench"))
    p.add_argument("--mu", type=float, default=0.5)
    p.add_argument("--wrench", default="0,-1.962,0", help="fx,fy,mz on the object (N, N m)")
    p.add_argument("--method", default="qp")
    p.set_defaults(fn=_forces)
    p = common(sub.add_parser("withstand", help="the withstandable-wrench set"))
    p.add_argument("--mu", type=float, default=0.5)
    p.add_argument("--f-max", type=float, default=None, dest="f_max")
    p.add_argument("--wrench", action="append", help="fx,fy,mz to test (repeatable)")
    p.set_defaults(fn=_withstand)
    p = common(sub.add_parser("plan", help="a certified finger path"), obj=False)
    p.add_argument("start", help="t0,t1,t2 (rad)")
    p.add_argument("goal", help="t0,t1,t2 (rad)")
    p.add_argument("--planner", default=None)
    p.add_argument("--metric", default="time")
    p.set_defaults(fn=_plan)
    p = sub.add_parser("bench", help="benchmark solvers and formulations on a test set")
    p.add_argument("set", help="builtin, ycb, ycb-prismatic, or a JSON file of sections")
    p.add_argument("--out", default="bench-runs", help="directory for the CSV and the report")
    p.add_argument("--workers", type=int, default=None, help="local processes")
    p.add_argument("--scheduler", default=None, help="Dask scheduler address")
    p.add_argument("--limit", type=int, default=None, help="first N problems only")
    p.add_argument("--stages", default="mic,closure,forces,withstand")
    p.set_defaults(fn=_bench, json=None)
    sub.add_parser("demo", help="a small force SOCP on every solver").set_defaults(fn=_demo)
    sub.add_parser("solvers", help="known solvers and whether they are installed"
                   ).set_defaults(fn=_solvers, json=None)
    return ap


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit code."""
    args = build_parser().parse_args(argv)
    if not hasattr(args, "json"):
        args.json = None
    try:
        return args.fn(args)
    except GraspOptError as e:
        msg = str(e).splitlines()[0] if str(e) else type(e).__name__
        print(f"graspopt: error: {msg}", file=sys.stderr)
        return 2
    except (OSError, ValueError) as e:
        print(f"graspopt: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
