#!/usr/bin/env python3
"""Cross-check of mpao's planners against the Descartes ladder-graph planner of Tesseract (tesseract_robotics).

On the free-space drawer and door problems that `mpao baseline crosscheck --export` writes (only
the task constraint: no scene, no base column, no collision checks of any kind), this samples each
task path at N poses evenly spaced in the path parameter s ∈ [0, end] and plans them with
Tesseract's Descartes planner (`DescartesMotionPlannerD` + `DescartesDefaultPlanProfileD` from the
PyPI package tesseract-robotics, which wraps descartes_light's `LadderGraphSolver`): rung 0 is the
problem's start configuration (a fixed `JointWaypoint`), rungs 1 … N−1 are `CartesianWaypoint`s of
`panda_hand_tcp` on the path at s_k = k·end/(N−1), the last one the goal pose (or, with
`--goal joint`, the problem's goal configuration). Every rung's vertices are the IK solutions of
its pose; edges cost the squared joint distance (descartes_light's EuclideanDistanceEdgeEvaluator,
no limit on a step); the search returns the cheapest path through the ladder. Collision checking is
off (`enable_collision = enable_edge_collision = False`, `allow_collision = True`).

IK for the redundant 7-DOF Panda: Descartes needs every IK solution of a pose, KDL's numeric IK
gives one per seed, and Tesseract's Descartes sampler always seeds it with zeros. The default
solver (`--ik rop-lma`) is Tesseract's ROPInvKin ("robot on positioner") with panda_joint1 as the
positioner: it samples joint 1 over its limits at `--joint1-resolution` rad and solves joints 2–7
(panda_link1 → panda_hand_tcp, 6 DOF) with KDLInvKinChainLMA for each sample, one solution each,
all filtered by the joint limits. `rop-nrjl` uses KDL's joint-limited Newton–Raphson instead;
`kdl-lma` / `kdl-nrjl` are the plain 7-DOF KDL solvers (one solution per rung: no redundancy
sampling at all). `--seed zero` is Tesseract as shipped (KDL seeded at joint values 0);
`--seed start` writes a copy of the URDF with every joint's zero moved to the problem's start
configuration (joint origins turned about their axes, limits shifted: the same robot in shifted
joint coordinates), so the same sampler seeds KDL at the start; the script shifts the joint values
in and out. Both run by default. The kinematics are mpao's own URDF
(crates/mpao-robot/assets/panda.urdf, where panda_hand_tcp = panda_hand + 0.1034 m along z),
loaded into a tesseract Environment with a generated SRDF and kinematics-plugin YAML.

Each result (the N rung configurations) is measured with mpao's metric reimplemented in numpy
(tools/crosscheck_metric.py, shared with tools/ompl_crosscheck.py: densify the joint path to
<= 0.01 rad per joint, every state within 0.01 m / 0.01 rad of the task path with mpao's
closest-point rule, last state within 0.01 m / 0.01 rad of the goal pose), FK by pinocchio on
example-robot-data's Panda (independent of both mpao and Tesseract; the script checks that
Tesseract's panda_hand_tcp agrees with pinocchio's at every start and goal). Then it runs
`mpao baseline crosscheck --problems ... --json` on the same file for mpao's constrained planner
(both variants, `--variant projected|tangent-bundle`) and for mpao's own ladder-graph planner
(`--planner ladder`: rung 0 the problem's start configuration, as with Descartes; rungs on the
task path, IK vertices spread over the redundancy, every chord tested against the metric, the
cheapest joint motion; its resolution is the JSON's "ladder_settings"), one run each at
`--mpao-budget`, and writes RESULTS_DIR/results.json and the markdown report. mpao's JSON holds
no joint paths, so mpao's rows (constrained and ladder alike) are mpao's own figures, measured by
its PlanChecker with the same metric, not re-measured here.

Setup (once):  python3 -m venv .venv-descartes
               .venv-descartes/bin/pip install tesseract-robotics pin example-robot-data numpy
               (for Python 3.11 pip resolved tesseract-robotics 0.5.1: Tesseract 0.28.0,
               tesseract_planning 0.28.1, descartes_light 0.4.5, SWIG bindings)
Build mpao:    cargo build --release -p mpao-cli
Run:           .venv-descartes/bin/python tools/descartes_crosscheck.py --count 6 --poses 28,56 --runs 3
               (exports the problems with target/release/mpao first unless --problems is given;
               writes docs/results/descartes_crosscheck/{problems,results}.json and results.md)
               .venv-descartes/bin/python tools/descartes_crosscheck.py \
                   --problems docs/results/descartes_crosscheck/xc_4_problems/problems.json --poses 28,56 --runs 3 \
                   --results-dir docs/results/descartes_crosscheck/xc_4_problems
               (four problems; each run's command, joint1_resolution_* included, heads its results.md)
"""
import argparse
import json
import os
import pathlib
import platform
import subprocess
import sys
import tempfile
import textwrap
import time
import xml.etree.ElementTree as ET
from importlib import metadata

import numpy as np
import pinocchio as pin

from tesseract_robotics.tesseract_common import FilesystemPath, GeneralResourceLocator, Isometry3d, ManipulatorInfo
from tesseract_robotics.tesseract_environment import Environment
from tesseract_robotics.tesseract_kinematics import KinGroupIKInput, KinGroupIKInputs
from tesseract_robotics.tesseract_command_language import (
    CartesianWaypoint,
    CartesianWaypointPoly_wrap_CartesianWaypoint,
    CompositeInstruction,
    InstructionPoly_as_MoveInstructionPoly,
    JointWaypoint,
    JointWaypointPoly_wrap_JointWaypoint,
    MoveInstruction,
    MoveInstructionPoly_wrap_MoveInstruction,
    MoveInstructionType_LINEAR,
    ProfileDictionary,
    WaypointPoly_as_StateWaypointPoly,
)
from tesseract_robotics.tesseract_motion_planners import PlannerRequest
from tesseract_robotics.tesseract_motion_planners_descartes import (
    DescartesDefaultPlanProfileD,
    DescartesMotionPlannerD,
    cast_DescartesPlanProfileD,
)

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from crosscheck_metric import (  # noqa: E402  (the metric shared with tools/ompl_crosscheck.py)
    Panda,
    check_on_path,
    metric,
    note_joint_limits,
    read_problem,
    read_problem_file,
    rotation_angle_between,
)

ROOT = pathlib.Path(__file__).resolve().parents[1]
# mpao's planners: key (row "mpao KEY", results.json "mpao"[KEY]) -> `mpao baseline crosscheck` arguments.
MPAO_PLANNERS = {
    "projected": ["--variant", "projected"],
    "tangent-bundle": ["--variant", "tangent-bundle"],
    "ladder": ["--planner", "ladder"],
}
NAMESPACE = "DescartesMotionPlannerTask"
BASE, TIP, SHOULDER = "panda_link0", "panda_hand_tcp", "panda_link1"
# --ik choices: the plugin name in the generated YAML and a label for the report.
IK_SOLVERS = {
    "rop-lma": ("ROPInvKinLMA", "ROPInvKin: joint 1 sampled, KDL LMA on joints 2–7"),
    "rop-nrjl": ("ROPInvKinNRJL", "ROPInvKin: joint 1 sampled, KDL NR-JL on joints 2–7"),
    "kdl-lma": ("KDLInvKinChainLMA", "KDL LMA on the 7-DOF chain (one solution per rung)"),
    "kdl-nrjl": ("KDLInvKinChainNR_JL", "KDL NR-JL on the 7-DOF chain (one solution per rung)"),
}
# Upper bound on |TCP − shoulder| (panda_link1 origin); ROPInvKin skips joint-1 samples beyond it.
# The Panda's links from the shoulder to the TCP add up to 0.316 + 0.384 + 0.088 + 0.107 + 0.1034 < 1.0 m.
MANIPULATOR_REACH = 1.2
SEEDS = ["zero", "start"]


def shifted_urdf(urdf: pathlib.Path, joints, offset, out: pathlib.Path) -> pathlib.Path:
    """The URDF with every joint's zero moved to `offset`: joint i's origin turned by offset[i]
    about its axis and its limits shifted by −offset[i], so that Tesseract's joint value q' = q −
    offset drives the same motion. Tesseract's Descartes sampler seeds the IK with q' = 0, which is
    then q = offset (`--seed start`: the problem's start configuration)."""
    tree = ET.parse(urdf)
    by_name = {j.get("name"): j for j in tree.getroot().iter("joint")}
    for name, q0 in zip(joints, offset):
        j = by_name.get(name)
        if j is None or j.get("type") not in ("revolute", "continuous"):
            raise SystemExit(f"{urdf}: {name!r} is not a revolute joint")
        origin, axis, limit = j.find("origin"), j.find("axis"), j.find("limit")
        if origin is None:
            origin = ET.SubElement(j, "origin")
        a = np.array([float(v) for v in (axis.get("xyz") if axis is not None else "1 0 0").split()])
        rpy = np.array([float(v) for v in origin.get("rpy", "0 0 0").split()])
        r = pin.rpy.rpyToMatrix(*rpy) @ pin.exp3(a / np.linalg.norm(a) * float(q0))
        origin.set("rpy", " ".join(repr(float(v)) for v in pin.rpy.matrixToRpy(r)))
        if limit is not None:
            for key in ("lower", "upper"):
                if limit.get(key) is not None:
                    limit.set(key, repr(float(limit.get(key)) - float(q0)))
    tree.write(out)
    return out


def write_tesseract_config(directory: pathlib.Path, joint1_resolution: float) -> pathlib.Path:
    """SRDF (group `manipulator` = panda_link0 → panda_hand_tcp) and its kinematics-plugin YAML."""
    yaml_path = directory / "panda_kinematics_plugins.yaml"

    def rop(name, factory):
        return f"""        {name}:
          class: ROPInvKinFactory
          config:
            manipulator_reach: {MANIPULATOR_REACH}
            positioner_sample_resolution:
              - name: panda_joint1
                value: {joint1_resolution!r}
            positioner:
              class: KDLFwdKinChainFactory
              config:
                base_link: {BASE}
                tip_link: {SHOULDER}
            manipulator:
              class: {factory}
              config:
                base_link: {SHOULDER}
                tip_link: {TIP}
"""

    yaml_path.write_text(
        f"""kinematic_plugins:
  search_libraries:
    - tesseract_kinematics_kdl_factories
    - tesseract_kinematics_core_factories
  fwd_kin_plugins:
    manipulator:
      default: KDLFwdKinChain
      plugins:
        KDLFwdKinChain:
          class: KDLFwdKinChainFactory
          config:
            base_link: {BASE}
            tip_link: {TIP}
  inv_kin_plugins:
    manipulator:
      default: ROPInvKinLMA
      plugins:
        KDLInvKinChainLMA:
          class: KDLInvKinChainLMAFactory
          config:
            base_link: {BASE}
            tip_link: {TIP}
        KDLInvKinChainNR_JL:
          class: KDLInvKinChainNR_JLFactory
          config:
            base_link: {BASE}
            tip_link: {TIP}
"""
        + rop("ROPInvKinLMA", "KDLInvKinChainLMAFactory")
        + rop("ROPInvKinNRJL", "KDLInvKinChainNR_JLFactory")
    )
    srdf_path = directory / "panda.srdf"
    srdf_path.write_text(
        f"""<?xml version="1.0" ?>
<robot name="panda">
  <group name="manipulator">
    <chain base_link="{BASE}" tip_link="{TIP}" />
  </group>
  <kinematics_plugin_config filename="{yaml_path}"/>
</robot>
"""
    )
    return srdf_path


def isometry(p, r):
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = r, p
    t = Isometry3d.Identity()
    t.setMatrix(m)
    return t


def manipulator_info(solver):
    mi = ManipulatorInfo()
    mi.manipulator = "manipulator"
    mi.tcp_frame = TIP
    mi.working_frame = BASE
    mi.manipulator_ik_solver = solver
    return mi


def ik_inputs(p, r):
    ik = KinGroupIKInput()
    ik.pose = isometry(p, r)
    ik.tip_link_name = TIP
    ik.working_frame = BASE
    iks = KinGroupIKInputs()
    iks.append(ik)
    return iks


def rung_sizes(env, solver, poses):
    """Vertices of every Cartesian rung as Tesseract's Descartes sampler makes them: the kinematic
    group's IK from a zero seed (DescartesRobotSampler's fixed seed), filtered by the joint limits."""
    group = env.getKinematicGroup("manipulator", solver)
    zero = np.zeros(len(list(group.getJointNames())))
    return [len(group.calcInvKin(ik_inputs(p, r), zero)) for p, r in poses]


def plan_descartes(env, solver, joints, start, goal_q, poses):
    """One Descartes plan; poses are the Cartesian rungs 1 … N−1 (the last replaced by goal_q
    when given). Returns (info, joint states or None)."""
    mi = manipulator_info(solver)
    program = CompositeInstruction("DEFAULT")
    program.setManipulatorInfo(mi)

    def append(waypoint_poly):
        move = MoveInstruction(waypoint_poly, MoveInstructionType_LINEAR, "DEFAULT", mi)
        program.appendMoveInstruction(MoveInstructionPoly_wrap_MoveInstruction(move))

    # Keep every waypoint object alive until the plan is done (SWIG wrappers of C++ objects).
    keep = [JointWaypoint(joints, np.asarray(start, dtype=float))]
    append(JointWaypointPoly_wrap_JointWaypoint(keep[-1]))
    for k, (p, r) in enumerate(poses):
        if goal_q is not None and k == len(poses) - 1:
            keep.append(JointWaypoint(joints, np.asarray(goal_q, dtype=float)))
            append(JointWaypointPoly_wrap_JointWaypoint(keep[-1]))
        else:
            keep.append(CartesianWaypoint(isometry(p, r)))
            append(CartesianWaypointPoly_wrap_CartesianWaypoint(keep[-1]))
    profile = DescartesDefaultPlanProfileD()
    profile.target_pose_fixed = True  # the exact pose: no sampling about the tool axis
    profile.enable_collision = False
    profile.enable_edge_collision = False
    profile.allow_collision = True  # no collision checker at all (free space)
    profile.use_redundant_joint_solutions = False  # no ±2π copies: every Panda joint spans < 2π
    profile.manipulator_ik_solver = solver
    profiles = ProfileDictionary()
    profiles.addProfile(NAMESPACE, "DEFAULT", cast_DescartesPlanProfileD(profile))
    request = PlannerRequest()
    request.instructions = program
    request.env = env
    request.profiles = profiles
    planner = DescartesMotionPlannerD(NAMESPACE)
    c0, t0 = time.process_time(), time.perf_counter()
    response = planner.solve(request)
    seconds, cpu = time.perf_counter() - t0, time.process_time() - c0
    info = {"planned": bool(response.successful), "status": str(response.message), "seconds": seconds,
            "cpu_seconds": cpu}
    if not response.successful:
        return info, None
    states = []
    # Each object below refers into the one before it (SWIG wrappers of C++ references): keep
    # every one alive while the next is read.
    results = response.results
    flat = results.flatten()
    for instruction in flat:
        move = InstructionPoly_as_MoveInstructionPoly(instruction)
        waypoint = move.getWaypoint()
        state = WaypointPoly_as_StateWaypointPoly(waypoint)
        states.append(np.array(state.getPosition(), dtype=float).flatten())
    return info, np.array(states)


def describe_result(panda, path, s_values, states, tol):
    """Metric plus where the path's largest joint step lies (branch switches show up there)."""
    out = metric(panda, path, states, tol)
    steps = np.max(np.abs(np.diff(states, axis=0)), axis=1)
    k = int(np.argmax(steps))
    out["path_states"] = len(states)
    out["max_rung_step"] = float(steps[k])
    out["max_rung_step_at"] = [float(s_values[k]), float(s_values[k + 1])]
    # Rungs whose own pose misses the path (they are exact IK solutions, so this stays ~1e-5 or less)
    worst = 0.0
    for q, s in zip(states, s_values):
        p, r = panda.fk(q)
        tp, tr = path.pose_at(s)
        worst = max(worst, float(np.linalg.norm(p - tp)), rotation_angle_between(tr, r))
    out["max_rung_pose_error"] = worst
    return out


def summarize(runs):
    planned = [r for r in runs if r.get("planned")]

    def stat(key, fn):
        vals = [r[key] for r in planned if r.get(key) is not None]
        return float(fn(vals)) if vals else None

    return {
        "runs": len(runs),
        "planned_rate": len(planned) / len(runs) if runs else None,
        "success_rate": sum(bool(r.get("success")) for r in runs) / len(runs) if runs else None,
        "max_translation_deviation_m": stat("max_translation_deviation_m", np.max),
        "max_rotation_deviation_rad": stat("max_rotation_deviation_rad", np.max),
        "goal_translation_error_m": stat("goal_translation_error_m", np.max),
        "goal_rotation_error_rad": stat("goal_rotation_error_rad", np.max),
        "max_rung_step": stat("max_rung_step", np.max),
        "path_states": stat("path_states", np.max),
        "mean_seconds": float(np.mean([r["seconds"] for r in runs])) if runs else None,
        "mean_cpu_seconds": (float(np.mean([r["cpu_seconds"] for r in runs]))
                             if runs and all("cpu_seconds" in r for r in runs) else None),
    }


def fmt(v, spec):
    return "—" if v is None else format(v, spec)


def pct(v):
    return "—" if v is None else f"{100 * v:.0f}"


def write_markdown(path, results):
    planners = results["planners"]
    problems = results["problems"]
    cfg = results["descartes"]
    ladder = results["mpao"].get("ladder")
    lines = [
        "# Descartes cross-check of the constrained " + ("and ladder planners" if ladder else "planner"),
        "",
        "Free-space drawer and door problems (`mpao baseline crosscheck --export`): a Panda at the origin,",
        "only the task constraint — no scene, no base column, no collision checks of any kind. Descartes",
        "is Tesseract's `DescartesMotionPlannerD` with `DescartesDefaultPlanProfileD` (tesseract-robotics "
        f"{results['versions']['tesseract_robotics']} from PyPI: descartes_light's ladder-graph solver).",
        "Each task path is sampled at N poses evenly spaced in its parameter: rung 0 is the problem's start",
        "configuration (fixed), rungs 1 … N−1 the `panda_hand_tcp` poses on the path, the last "
        + ("the problem's goal configuration (fixed, `--goal joint`)." if cfg["goal"] == "joint" else "the goal pose."),
        "A rung's vertices are the IK solutions of its pose, edges cost the squared joint distance, and",
        "the solver returns the cheapest path through the ladder; no collision checks, exact poses (no",
        "sampling about the tool axis). IK: " + "; ".join(
            f"`{k}` = {IK_SOLVERS[k][1]}" for k in cfg["ik"]) + "; joint 1 is sampled every "
        f"{cfg['joint1_resolution']:g} rad over its limits. Tesseract's Descartes sampler always seeds the IK",
        "with joint values 0: *zero seed* is that, as shipped; *start seed* moves every joint's zero to the",
        "problem's start configuration in the URDF that Tesseract loads (origins turned, limits shifted: the",
        "same robot), so the same sampler seeds KDL at the start configuration.",
        "Success is mpao's metric: densify the joint path (the N rung configurations) to ≤ 0.01 rad, every",
        "state within 0.01 m and 0.01 rad of the task path, last state within 0.01 m / 0.01 rad of the",
        "goal, measured with the metric reimplemented in numpy (`tools/crosscheck_metric.py`, pinocchio FK)"
        + (";" if results["mpao"] else "."),
    ]
    if results["mpao"]:
        lines.append(
            "mpao's rows are `mpao baseline crosscheck` (its constrained RRT-Connect on the task manifold"
            + (" and, `mpao ladder`, its own ladder-graph planner" if ladder else "")
            + f"; {results['mpao_budget_s']:g} s budget, one run, measured by its own `PlanChecker` with the"
            " same metric: mpao's JSON holds no joint paths to re-measure)."
        )
    if ladder:
        s = ladder["ladder_settings"]
        lines += textwrap.wrap(
            "mpao's ladder (`--planner ladder`) is a ladder graph like Descartes': rung 0 is the problem's start "
            "configuration (fixed), then the poses of mpao's waypoints on the task path (evenly spaced in its "
            f"parameter) with {s['substeps'] - 1} more on the screw motion between each pair, one state per rung "
            "(its path poses), the last the goal pose. A rung's vertices are SeqIK's state from the start, IK "
            "warm-started from each vertex reached on the rung before (free, and with the redundancy joint "
            f"panda_joint7 locked {s['shift']:g} rad either side) and, every {s['sweep_every']} rungs, IK from "
            f"random seeds with panda_joint7 locked at {s['redundancy_steps']} values over its range "
            f"({s['sweep_attempts']} seeds each), up to {s['max_vertices']} vertices per rung besides SeqIK's. "
            f"An edge moves no joint more than {s['max_chord']:g} rad, costs the joint distance and passes only if "
            "its chord, densified as the metric does, stays within the metric's tolerances of the task path "
            "(tested lazily, cheapest first); the search returns the cheapest path.",
            width=100,
        )
    lines += [
        f"Descartes is deterministic; its time is the mean wall-clock time of `planner.solve` over {results['runs']}",
        "runs (IK sampling, graph building and search, all in C++), beside its CPU time.",
        "",
        "Made by:",
        "",
        "```sh",
        results["command"],
        "```",
        "",
        f"Versions: tesseract-robotics {results['versions']['tesseract_robotics']}, pinocchio "
        f"{results['versions']['pinocchio']}, Python {results['versions']['python']}; machine: "
        f"{results['versions']['machine']}"
        + (f" (load average {results['versions']['load_average_before'][0]:.1f} when the run began: times are "
           "wall-clock and stretch on a busy machine)." if "load_average_before" in results["versions"] else "."),
        "",
        "## Totals",
        "",
        "| Planner | Problems | Planned (%) | Success (%) | Max transl. dev. (m) | Max rot. dev. (rad) | Mean time (s) |",
        "|---|---|---|---|---|---|---|",
    ]
    for name in planners:
        t = results["totals"][name]
        lines.append(
            f"| {name} | {len(problems)} | {pct(t['planned_rate'])} | {pct(t['success_rate'])} | "
            f"{fmt(t['max_translation_deviation_m'], '.5f')} | {fmt(t['max_rotation_deviation_rad'], '.5f')} | "
            f"{fmt(t['mean_seconds'], '.4f')} |"
        )
    lines += [
        "",
        "## Per problem",
        "",
        "Path poses: the Descartes rungs (start configuration included); for mpao, the states of its path.",
        "Largest step: the largest joint move (max-norm) between consecutive states of the returned path.",
        "",
        "| Problem | Planner | Path poses | Solved | Success | Max transl. dev. (m) | Max rot. dev. (rad) | Goal error (m / rad) | Largest step (rad) | Time (s) | CPU (s) |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for p in problems:
        for name in planners:
            t = results["per_problem"][p["name"]][name]
            if not t["runs"]:
                continue
            goal = ("—" if t["goal_translation_error_m"] is None else
                    f"{t['goal_translation_error_m']:.1e} / {t['goal_rotation_error_rad']:.1e}")
            solved = "yes" if t["planned_rate"] == 1 else ("no" if t["planned_rate"] == 0 else pct(t["planned_rate"]) + " %")
            success = "yes" if t["success_rate"] == 1 else ("no" if t["success_rate"] == 0 else pct(t["success_rate"]) + " %")
            lines.append(
                f"| {p['name']} | {name} | {fmt(t['path_states'], '.0f')} | {solved} | {success} | "
                f"{fmt(t['max_translation_deviation_m'], '.5f')} | {fmt(t['max_rotation_deviation_rad'], '.5f')} | {goal} | "
                f"{fmt(t['max_rung_step'], '.3f')} | {fmt(t['mean_seconds'], '.4f')} | {fmt(t['mean_cpu_seconds'], '.4f')} |"
            )
    lines += ["", "## Descartes runs that failed", ""]
    failed = 0
    for name in planners:
        if not name.startswith("Descartes"):
            continue
        for pname, runs in results["runs_detail"][name].items():
            r = runs[0]
            if r.get("success"):
                continue
            failed += 1
            sizes = r.get("rung_sizes", [])
            empty = [i + 1 for i, n in enumerate(sizes) if n == 0]
            if not r.get("planned"):
                why = f"no solution ({r.get('status')})"
                if empty:
                    why += f"; rungs {empty} of the ladder have no IK solution within the joint limits"
            else:
                lo, hi = r["max_rung_step_at"]
                why = (
                    f"planned, but deviates {r['max_translation_deviation_m']:.4f} m / "
                    f"{r['max_rotation_deviation_rad']:.4f} rad (goal error {r['goal_translation_error_m']:.1e} m); "
                    f"every rung is on the path (≤ {r['max_rung_pose_error']:.1e}) but the path moves up to "
                    f"{r['max_rung_step']:.2f} rad between the rungs at s = {lo:.3f} and {hi:.3f}, so the "
                    "linear densification between them leaves the task path"
                )
                if sizes:
                    why += f" (vertices per Cartesian rung: {min(sizes)}–{max(sizes)})"
            lines.append(f"- {name}, `{pname}`: {why}.")
    if not failed:
        lines.append("None.")
    lines += [
        "",
        "## Reading the numbers",
        "",
        "- Descartes checks nothing between rungs: its edges are valid whatever their length, so a path",
        "  that switches between IK branches (a large step) is returned as a solution and fails mpao's",
        "  metric only after densification. mpao's planners check the constraint along every edge"
        + (" (the\n  ladder every chord between rungs), so a path they return passes the metric by construction."
           if ladder else "."),
        "- Tesseract's Descartes sampler seeds the IK with the same fixed configuration for every pose and",
        "  keeps what the solver returns: with KDL that is one solution per joint-1 sample (ROPInvKin) or",
        "  per rung (plain KDL), not every branch of the 7-DOF arm's self-motion. From the zero seed KDL",
        "  misses the start's branch or whole rungs (empty rungs: no plan; a missing branch: the cheapest",
        "  path switches branches between two rungs and leaves the task path); from the start seed the",
        "  branch that the start lies on is found along the whole path, as long as the joint-1 samples are",
        "  dense enough to keep a vertex of it on every rung: on the six default problems with 28 poses, the",
        "  start seed planned 4 of 6 at 0.1 rad (drawer_1 and door_2 switch branches), 6 of 6 at 0.05 and",
        "  0.02 rad; the zero seed 2 of 6 at all three (`--joint1-resolution`; runs kept in",
        "  docs/results/descartes_crosscheck/joint1_resolution_*).",
        "- Start and goal are the first and last configurations of one SeqIK decode (mpao's), so they lie",
        "  on one branch; Descartes' rung 0 is the start configuration, its last rung "
        + ("the goal configuration." if cfg["goal"] == "joint" else "any IK solution of the goal pose."),
        "- The thread count of descartes_light's graph building is not exposed by these bindings; the CPU",
        "  column (process CPU time during `solve`) shows how much of the machine it used. Descartes' time",
        "  grows with poses × joint-1 samples (one KDL solve each); mpao's constrained planner plans the",
        "  same problems in milliseconds" + (", its ladder in tens of milliseconds" if ladder else "")
        + ", so compare success and deviation first.",
        f"- Tesseract's `{TIP}` (from mpao's URDF) agrees with pinocchio's (example-robot-data) to "
        f"{results['tcp_agreement']:.1e} m/rad at every start and goal.",
        "",
        "Problems:",
        "",
    ]
    for p in problems:
        lines.append(f"- `{p['name']}` ({p['kind']}): {p['description']}")
    lines.append("")
    path.write_text("\n".join(lines))


def parse_list(text, kind):
    try:
        return [kind(v) for v in text.split(",") if v.strip()]
    except ValueError as e:
        raise SystemExit(f"bad list {text!r}: {e}")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--problems", type=pathlib.Path, help="problem file (default: export one)")
    ap.add_argument("--count", type=int, default=6, help="problems to export when --problems is not given")
    ap.add_argument("--poses", default="28,56", help="path poses N per plan, comma-separated (rungs, start included)")
    ap.add_argument("--ik", default="rop-lma", help="IK solvers, comma-separated: " + ", ".join(IK_SOLVERS))
    ap.add_argument("--joint1-resolution", type=float, default=0.05,
                    help="ROPInvKin's sampling step of panda_joint1 (rad)")
    ap.add_argument("--seed", default="zero,start",
                    help="IK seed, comma-separated: zero (Tesseract's own: joint values 0) and/or start (the "
                         "problem's start configuration, by moving the joints' zeros there in the URDF)")
    ap.add_argument("--goal", choices=["pose", "joint"], default="pose",
                    help="last rung: the goal pose (Cartesian) or the problem's goal configuration")
    ap.add_argument("--runs", type=int, default=3, help="timing runs per problem and configuration")
    ap.add_argument("--mpao", type=pathlib.Path, default=ROOT / "target/release/mpao")
    ap.add_argument("--mpao-budget", type=float, default=5.0, help="mpao's budget per run (s)")
    ap.add_argument("--no-mpao", action="store_true", help="skip mpao's planners")
    ap.add_argument("--urdf", type=pathlib.Path, default=ROOT / "crates/mpao-robot/assets/panda.urdf",
                    help="URDF that Tesseract loads (mpao's Panda, with panda_hand_tcp)")
    ap.add_argument("--results-dir", type=pathlib.Path, default=ROOT / "docs/results/descartes_crosscheck")
    ap.add_argument("--report", type=pathlib.Path, help="markdown report (default: RESULTS_DIR/results.md)")
    ap.add_argument("--report-only", action="store_true",
                    help="rewrite the markdown report from RESULTS_DIR/results.json without planning")
    args = ap.parse_args()
    report = args.report or args.results_dir / "results.md"
    if args.report_only:
        doc = json.loads((args.results_dir / "results.json").read_text())
        write_markdown(report, doc)
        print(f"wrote {report}", file=sys.stderr)
        return 0
    load_before = list(os.getloadavg())  # timings are wall-clock: say how busy the machine was
    poses_list = parse_list(args.poses, int)
    iks = parse_list(args.ik, str)
    seeds = parse_list(args.seed, str)
    for k in seeds:
        if k not in SEEDS:
            raise SystemExit(f"--seed {k!r}: expected one of {', '.join(SEEDS)}")
    if not poses_list or min(poses_list) < 2 or args.runs < 1 or args.joint1_resolution <= 0:
        raise SystemExit("--poses must be >= 2, --runs >= 1, --joint1-resolution > 0")
    for k in iks:
        if k not in IK_SOLVERS:
            raise SystemExit(f"--ik {k!r}: expected one of {', '.join(IK_SOLVERS)}")
    args.results_dir.mkdir(parents=True, exist_ok=True)
    problems_path = args.problems
    if problems_path is None:
        problems_path = args.results_dir / "problems.json"
        subprocess.run([str(args.mpao), "baseline", "crosscheck", "--export", str(problems_path),
                        "--count", str(args.count)], check=True)
    spec = read_problem_file(problems_path)
    tol = spec["tolerances"]
    panda = Panda(spec["tcp_frame"], spec["joints"])
    if spec["tcp_frame"] != TIP:
        raise SystemExit(f"{problems_path}: tcp_frame {spec['tcp_frame']!r}, this script plans {TIP!r}")
    lower, upper = np.array(spec["lower"]), np.array(spec["upper"])
    note_joint_limits(panda, lower, upper)

    tmp = tempfile.TemporaryDirectory(prefix="descartes_crosscheck_")
    srdf = write_tesseract_config(pathlib.Path(tmp.name), args.joint1_resolution)
    locator = GeneralResourceLocator()  # kept alive as long as the environments

    def load(urdf):
        env = Environment()
        if not env.init(FilesystemPath(str(urdf)), FilesystemPath(str(srdf)), locator):
            raise SystemExit(f"tesseract could not load {urdf} with {srdf}")
        return env

    env_zero = load(args.urdf)
    fk_group = env_zero.getKinematicGroup("manipulator", IK_SOLVERS[iks[0]][0])
    if list(fk_group.getJointNames()) != list(spec["joints"]):
        raise SystemExit(f"tesseract's joints {list(fk_group.getJointNames())} differ from the file's {spec['joints']}")
    limits = np.asarray(fk_group.getLimits().joint_limits)
    if np.max(np.abs(limits[:, 0] - lower)) > 1e-6 or np.max(np.abs(limits[:, 1] - upper)) > 1e-6:
        print(f"note: {args.urdf.name}'s joint limits differ from the file's; Descartes keeps to the URDF's",
              file=sys.stderr)

    descartes = {}  # planner label -> problem -> runs
    problems, tcp_agreement = [], 0.0
    for i, p in enumerate(spec["problems"]):
        where = f"{problems_path}: problems[{i}]"
        path, start, goal = read_problem(p, where)
        check_on_path(panda, path, start, goal, where, spec["tcp_frame"])
        problems.append({"name": p["name"], "kind": p.get("kind", ""), "description": p.get("description", ""),
                         "path_end": path.end})
        for seed in seeds:
            # Tesseract's joint values are q − offset; its Descartes sampler seeds the IK at offset.
            if seed == "zero":
                env, offset = env_zero, np.zeros(7)
            else:
                offset = start[:7].copy()
                env = load(shifted_urdf(args.urdf, spec["joints"], offset, pathlib.Path(tmp.name) / f"panda_{i}.urdf"))
            # The TCP frames agree (Tesseract on mpao's URDF, shifted or not, against pinocchio).
            group = env.getKinematicGroup("manipulator", IK_SOLVERS[iks[0]][0])
            for q in (start[:7], goal[:7]):
                t = group.calcFwdKin(q - offset)[TIP]
                pp, rr = panda.fk(q)
                tcp_agreement = max(tcp_agreement, float(np.linalg.norm(np.asarray(t.translation()).flatten() - pp)),
                                    rotation_angle_between(np.asarray(t.rotation()), rr))
            if tcp_agreement > 1e-6:
                raise SystemExit(f"{where}: tesseract's {TIP} ({seed} seed) differs from pinocchio's by {tcp_agreement:.1e}")
            for ik in iks:
                solver = IK_SOLVERS[ik][0]
                for n in poses_list:
                    label = f"Descartes {ik}, {seed} seed, {n} poses"
                    s_values = np.linspace(0.0, path.end, n)
                    poses = [path.pose_at(s) for s in s_values[1:]]
                    sizes = rung_sizes(env, solver, poses)
                    runs, first = [], None
                    for run in range(args.runs):
                        r, states = plan_descartes(env, solver, spec["joints"], start[:7] - offset,
                                                   goal[:7] - offset if args.goal == "joint" else None, poses)
                        r["run"] = run
                        r["rung_sizes"] = sizes
                        if states is not None:
                            states = states + offset
                            r.update(describe_result(panda, path, s_values, states, tol))
                            r["max_start_error"] = float(np.max(np.abs(states[0] - start[:7])))
                            r["max_joint_limit_violation"] = float(max(np.max(lower - states), np.max(states - upper), 0.0))
                            if first is None:
                                first = states
                            else:  # Descartes is deterministic: the same path every run
                                r["same_as_run_0"] = bool(states.shape == first.shape
                                                          and np.allclose(states, first, atol=1e-12))
                        else:
                            r["success"] = False
                        runs.append(r)
                        print(
                            f"{p['name']} {label} run {run}: planned={r['planned']} success={r.get('success')} "
                            f"dev=({fmt(r.get('max_translation_deviation_m'), '.5f')} m, "
                            f"{fmt(r.get('max_rotation_deviation_rad'), '.5f')} rad) "
                            f"step={fmt(r.get('max_rung_step'), '.3f')} t={r['seconds']:.3f}s cpu={r['cpu_seconds']:.3f}s "
                            f"vertices/rung={min(sizes)}–{max(sizes)}",
                            file=sys.stderr, flush=True,
                        )
                    if first is not None:
                        runs[0]["states"] = first.tolist()
                    descartes.setdefault(label, {})[p["name"]] = runs

    mpao_runs, mpao_meta = {}, {}
    if not args.no_mpao:
        for key, planner_args in MPAO_PLANNERS.items():
            cmd = [str(args.mpao), "baseline", "crosscheck", "--problems", str(problems_path), "--budget",
                   str(args.mpao_budget), "--runs", "1", *planner_args, "--json"]
            out = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
            mpao_meta[key] = {k: v for k, v in out.items() if k != "results"}
            # mpao's own figures (its PlanChecker, the same metric): its JSON has no joint path to re-measure.
            for r in out["results"]:
                r["max_rung_step"] = None
                mpao_runs.setdefault(f"mpao {key}", {}).setdefault(r["problem"], []).append(r)
                print(f"{r['problem']} mpao/{key}: success={r['success']} t={r['seconds']:.4f}s",
                      file=sys.stderr, flush=True)

    planners = dict(descartes)
    planners.update(mpao_runs)
    def shown(path):
        full = path.resolve()
        return full.relative_to(ROOT) if full.is_relative_to(ROOT) else full

    rel = shown(problems_path)
    command = (
        "cargo build --release -p mpao-cli\n"
        "python3 -m venv .venv-descartes && .venv-descartes/bin/pip install tesseract-robotics pin example-robot-data numpy\n"
        ".venv-descartes/bin/python tools/descartes_crosscheck.py"
        + (f" --problems {rel}" if args.problems is not None else f" --count {args.count}")
        + f" --poses {args.poses} --ik {args.ik} --seed {args.seed} --joint1-resolution {args.joint1_resolution:g}"
        + (" --goal joint" if args.goal == "joint" else "")
        + f" --runs {args.runs}"
        + (" --no-mpao" if args.no_mpao else "")
        + (f" --results-dir {shown(args.results_dir)}"
           if args.results_dir.resolve() != (ROOT / "docs/results/descartes_crosscheck").resolve() else "")
    )

    def rows(by_problem, name):
        return summarize(by_problem.get(name, []))

    doc = {
        "generator": "tools/descartes_crosscheck.py",
        "command": command,
        "problems_file": str(rel),
        "runs": args.runs,
        "collision_checks": "none (free space: only the task constraint)",
        "tolerances": tol,
        "descartes": {
            "planner": "tesseract_planning DescartesMotionPlanner<double> (descartes_light LadderGraphSolver)",
            "profile": {"target_pose_fixed": True, "enable_collision": False, "enable_edge_collision": False,
                        "allow_collision": True, "use_redundant_joint_solutions": False,
                        "edge_evaluator": "EuclideanDistanceEdgeEvaluator (squared joint distance, no limit)",
                        "state_evaluator": "EuclideanDistanceStateEvaluator (default)"},
            "ik": iks,
            "ik_solvers": {k: {"plugin": IK_SOLVERS[k][0], "description": IK_SOLVERS[k][1]} for k in iks},
            "joint1_resolution": args.joint1_resolution,
            "manipulator_reach": MANIPULATOR_REACH,
            "ik_seed": "DescartesRobotSampler's fixed seed, joint values 0: with seed 'zero' the URDF's zeros, with "
                       "'start' the problem's start configuration (the URDF's joint zeros moved there)",
            "seeds": seeds,
            "poses": poses_list,
            "goal": args.goal,
            "urdf": str(shown(args.urdf)),
        },
        "tcp_agreement": tcp_agreement,
        "mpao": mpao_meta,
        "mpao_budget_s": args.mpao_budget,
        "versions": {"tesseract_robotics": metadata.version("tesseract-robotics"), "pinocchio": pin.__version__,
                     "python": platform.python_version(), "machine": f"{platform.machine()}, {os.cpu_count()} cores",
                     "load_average_before": load_before},
        "problems": problems,
        "planners": list(planners),
        "totals": {name: summarize([r for runs in by_problem.values() for r in runs])
                   for name, by_problem in planners.items()},
        "per_problem": {p["name"]: {name: rows(by_problem, p["name"]) for name, by_problem in planners.items()}
                        for p in problems},
        "runs_detail": planners,
    }
    (args.results_dir / "results.json").write_text(json.dumps(doc, indent=1) + "\n")
    write_markdown(report, doc)
    print(f"wrote {args.results_dir / 'results.json'} and {report}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    code = main()
    sys.stdout.flush()
    sys.stderr.flush()
    # tesseract-robotics' SWIG bindings print "detected a memory leak" reports at interpreter
    # shutdown; everything is written by now, so leave without the shutdown.
    os._exit(code)
