"""mpao's plan metric reimplemented in numpy, shared by the cross-check tools.

`tools/ompl_crosscheck.py` and `tools/descartes_crosscheck.py` import this module: pinocchio FK of
example-robot-data's Panda at a named frame (an implementation independent of mpao's), the task
path (line or arc, mpao_decode::TaskPath) with mpao's closest-point deviation rule, densification
of a joint path (mpao_decode::densify::densify_joint_path) and the metric itself (mpao's
PlanChecker, exhaustive, no collisions: every densified state within the path tolerances of the
task path, the last state within the goal tolerances of the path's end pose), plus the reading
and checking of the problem file that `mpao baseline crosscheck --export` writes.

Needs only numpy and pinocchio (pip install pin example-robot-data numpy).
"""
import json
import pathlib
import sys

import numpy as np
import pinocchio as pin

PROBLEM_KEYS = ["format", "tcp_frame", "joints", "lower", "upper", "tolerances", "problems"]


def find_urdf() -> pathlib.Path:
    for base in map(pathlib.Path, sys.path):
        cand = base / "cmeel.prefix/share/example-robot-data/robots/panda_description/urdf/panda.urdf"
        if cand.exists():
            return cand
    raise SystemExit("example-robot-data's panda.urdf not found: pip install example-robot-data")


class Panda:
    """Pinocchio FK/Jacobian of the 7 arm joints at a named frame."""

    def __init__(self, frame: str, joint_names):
        self.model = pin.buildModelFromUrdf(str(find_urdf()))
        self.data = self.model.createData()
        if not self.model.existFrame(frame):
            raise SystemExit(f"frame {frame!r} is not in example-robot-data's Panda")
        self.frame = self.model.getFrameId(frame)
        ids = [self.model.getJointId(n) for n in joint_names]
        if any(i >= self.model.njoints for i in ids):
            raise SystemExit(f"joints {joint_names} not all in example-robot-data's Panda")
        self.idx_q = [self.model.joints[j].idx_q for j in ids]
        self.idx_v = [self.model.joints[j].idx_v for j in ids]
        self.q = pin.neutral(self.model)

    def fk(self, q):
        self.q[self.idx_q] = q
        pin.framesForwardKinematics(self.model, self.data, self.q)
        m = self.data.oMf[self.frame]
        return m.translation.copy(), m.rotation.copy()

    def fk_jac(self, q):
        self.q[self.idx_q] = q
        pin.computeJointJacobians(self.model, self.data, self.q)
        pin.updateFramePlacements(self.model, self.data)
        m = self.data.oMf[self.frame]
        j = pin.getFrameJacobian(self.model, self.data, self.frame, pin.LOCAL_WORLD_ALIGNED)[:, self.idx_v]
        return m.translation.copy(), m.rotation.copy(), j


def axis_angle(axis, angle):
    return pin.exp3(np.asarray(axis) * angle)


def rotation_angle_between(a, b):
    """mpao_robot::pose::rotation_angle_between: ||log(a^T b)||."""
    rel = a.T @ b
    c = np.clip((np.trace(rel) - 1.0) * 0.5, -1.0, 1.0)
    if c > 0.999999:
        return float(np.linalg.norm(pin.log3(rel)))
    return float(np.arccos(c))


class TaskPath:
    """mpao_decode::TaskPath (line or arc) in the base frame, with mpao's deviation rule."""

    def __init__(self, spec, base_from_world):
        r_bw, t_bw = base_from_world
        self.kind = spec["kind"]
        self.p0 = r_bw @ np.array(spec["start"]["translation"]) + t_bw
        self.r0 = r_bw @ np.array(spec["start"]["rotation"])
        if self.kind == "line":
            self.direction = r_bw @ np.array(spec["direction"])
            self.end = float(spec["length"])
        elif self.kind == "arc":
            self.axis_point = r_bw @ np.array(spec["axis_point"]) + t_bw
            self.axis = r_bw @ np.array(spec["axis_direction"])
            self.end = float(spec["angle"])
        else:
            raise SystemExit(f"path type {self.kind!r}: expected line or arc")

    def pose_at(self, s):
        if self.kind == "line":
            return self.p0 + self.direction * s, self.r0
        r = axis_angle(self.axis, s)
        return self.axis_point + r @ (self.p0 - self.axis_point), r @ self.r0

    def tangent(self, s):
        """d pose / ds as a twist (linear, angular), as mpao's TaskManifold::tangent."""
        if self.kind == "line":
            return np.concatenate([self.direction, np.zeros(3)])
        p, _ = self.pose_at(s)
        return np.concatenate([np.cross(self.axis, p - self.axis_point), self.axis])

    def _radial(self, v):
        return v - self.axis * (v @ self.axis)

    def _closest_arc_parameter(self, p):
        v0 = self._radial(self.p0 - self.axis_point)
        v = self._radial(p - self.axis_point)
        if v @ v < 1e-24 or v0 @ v0 < 1e-24:
            return 0.0
        phi = np.arctan2(self.axis @ np.cross(v0, v), v0 @ v)
        if 0.0 <= phi <= self.end:
            return phi

        def wrap(x):
            y = np.mod(x, 2 * np.pi)
            return min(y, 2 * np.pi - y)

        return 0.0 if wrap(phi) <= wrap(phi - self.end) else self.end

    def deviation(self, p, r):
        """(parameter, translation, rotation) as TaskPath::deviation."""
        if self.kind == "line":
            s = float(np.clip((p - self.p0) @ self.direction, 0.0, self.end))
        else:
            by_position = self._closest_arc_parameter(p)
            rel = r @ self.r0.T
            skew = np.array([rel[2, 1] - rel[1, 2], rel[0, 2] - rel[2, 0], rel[1, 0] - rel[0, 1]])
            by_orientation = 2.0 * np.arctan2(skew @ self.axis, 1.0 + np.trace(rel))
            r_sq = float(self._radial(self.p0 - self.axis_point) @ self._radial(self.p0 - self.axis_point))
            s = float(np.clip((r_sq * by_position + by_orientation) / (r_sq + 1.0), 0.0, self.end))
        pp, pr = self.pose_at(s)
        return s, float(np.linalg.norm(p - pp)), rotation_angle_between(pr, r)


def pose_error(p, r, tp, tr):
    """mpao_decode::ik::pose_error(current, target): (dp, log(R_t R_c^T))."""
    return np.concatenate([tp - p, pin.log3(tr @ r.T)])


def densify(traj, max_step):
    """mpao_decode::densify::densify_joint_path."""
    out = []
    for a, b in zip(traj[:-1], traj[1:]):
        largest = float(np.max(np.abs(b - a)))
        k = max(int(np.ceil(largest / max_step)), 1)
        while largest / k > max_step:
            k += 1
        for j in range(k):
            out.append(a + (b - a) * (j / k))
    out.append(traj[-1])
    return out


def metric(panda, path, joints, tol):
    """mpao's PlanChecker (exhaustive, no collisions) on a joint trajectory (states x 7)."""
    dense = densify(list(joints), tol["max_joint_step"])
    max_t = max_r = 0.0
    for q in dense:
        p, r = panda.fk(q)
        _, dt, dr = path.deviation(p, r)
        max_t, max_r = max(max_t, dt), max(max_r, dr)
    p, r = panda.fk(joints[-1])
    gp, gr = path.pose_at(path.end)
    e = pose_error(p, r, gp, gr)
    goal_t, goal_r = float(np.linalg.norm(e[:3])), float(np.linalg.norm(e[3:]))
    success = (
        max_t <= tol["path_translation"]
        and max_r <= tol["path_rotation"]
        and goal_t <= tol["goal_translation"]
        and goal_r <= tol["goal_rotation"]
    )
    return {
        "success": bool(success),
        "max_translation_deviation_m": max_t,
        "max_rotation_deviation_rad": max_r,
        "goal_translation_error_m": goal_t,
        "goal_rotation_error_rad": goal_r,
        "densified_states": len(dense),
    }


def read_problem_file(problems_path):
    """The problem file of `mpao baseline crosscheck --export`, its top-level fields checked."""
    try:
        spec = json.loads(problems_path.read_text())
    except (OSError, json.JSONDecodeError) as e:
        raise SystemExit(f"{problems_path}: {e}")
    for key in PROBLEM_KEYS:
        if key not in spec:
            raise SystemExit(f"{problems_path}: missing field {key!r}")
    if spec["format"] != "mpao-crosscheck-problems":
        raise SystemExit(f"{problems_path}: format {spec['format']!r} is not mpao-crosscheck-problems")
    return spec


def note_joint_limits(panda, lower, upper):
    """Say so on stderr where the file's joint limits differ from example-robot-data's."""
    pin_lower = panda.model.lowerPositionLimit[panda.idx_q]
    pin_upper = panda.model.upperPositionLimit[panda.idx_q]
    if np.max(np.abs(pin_lower - lower)) > 1e-6 or np.max(np.abs(pin_upper - upper)) > 1e-6:
        print("note: joint limits differ from example-robot-data's; using the file's", file=sys.stderr)


def read_problem(p, where):
    """(task path in the base frame, start, goal) of one problem; start and goal are the 7 joints
    followed by the path parameter (0 at the start, goal_parameter at the goal)."""
    try:
        base = p["base_pose"]
        r_wb, t_wb = np.array(base["rotation"]), np.array(base["translation"])
        path = TaskPath(p["path"], (r_wb.T, -r_wb.T @ t_wb))
        start = np.array(p["start"] + [0.0])
        goal = np.array(p["goal"] + [float(p["goal_parameter"])])
    except (KeyError, TypeError, ValueError) as e:
        raise SystemExit(f"{where}: bad or missing field ({e})")
    if start.shape != (8,) or goal.shape != (8,):
        raise SystemExit(f"{where}: start and goal need 7 joint values")
    return path, start, goal


def check_on_path(panda, path, start, goal, where, frame):
    """The TCP frames agree: FK of mpao's IK solutions (start, goal) lies on the task path."""
    for name, x in [("start", start), ("goal", goal)]:
        pp, rr = panda.fk(x[:7])
        tp, tr = path.pose_at(x[7])
        e = np.linalg.norm(pose_error(pp, rr, tp, tr))
        if e > 1e-4:
            raise SystemExit(f"{where}.{name}: pinocchio's {frame} is {e:.2e} off the path")
