"""Habits a Python user relies on: exceptions that pickle (multiprocessing sends them back from
workers), `World.objects` built once, lookup by id, and seeds refused with the argument's name."""

import multiprocessing
import pickle
import time

import pytest

import mpao


def test_exceptions_live_in_mpao_and_pickle():
    for cls in (mpao.Error, mpao.RobotError, mpao.WorldError, mpao.ModelError, mpao.QueryError):
        assert cls.__module__ == "mpao"
        back = pickle.loads(pickle.dumps(cls("what went wrong")))
        assert type(back) is cls and back.args == ("what went wrong",)


def _unknown_object(_):
    mpao.World.generate("small", 0).object("s999_o999")


def test_an_error_raised_in_a_worker_process_comes_back_as_itself():
    with multiprocessing.get_context("spawn").Pool(1) as pool:
        with pytest.raises(mpao.WorldError, match="s999_o999"):
            pool.map(_unknown_object, [0])


def test_objects_are_built_once_and_looked_up_by_id():
    world = mpao.World.generate("small", 0)
    first = world.objects
    assert world.objects is first, "objects is rebuilt on every access"
    start = time.perf_counter()
    for k in range(len(first)):
        assert world.objects[k]["id"] == first[k]["id"]
    # Indexing in a loop stays linear: each access is a lookup, not a rebuild.
    assert time.perf_counter() - start < 0.5
    for o in first:
        assert world.object(o["id"]) is o
    with pytest.raises(mpao.WorldError, match='object_id "nope": no such object'):
        world.object("nope")


@pytest.mark.parametrize(
    "call",
    [
        lambda: mpao.World.generate("small", -1),
        lambda: mpao.World.generate("small", 0).render("s000_o000", seed=-3),
        lambda: mpao.Robot.panda().ik(mpao.Robot.panda().fk([0.0] * 7), rng_seed=-1),
    ],
)
def test_a_negative_seed_is_refused_naming_the_argument(call):
    with pytest.raises(ValueError, match=r"seed: -\d+ is not a seed \(expected an integer in 0…"):
        call()


ROBOTS = __import__("pathlib").Path(__file__).resolve().parents[2] / "robots"


def test_a_robot_directory_loads_as_the_cli_plans_with_it(cli):
    import json

    import numpy as np

    robot_dir = ROBOTS / "baxter" / "mpao"
    robot = mpao.Robot.load(robot_dir)
    q = [0.0] * robot.dof
    out = json.loads(cli(["robot", "fk", "--robot", str(robot_dir)], stdin=json.dumps({"q": q})))
    np.testing.assert_allclose(robot.fk(q)[:3, 3], out["translation"], atol=1e-12)
    # The URDF with the directory's root link gives the same frame; its own root, another.
    urdf = ROBOTS / "baxter" / "baxter.urdf"
    rooted = mpao.Robot.from_urdf(urdf, "right_gripper", root_link="right_arm_mount")
    np.testing.assert_allclose(rooted.fk(q), robot.fk(q), atol=1e-12)
    assert not np.allclose(mpao.Robot.from_urdf(urdf, "right_gripper").fk(q)[:3, 3], out["translation"])
    with pytest.raises(mpao.RobotError, match=r"a directory, not a URDF file.*Robot\.load"):
        mpao.Robot.from_urdf(robot_dir, "right_gripper")


def test_an_exception_in_the_progress_callback_stops_label_at_once_losing_nothing(small_world_dir, tmp_path):
    out = tmp_path / "labels"

    def stop(event):
        if event["event"] == "labelled":
            raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        mpao.label(small_world_dir, out, progress=stop)
    rest = mpao.label(small_world_dir, out)
    # Only the object labelled before the callback raised was done; the rerun does the others.
    assert rest["labelled"] == rest["in_shard"] - 1


def test_ctrl_c_during_label_stops_it_after_the_object_in_hand(small_world_dir, tmp_path, sigint_raises):
    import os
    import signal

    out = tmp_path / "labels"
    sent = []

    def interrupt_after_the_first_object(event):
        # Ctrl-C as the first object's labels are written: the job stops soon after, not at its end.
        if event["event"] == "labelled" and not sent:
            sent.append(event["object"])
            os.kill(os.getpid(), signal.SIGINT)

    with pytest.raises(KeyboardInterrupt):
        mpao.label(small_world_dir, out, progress=interrupt_after_the_first_object)
    rest = mpao.label(small_world_dir, out)
    assert 0 < rest["labelled"] < rest["in_shard"], rest


def test_batched_ik_answers_each_row_as_a_single_call_would():
    import numpy as np

    robot = mpao.Robot.panda()
    rng = np.random.default_rng(0)
    lo, hi = robot.lower_limits, robot.upper_limits
    q = lo + (hi - lo) * rng.uniform(0.1, 0.9, size=(64, 7))
    targets = robot.fk(q)
    seeds = np.clip(q + rng.normal(0, 0.05, size=q.shape), lo, hi)
    batch = robot.ik(targets, seed=seeds, rng_seed=3)
    assert batch["q"].shape == (64, 7) and batch["converged"].shape == (64,)
    assert batch["converged"].mean() > 0.9
    compared = 0
    for i in range(64):
        one = robot.ik(targets[i], seed=seeds[i], rng_seed=3)
        assert one["converged"] == batch["converged"][i]
        if one["converged"] and one["restarts"] == 0:
            # Without restarts no random number is drawn: the same solve, bit for bit.
            np.testing.assert_array_equal(one["q"], batch["q"][i])
            compared += 1
        if not one["converged"]:
            assert np.isnan(batch["q"][i]).all() and batch["failure"][i] is not None
    assert compared > 50
    again = robot.ik(targets, seed=seeds, rng_seed=3)
    np.testing.assert_array_equal(np.nan_to_num(again["q"]), np.nan_to_num(batch["q"]))
    cold = robot.ik(targets[:8], rng_seed=1)
    np.testing.assert_allclose(robot.fk(cold["q"][cold["converged"]])[:, :3, 3],
                               targets[:8][cold["converged"]][:, :3, 3], atol=1e-4)
    with pytest.raises(ValueError, match=r"seed.*\(64, 7\) as target"):
        robot.ik(targets, seed=seeds[:10])


def test_ik_calls_a_target_beyond_reach_unreachable_at_once():
    import numpy as np

    robot = mpao.Robot.panda()
    far = np.eye(4)
    far[:3, 3] = [3.0, 0.0, 0.5]
    sol = robot.ik(far)
    assert sol["failure"] == "unreachable" and sol["iterations"] == 0 and sol["q"] is None
    assert sol["position_error_m"] > 1.0
