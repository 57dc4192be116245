"""Kinematics and SeqIK against the CLI's JSON on the same inputs, batched against single calls,
and the Jacobian against finite differences of FK."""

import json

import numpy as np
import pytest

import mpao
from conftest import json_lines


def random_configurations(robot, n, seed=0):
    rng = np.random.default_rng(seed)
    return rng.uniform(robot.lower_limits, robot.upper_limits, size=(n, robot.dof))


def test_fk_matches_the_cli_to_1e_12(cli):
    robot = mpao.Robot.panda()
    qs = random_configurations(robot, 25)
    stdin = "".join(json.dumps({"q": q.tolist()}) + "\n" for q in qs)
    for q, line in zip(qs, json_lines(cli(["robot", "fk"], stdin))):
        pose = robot.fk(q)
        assert pose.shape == (4, 4)
        np.testing.assert_allclose(pose[:3, 3], line["translation"], rtol=0, atol=1e-12)
        np.testing.assert_allclose(pose[:3, :3], line["rotation"], rtol=0, atol=1e-12)
        np.testing.assert_array_equal(pose[3], [0, 0, 0, 1])


def test_batched_fk_and_jacobian_equal_single_calls():
    robot = mpao.Robot.panda()
    qs = random_configurations(robot, 40, seed=1)
    batch = robot.fk(qs)
    assert batch.shape == (40, 4, 4)
    jac = robot.jacobian(qs)
    assert jac.shape == (40, 6, 7)
    for k, q in enumerate(qs):
        np.testing.assert_array_equal(batch[k], robot.fk(q))
        np.testing.assert_array_equal(jac[k], robot.jacobian(q))


def test_the_jacobian_is_fks_derivative():
    robot = mpao.Robot.panda()
    q = random_configurations(robot, 1, seed=2)[0]
    j = robot.jacobian(q)
    h = 1e-6
    for i in range(robot.dof):
        dq = np.zeros(robot.dof)
        dq[i] = h
        plus, minus = robot.fk(q + dq), robot.fk(q - dq)
        np.testing.assert_allclose(j[:3, i], (plus[:3, 3] - minus[:3, 3]) / (2 * h), atol=1e-7)
        # The angular column: the skew part of dR Rᵀ.
        w = (plus[:3, :3] - minus[:3, :3]) / (2 * h) @ robot.fk(q)[:3, :3].T
        np.testing.assert_allclose(j[3:, i], [w[2, 1], w[0, 2], w[1, 0]], atol=1e-7)


def test_ik_from_a_seed_matches_the_cli(cli):
    robot = mpao.Robot.panda()
    qs = random_configurations(robot, 10, seed=3)
    seeds = qs + 0.05
    lines = []
    for q, s in zip(qs, seeds):
        pose = robot.fk(q)
        lines.append({"translation": pose[:3, 3].tolist(), "rotation": pose[:3, :3].tolist(), "q_seed": s.tolist()})
    stdin = "".join(json.dumps(l) + "\n" for l in lines)
    for q, s, out in zip(qs, seeds, json_lines(cli(["robot", "ik"], stdin))):
        result = robot.ik(robot.fk(q), seed=s)
        assert result["converged"] == out["converged"] is True
        assert result["iterations"] == out["iterations"]
        np.testing.assert_allclose(result["q"], out["q"], rtol=0, atol=1e-12)
        np.testing.assert_allclose(robot.fk(result["q"])[:3, 3], robot.fk(q)[:3, 3], atol=1e-5)


def drawer_pull(robot):
    """The grasp of the ready pose pulled 0.3 m back along −x (a drawer in front of the robot)."""
    theta0 = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
    start = robot.fk(theta0)
    return theta0, mpao.TaskPath.line(start, [-1.0, 0.0, 0.0], 0.3), start


def test_seqik_matches_the_cli(cli):
    robot = mpao.Robot.panda()
    theta0, path, start = drawer_pull(robot)
    result = mpao.seqik(robot, theta0, path)
    problem = {
        "theta0": theta0.tolist(),
        "path": {
            "kind": "line",
            "start": {"translation": start[:3, 3].tolist(), "rotation": start[:3, :3].tolist()},
            "direction": [-1.0, 0.0, 0.0],
            "length": 0.3,
        },
    }
    out = json.loads(cli(["seqik"], json.dumps(problem)))
    assert result["success"] is out["success"] is True
    assert result["densified_states"] == out["densified_states"]
    np.testing.assert_allclose(result["trajectory"], out["trajectory"], rtol=0, atol=1e-12)
    assert result["trajectory"].shape == (28, 7)
    assert result["max_translation_deviation_m"] == pytest.approx(out["max_translation_deviation_m"], abs=1e-12)


def test_waypoints_of_a_path_are_evenly_spaced():
    robot = mpao.Robot.panda()
    _, path, start = drawer_pull(robot)
    w = path.waypoints(10)
    assert w.shape == (10, 4, 4)
    np.testing.assert_allclose(w[0], start, atol=1e-15)
    np.testing.assert_allclose(w[-1][:3, 3], start[:3, 3] + [-0.3, 0, 0], atol=1e-12)
    np.testing.assert_allclose(np.diff(w[:, 0, 3]), -0.3 / 9, atol=1e-12)
