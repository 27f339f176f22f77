"""The grasping process of the thesis's Fig 4.1, end to end.

object (+ task) -> MIC grasp -> closure check -> IK solutions ranked by the
torques the forces need -> stability against the task -> if it fails, the
Fig 4.1 modifications (contacts moved marginally along the boundary, other
inscribed-circle candidates, other labellings), every attempt recorded ->
a certified path from the hand's current configuration to the pre-grasp
configuration -> one report.

The pieces, each replaceable by the caller:

- :mod:`.candidates`: small generators yielding typed
  :class:`~.candidates.Candidate` grasps with their provenance;
- :mod:`.stages`: closure, IK, forces, task check, the torques to command (with a
  safety factor) and path planning behind one
  protocol ``stage(ctx, state) -> (state, reason)``, gathered in
  :class:`~.stages.Stages`;
- :mod:`.search`: which candidate is taken (:class:`~.search.SearchPolicy`: the
  budget, the robust comparison, the clean search);
- :mod:`.run`: the loop;
- the mesh wing: :mod:`.mesh_run` (the loop over grasp planes, each a 2-D run with
  the stages of :mod:`.mesh_stages`), :mod:`.mesh_contacts` (seated fingertips),
  :mod:`.mesh_torques` (the torques for the true contacts), :mod:`.mesh_pushes` (the
  shake's pushes predicted for them), :mod:`.mesh_report`;
- :mod:`.report` and :mod:`.encode`: the report, built from the typed results
  with one JSON encoder per result type (:func:`encode`, also the command
  line's).
"""

from ..forces.task import DEFAULT_TASK, load_task
from .candidates import Candidate, Setting, reachable
from .encode import encode
from .mesh_report import MeshGraspReport
from .mesh_run import grasp_mesh, run_pipeline_3d
from .report import Attempt, GraspReport, ReportNotLiveError, RunResults, build_report
from .run import run_pipeline
from .search import SearchPolicy
from .stages import (
    CheckClosure,
    CheckTask,
    ChooseTorques,
    Context,
    PlanPath,
    RankByForces,
    SolveIK,
    Stage,
    Stages,
    State,
)

__all__ = ["Attempt", "Candidate", "CheckClosure", "CheckTask", "ChooseTorques", "Context",
           "DEFAULT_TASK", "GraspReport", "MeshGraspReport", "PlanPath", "RankByForces",
           "ReportNotLiveError",
           "RunResults", "SearchPolicy", "Setting", "SolveIK", "Stage", "Stages", "State",
           "build_report", "encode", "grasp_mesh", "load_task", "reachable", "run_pipeline",
           "run_pipeline_3d"]
