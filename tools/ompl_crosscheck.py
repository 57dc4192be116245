#!/usr/bin/env python3
"""Cross-check of mpao's constrained planner against OMPL's constrained state spaces.

On the free-space drawer and door problems that `mpao baseline crosscheck --export` writes (only
the task constraint: no scene, no base column, no collision checks of any kind), this runs OMPL's
RRTConnect on ProjectedStateSpace, AtlasStateSpace and TangentBundleStateSpace with the same
constraint (ambient state = 7 Panda joints + the path parameter s; F = SE(3) error between the
`panda_hand_tcp` pose and the task path at s, Jacobian [-J(q), dpath/ds]) and the same time budget,
and measures every solution with mpao's metric reimplemented in numpy (tools/crosscheck_metric.py,
shared with tools/descartes_crosscheck.py: densify the joint path to <= 0.01 rad per joint, every
state within 0.01 m / 0.01 rad of the task path with mpao's closest-point rule, last state within
0.01 m / 0.01 rad of the goal pose). Then it runs
`mpao baseline crosscheck --problems ... --json` for both of mpao's variants (projected,
tangent-bundle) and writes RESULTS_DIR/results.json and the markdown report.

FK is pinocchio on example-robot-data's Panda, an implementation independent of mpao's (they agree
to 1e-9, crates/mpao-robot/tests/fixtures/panda_pinocchio_fk.json); the script checks that the TCP
frame agrees with mpao's on every problem's start and goal (FK on the task path to 1e-4).

Setup (once):  python3 -m venv .venv && .venv/bin/pip install ompl==2.0.1 pin example-robot-data numpy
Build mpao:    cargo build --release -p mpao-cli
Run:           .venv/bin/python tools/ompl_crosscheck.py --budget 5 --runs 3
               (exports the problems with target/release/mpao first unless --problems is given)
"""
import argparse
import json
import os
import pathlib
import platform
import subprocess
import sys
import time

import numpy as np
import pinocchio as pin

import ompl.base as ob
import ompl.geometric as og
import ompl.util as ou

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from crosscheck_metric import (  # noqa: E402  (the metric shared with tools/descartes_crosscheck.py)
    Panda,
    check_on_path,
    metric,
    note_joint_limits,
    pose_error,
    read_problem,
    read_problem_file,
)

ROOT = pathlib.Path(__file__).resolve().parents[1]
OMPL_SPACES = ["projected", "atlas", "tangent_bundle"]
MPAO_VARIANTS = ["projected", "tangent-bundle"]


class TaskConstraint(ob.Constraint):
    """F(q, s) = pose_error(FK(q), path(s)) in R^6 on the ambient R^8, Jacobian [-J, dpath/ds]."""

    def __init__(self, panda, path, tolerance):
        super().__init__(8, 6, tolerance)
        self.panda, self.path = panda, path

    def function(self, x, out):
        p, r = self.panda.fk(x[:7])
        tp, tr = self.path.pose_at(x[7])
        out[:] = pose_error(p, r, tp, tr)

    def jacobian(self, x, out):
        _, _, j = self.panda.fk_jac(x[:7])
        out[:, :7] = -j
        out[:, 7] = self.path.tangent(x[7])


def run_ompl(space_kind, panda, path, start, goal, lower, upper, budget, tolerance, enforce_bounds, planner_range):
    rvss = ob.RealVectorStateSpace(8)
    bounds = ob.RealVectorBounds(8)
    for i in range(7):
        bounds.setLow(i, lower[i])
        bounds.setHigh(i, upper[i])
    bounds.setLow(7, 0.0)
    bounds.setHigh(7, path.end)
    rvss.setBounds(bounds)
    constraint = TaskConstraint(panda, path, tolerance)
    if space_kind == "projected":
        css = ob.ProjectedStateSpace(rvss, constraint)
        csi = ob.ConstrainedSpaceInformation(css)
    elif space_kind == "atlas":
        css = ob.AtlasStateSpace(rvss, constraint)
        csi = ob.ConstrainedSpaceInformation(css)
    else:
        css = ob.TangentBundleStateSpace(rvss, constraint)
        csi = ob.TangentBundleSpaceInformation(css)
    ss = og.SimpleSetup(csi)
    # Free space: no collision checks. States must lie within the ambient bounds (joint limits,
    # s ∈ [0, end]) — OMPL's projection does not keep them there, mpao's clamps into them.
    if enforce_bounds:
        ss.setStateValidityChecker(lambda state: css.satisfiesBounds(state))
    else:
        ss.setStateValidityChecker(lambda state: True)
    s0, s1 = css.allocState(), css.allocState()
    s0.copy([float(v) for v in start])
    s1.copy([float(v) for v in goal])
    if space_kind != "projected":
        css.anchorChart(s0)
        css.anchorChart(s1)
    ss.setStartAndGoalStates(s0, s1)
    planner = og.RRTConnect(csi)
    if planner_range is not None:
        planner.setRange(planner_range)
    ss.setPlanner(planner)
    ss.setup()
    t0 = time.perf_counter()
    status = ss.solve(budget)
    seconds = time.perf_counter() - t0
    exact = status.getStatus() == ob.PlannerStatus.EXACT_SOLUTION
    out = {"planned": bool(exact), "status": status.asString(), "seconds": seconds}
    if not exact:
        out["success"] = False
        return out, None
    sol = ss.getSolutionPath()
    out["path_states"] = sol.getStateCount()
    sol.interpolate()  # OMPL's own densification along the manifold's geodesics
    states = np.array([[sol.getState(i)[k] for k in range(8)] for i in range(sol.getStateCount())])
    out["interpolated_states"] = len(states)
    # Largest joint move between consecutive states (max-norm): where it is large, the metric's
    # linear densification leaves the manifold even though every state is on it.
    out["max_state_step"] = float(np.max(np.abs(np.diff(states[:, :7], axis=0)))) if len(states) > 1 else 0.0
    # The projection does not enforce the ambient bounds: s may leave [0, end] (the hand then
    # follows the path's extension past its ends, which the metric's clamped closest point sees).
    out["s_range"] = [float(states[:, 7].min()), float(states[:, 7].max())]
    out["max_joint_limit_violation"] = float(max(np.max(lower - states[:, :7]), np.max(states[:, :7] - upper), 0.0))
    out["max_constraint_residual"] = float(max(np.linalg.norm(constraint_value(constraint, x)) for x in states))
    return out, states


def constraint_value(constraint, x):
    out = np.zeros(6)
    constraint.function(x, out)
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
        "mean_translation_deviation": stat("max_translation_deviation_m", np.mean),
        "max_translation_deviation_m": stat("max_translation_deviation_m", np.max),
        "mean_rotation_deviation": stat("max_rotation_deviation_rad", np.mean),
        "max_rotation_deviation_rad": stat("max_rotation_deviation_rad", np.max),
        "mean_seconds": float(np.mean([r["seconds"] for r in runs])) if runs else None,
    }


def fmt(v, spec):
    return "—" if v is None else format(v, spec)


def write_markdown(path, results, command):
    planners = results["planners"]
    problems = results["problems"]
    lines = [
        "# OMPL cross-check of the constrained planner",
        "",
        "Free-space drawer and door problems (`mpao baseline crosscheck --export`): a Panda at the origin,",
        "only the task constraint — no scene, no base column, no collision checks of any kind (OMPL's",
        "validity checker only rejects states outside the ambient bounds — joint limits and s ∈ [0, end] —",
        "which OMPL's projection does not keep states within and mpao's clamps into"
        + (")." if results["ompl_bounds_check"] else "; off in this run: `--no-bounds-check`).")
        + " Every",
        "planner is RRT-Connect on the same ambient space (7 joints + path parameter s), the same",
        "constraint (SE(3) error of `panda_hand_tcp` from the task path at s, tolerance "
        f"{results['constraint_tolerance']:g}), the same start and goal, "
        f"{results['budget_s']:g} s per run, {results['runs']} runs per problem, one thread.",
        "Success is mpao's metric: densify the joint path to ≤ 0.01 rad, every state within 0.01 m and",
        "0.01 rad of the task path, last state within 0.01 m / 0.01 rad of the goal. OMPL's paths are",
        "first densified by OMPL itself (`PathGeometric::interpolate()`, geodesic states) and measured",
        "with the metric reimplemented in numpy (`tools/crosscheck_metric.py`); mpao's are measured by",
        "`mpao baseline crosscheck` (`PlanChecker`). Deviations are the per-run maxima over the densified",
        "states, averaged (mean) or maximised (max) over the runs that returned a path. No planner",
        "simplifies its path. OMPL's state spaces run with their default settings "
        f"(δ = {results['ompl_defaults']['delta']:g}, ε = {results['ompl_defaults']['epsilon']:g}, "
        f"ρ = {results['ompl_defaults']['rho']:g}, α = {results['ompl_defaults']['alpha']:g}); "
        "mpao's with its defaults (step 0.2, δ = 0.02 max-norm, lazy re-anchoring at ‖F‖ > 0.05).",
        "",
        "Made by:",
        "",
        "```sh",
        command,
        "```",
        "",
        f"Versions: OMPL {results['versions']['ompl']}, pinocchio {results['versions']['pinocchio']}, "
        f"Python {results['versions']['python']}; machine: {results['versions']['machine']}.",
        "",
        "## Totals",
        "",
        "| Planner | Runs | Planned (%) | Success (%) | Mean transl. dev. (m) | Max transl. dev. (m) | Mean rot. dev. (rad) | Max rot. dev. (rad) | Mean time (s) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name in planners:
        t = results["totals"][name]
        lines.append(
            f"| {name} | {t['runs']} | {100 * t['planned_rate']:.0f} | {100 * t['success_rate']:.0f} | "
            f"{fmt(t['mean_translation_deviation'], '.5f')} | {fmt(t['max_translation_deviation_m'], '.5f')} | "
            f"{fmt(t['mean_rotation_deviation'], '.5f')} | {fmt(t['max_rotation_deviation_rad'], '.5f')} | "
            f"{fmt(t['mean_seconds'], '.3f')} |"
        )
    lines += [
        "",
        "## Per problem",
        "",
        "| Problem | Planner | Planned (%) | Success (%) | Mean transl. dev. (m) | Max transl. dev. (m) | Mean rot. dev. (rad) | Max rot. dev. (rad) | Mean time (s) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for p in problems:
        for name in planners:
            t = results["per_problem"][p["name"]][name]
            lines.append(
                f"| {p['name']} | {name} | {100 * t['planned_rate']:.0f} | {100 * t['success_rate']:.0f} | "
                f"{fmt(t['mean_translation_deviation'], '.5f')} | {fmt(t['max_translation_deviation_m'], '.5f')} | "
                f"{fmt(t['mean_rotation_deviation'], '.5f')} | {fmt(t['max_rotation_deviation_rad'], '.5f')} | "
                f"{fmt(t['mean_seconds'], '.3f')} |"
            )
    lines += ["", "## Runs that failed", ""]
    failed = 0
    for name in planners:
        for pname, runs in results["runs_detail"][name].items():
            for r in runs:
                if r.get("success"):
                    continue
                failed += 1
                if not r.get("planned"):
                    why = f"no exact solution within the budget ({r.get('status', 'timeout')})"
                else:
                    why = (
                        f"planned, but deviates {r['max_translation_deviation_m']:.4f} m / "
                        f"{r['max_rotation_deviation_rad']:.4f} rad (goal error {r['goal_translation_error_m']:.1e} m)"
                    )
                    lo, hi = r["s_range"]
                    end = results["path_ends"][pname]
                    if lo < -1e-6 or hi > end + 1e-6:
                        why += (
                            f"; the path parameter leaves [0, {end:.3f}] (s ∈ [{lo:.3f}, {hi:.3f}]): OMPL's "
                            "projection does not enforce the ambient bounds, so the hand follows the task "
                            "path's extension past its end"
                        )
                    elif r.get("max_state_step") is not None:
                        why += (
                            f"; every state is on the manifold (‖F‖ ≤ {r['max_constraint_residual']:.1e}) but "
                            f"consecutive states of the interpolated path are up to {r['max_state_step']:.2f} rad "
                            "apart, so the linear densification between them leaves the task path"
                        )
                lines.append(f"- {name}, `{pname}` run {r['run']}: {why}.")
    if not failed:
        lines.append("None.")
    cost = results["python_constraint_cost_us"]
    lines += [
        "",
        "## Reading the numbers",
        "",
        f"- OMPL's constraint is evaluated in Python (pinocchio's bindings): {cost['function']:.0f} µs per F(x) and "
        f"{cost['jacobian']:.0f} µs per Jacobian on this machine, while mpao evaluates its FK in",
        "  Rust with no interpreter in the loop, so OMPL's times are dominated by the callbacks and are not a measure of OMPL's C++",
        "  speed; compare success and deviation, and times only between OMPL's spaces.",
    ]
    projected = [r for runs in results["runs_detail"].get("OMPL projected", {}).values() for r in runs]
    if any(not r.get("success") for r in projected) and all(r.get("success") or not r.get("planned") for r in projected):
        lines += [
            "- Every failure of OMPL's projected space above is a timeout, none a path off the task path:",
            "  its RRTConnect's geodesic walks (δ = 0.05, each step a Newton projection through the Python",
            "  callbacks) rarely connect the trees within the budget. Setting RRTConnect's range to 0.5 or",
            "  1.0 (`--ompl-range`) instead of OMPL's default did not change that in a 3 s × 1 run check (2 of",
            "  6 problems each). Without the bounds check (`--no-bounds-check`) it plans more often, but its",
            "  paths then leave [0, end] in s or the joint limits and fail the metric or are not executable.",
        ]
    lines += [
        "- Start and goal are the first and last configurations of one SeqIK decode, so they lie on one",
        "  branch of the manifold; the problems test following the constraint, not finding a way around",
        "  obstacles (there are none).",
        "- mpao's planners and the metric run on mpao's FK, OMPL's on pinocchio's; the two agree to 1e-9",
        "  (crates/mpao-robot/tests/fixtures/panda_pinocchio_fk.json), and the script checks each start and",
        "  goal against the task path with pinocchio before planning.",
        "",
        "Problems:",
        "",
    ]
    for p in problems:
        lines.append(f"- `{p['name']}` ({p['kind']}): {p['description']}")
    lines.append("")
    path.write_text("\n".join(lines))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--problems", type=pathlib.Path, help="problem file (default: export one)")
    ap.add_argument("--budget", type=float, default=5.0, help="seconds per run")
    ap.add_argument("--runs", type=int, default=3, help="runs per problem and planner")
    ap.add_argument("--mpao", type=pathlib.Path, default=ROOT / "target/release/mpao")
    ap.add_argument("--results-dir", type=pathlib.Path, default=ROOT / "docs/results/ompl_crosscheck")
    ap.add_argument("--report", type=pathlib.Path, default=ROOT / "docs/ompl_crosscheck.md")
    ap.add_argument("--seed", type=int, default=1, help="OMPL's RNG seed (set once, before all runs)")
    ap.add_argument("--no-bounds-check", action="store_true",
                    help="accept OMPL states outside the joint limits and s range (validity always true)")
    ap.add_argument("--ompl-range", type=float, help="RRTConnect's range (default: OMPL's own choice)")
    ap.add_argument("--report-only", action="store_true",
                    help="rewrite the markdown report from RESULTS_DIR/results.json without planning")
    ap.add_argument("--ompl-only", action="store_true", help="skip mpao's planners")
    args = ap.parse_args()
    if args.budget <= 0 or args.runs < 1:
        raise SystemExit("--budget must be > 0 and --runs >= 1")
    if args.report_only:
        doc = json.loads((args.results_dir / "results.json").read_text())
        write_markdown(args.report, doc, doc["command"])
        print(f"wrote {args.report}", file=sys.stderr)
        return 0
    ou.setLogLevel(ou.LogLevel.LOG_WARN)
    ou.RNG.setSeed(args.seed)
    args.results_dir.mkdir(parents=True, exist_ok=True)
    problems_path = args.problems
    if problems_path is None:
        problems_path = args.results_dir / "problems.json"
        subprocess.run([str(args.mpao), "baseline", "crosscheck", "--export", str(problems_path)], check=True)
    spec = read_problem_file(problems_path)
    tol = spec["tolerances"]
    panda = Panda(spec["tcp_frame"], spec["joints"])
    lower, upper = np.array(spec["lower"]), np.array(spec["upper"])
    note_joint_limits(panda, lower, upper)
    constraint_tolerance = 1e-4  # mpao's ConstrainedSettings::tolerance and OMPL's default

    results = {"ompl": {}, "mpao": {}}
    problems = []
    path_ends = {}
    for i, p in enumerate(spec["problems"]):
        where = f"{problems_path}: problems[{i}]"
        path, start, goal = read_problem(p, where)
        # The TCP frames agree: FK of mpao's IK solutions lies on the task path.
        check_on_path(panda, path, start, goal, where, spec["tcp_frame"])
        path_ends[p["name"]] = path.end
        problems.append({"name": p["name"], "kind": p.get("kind", ""), "description": p.get("description", "")})
        for space in OMPL_SPACES:
            runs = []
            for run in range(args.runs):
                r, states = run_ompl(space, panda, path, start, goal, lower, upper, args.budget,
                                     constraint_tolerance, not args.no_bounds_check, args.ompl_range)
                if states is not None:
                    r.update(metric(panda, path, states[:, :7], tol))
                r["run"] = run
                runs.append(r)
                print(
                    f"{p['name']} ompl/{space} run {run}: planned={r['planned']} success={r.get('success')} "
                    f"dev=({fmt(r.get('max_translation_deviation_m'), '.5f')} m, {fmt(r.get('max_rotation_deviation_rad'), '.5f')} rad) "
                    f"t={r['seconds']:.2f}s",
                    file=sys.stderr,
                    flush=True,
                )
            results["ompl"].setdefault(space, {})[p["name"]] = runs

    mpao_meta = {}
    if not args.ompl_only:
        for variant in MPAO_VARIANTS:
            cmd = [str(args.mpao), "baseline", "crosscheck", "--problems", str(problems_path), "--budget",
                   str(args.budget), "--runs", str(args.runs), "--variant", variant, "--json"]
            out = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
            mpao_meta[variant] = {k: v for k, v in out.items() if k != "results"}
            for r in out["results"]:
                results["mpao"].setdefault(variant, {}).setdefault(r["problem"], []).append(r)
                print(f"{r['problem']} mpao/{variant} run {r['run']}: success={r['success']} t={r['seconds']:.2f}s",
                      file=sys.stderr, flush=True)

    planners = {f"OMPL {s.replace('_', '-')}": results["ompl"][s] for s in OMPL_SPACES}
    planners.update({f"mpao {v}": results["mpao"][v] for v in results["mpao"]})
    # Cost of one constraint evaluation through Python (OMPL calls back into it): OMPL's times
    # include this overhead, mpao's Rust FK does not.
    probe_constraint = TaskConstraint(panda, path, constraint_tolerance)
    x, f_out, j_out = goal.copy(), np.zeros(6), np.zeros((6, 8))
    t0 = time.perf_counter()
    for _ in range(2000):
        probe_constraint.function(x, f_out)
    function_us = (time.perf_counter() - t0) / 2000 * 1e6
    t0 = time.perf_counter()
    for _ in range(2000):
        probe_constraint.jacobian(x, j_out)
    jacobian_us = (time.perf_counter() - t0) / 2000 * 1e6
    probe = ob.AtlasStateSpace(ob.RealVectorStateSpace(8), TaskConstraint(panda, path, constraint_tolerance))
    command = (
        "cargo build --release -p mpao-cli\n"
        "ln -sfn /path/to/venv .venv   # or: python3 -m venv .venv && .venv/bin/pip install ompl==2.0.1 pin example-robot-data numpy\n"
        f".venv/bin/python tools/ompl_crosscheck.py --budget {args.budget:g} --runs {args.runs} --seed {args.seed}"
    )
    doc = {
        "generator": "tools/ompl_crosscheck.py",
        "command": command,
        "problems_file": str(problems_path.relative_to(ROOT) if problems_path.is_relative_to(ROOT) else problems_path),
        "budget_s": args.budget,
        "runs": args.runs,
        "constraint_tolerance": constraint_tolerance,
        "collision_checks": "none (free space: only the task constraint)",
        "ompl_bounds_check": not args.no_bounds_check,
        "tolerances": tol,
        "ompl_defaults": {"delta": probe.getDelta(), "epsilon": probe.getEpsilon(), "rho": probe.getRho(),
                          "alpha": probe.getAlpha(), "lambda": probe.getLambda()},
        "python_constraint_cost_us": {"function": function_us, "jacobian": jacobian_us},
        "ompl_seed": args.seed,
        "ompl_rrtconnect_range": args.ompl_range,
        "mpao": mpao_meta,
        "versions": {"ompl": "2.0.1 (PyPI)", "pinocchio": pin.__version__, "python": platform.python_version(),
                     "machine": f"{platform.machine()}, {os.cpu_count()} cores"},
        "problems": problems,
        "path_ends": path_ends,
        "planners": list(planners),
        "totals": {name: summarize([r for runs in by_problem.values() for r in runs])
                   for name, by_problem in planners.items()},
        "per_problem": {p["name"]: {name: summarize(by_problem.get(p["name"], [])) for name, by_problem in planners.items()}
                        for p in problems},
        "runs_detail": planners,
    }
    (args.results_dir / "results.json").write_text(json.dumps(doc, indent=1) + "\n")
    write_markdown(args.report, doc, command)
    print(f"wrote {args.results_dir / 'results.json'} and {args.report}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    code = main()
    sys.stdout.flush()
    sys.stderr.flush()
    # ompl 2.0.1's nanobind bindings print spurious "leaked instance" reports at interpreter
    # shutdown; everything is written by now, so leave without the shutdown.
    os._exit(code)
