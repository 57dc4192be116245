"""The whole workflow from Python: the `mpao` console script, saving worlds, pickling every object
(so `multiprocessing` can share them), stopping a training run and resuming it, and a query that
writes its pictures and 3D view."""

import filecmp
import json
import multiprocessing
import os
import pathlib
import pickle
import signal
import subprocess
import sys
import threading

import numpy as np
import pytest

import mpao

REPO = pathlib.Path(__file__).resolve().parents[2]


def test_the_console_script_is_the_cli(mpao_bin, tmp_path):
    script = pathlib.Path(sys.executable).parent / "mpao"
    assert script.exists(), "pip install puts no `mpao` on the venv's PATH"
    ours = subprocess.run([str(script), "--version"], capture_output=True, text=True, check=True).stdout
    theirs = subprocess.run([str(mpao_bin), "--version"], capture_output=True, text=True, check=True).stdout
    assert ours == theirs
    for runner, name in ((str(script), "script"), (f"{sys.executable} -m mpao", "module")):
        out = tmp_path / name
        args = [*runner.split(), "world", "generate", "--preset", "small", "--seed", "3", "--out", str(out)]
        subprocess.run(args, capture_output=True, check=True)
        subprocess.run(
            [str(mpao_bin), "world", "generate", "--preset", "small", "--seed", "3", "--out", str(tmp_path / "cli")],
            capture_output=True,
            check=True,
        )
        assert filecmp.cmp(out / "world.json", tmp_path / "cli" / "world.json", shallow=False)
    # A bad flag fails with the CLI's exit status and message.
    bad = subprocess.run([str(script), "world", "generate", "--preset", "huge", "--out", str(tmp_path / "never")], capture_output=True, text=True)
    assert bad.returncode == 2 and "huge" in bad.stderr


def test_a_saved_world_loads_as_itself_and_another_worlds_directory_is_refused(tmp_path):
    world = mpao.World.generate("small", 2)
    world.save(tmp_path / "w")
    back = mpao.World.load(tmp_path / "w")
    assert [o["id"] for o in back.objects] == [o["id"] for o in world.objects]
    for x, y in zip(back.objects, world.objects):
        np.testing.assert_allclose(x["waypoints"], y["waypoints"], atol=1e-9)
    world.save(tmp_path / "w")  # the same world again: written, not refused
    before = (tmp_path / "w" / "world.json").read_bytes()
    with pytest.raises(mpao.WorldError, match=r"already holds another world \(preset \"small\", seed 2\)"):
        mpao.World.generate("small", 5).save(tmp_path / "w")
    assert (tmp_path / "w" / "world.json").read_bytes() == before
    with pytest.raises(mpao.WorldError, match="no such directory"):
        mpao.World.load(tmp_path / "nowhere")


def test_robots_paths_and_worlds_pickle_to_equal_objects(small_world_dir, tmp_path):
    q = np.linspace(-0.5, 0.5, 7)
    for robot in (mpao.Robot.panda(), mpao.Robot.load(REPO / "robots" / "baxter" / "mpao")):
        back = pickle.loads(pickle.dumps(robot))
        assert (back.dof, back.tip_link, back.root_link, back.joint_names) == (
            robot.dof,
            robot.tip_link,
            robot.root_link,
            robot.joint_names,
        )
        np.testing.assert_array_equal(back.fk(q[: robot.dof]), robot.fk(q[: robot.dof]))
    start = mpao.Robot.panda().fk([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
    line = mpao.TaskPath.line(start, [-1.0, 0.0, 0.0], 0.3)
    arc = mpao.TaskPath.arc(start, start[:3, 3] + [0.0, -0.4, 0.0], [0, 0, 1], 1.2)
    for path in (line, arc):
        np.testing.assert_array_equal(pickle.loads(pickle.dumps(path)).waypoints(7), path.waypoints(7))
    generated = mpao.World.generate("small", 1)
    assert [o["id"] for o in pickle.loads(pickle.dumps(generated)).objects] == [o["id"] for o in generated.objects]
    # A world loaded from disk is found again there, and refused once its files changed.
    copy = tmp_path / "copy"
    mpao.World.load(small_world_dir).save(copy)
    blob = pickle.dumps(mpao.World.load(copy))
    assert [o["id"] for o in pickle.loads(blob).objects] == [o["id"] for o in mpao.World.load(copy).objects]
    mesh = sorted((copy / "scenes").iterdir())[0] / "static.obj"
    mesh.write_text(mesh.read_text() + "# edited after pickling\n")
    with pytest.raises(mpao.WorldError, match="changed since the world was pickled"):
        pickle.loads(blob)


@pytest.fixture(scope="module")
def labels(small_world_dir, tmp_path_factory):
    """Labels of the small world, once for this module."""
    out = tmp_path_factory.mktemp("labels") / "labels"
    mpao.label(small_world_dir, out)
    return out


@pytest.fixture(scope="module")
def trained(labels, small_world_dir, tmp_path_factory):
    """A model trained one epoch on those labels."""
    out = tmp_path_factory.mktemp("trained") / "model"
    mpao.train(labels, out, world_dir=small_world_dir, epochs=1, views=1)
    return out


def test_a_pickled_model_ranks_as_the_original_and_refuses_a_changed_directory(small_world_dir, trained, tmp_path):
    world = mpao.World.load(small_world_dir)
    view = world.render(world.objects[0]["id"])
    model = mpao.Model.load()
    back = pickle.loads(pickle.dumps(model))
    pixel = view["handle_pixel"]
    np.testing.assert_array_equal(back.rank(view["rgb"], pixel), model.rank(view["rgb"], pixel))
    # A model directory that changes after pickling is refused, not silently mixed.
    copy = tmp_path / "model"
    subprocess.run(["cp", "-r", str(trained), str(copy)], check=True)
    loaded = mpao.Model.load(copy)
    np.testing.assert_array_equal(pickle.loads(pickle.dumps(loaded)).rank(view["rgb"], pixel), loaded.rank(view["rgb"], pixel))
    blob = pickle.dumps(mpao.Model.load(copy))
    theta = json.loads((copy / "theta.json").read_text())
    (copy / "theta.json").write_text(json.dumps(theta, indent=1))
    with pytest.raises(mpao.ModelError, match="changed since the model was pickled"):
        pickle.loads(blob)


def _plan(job):
    model, world, object_id = job
    result = model.plan(world, object_id)
    return result["found"], result["tries"], result["candidate_index"], result["trajectory"].tobytes()


def test_a_process_pool_plans_what_this_process_plans(small_world_dir):
    world = mpao.World.load(small_world_dir)
    model = mpao.Model.load()
    ids = [o["id"] for o in world.objects[:4]]
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        theirs = pool.map(_plan, [(model, world, i) for i in ids])
    assert theirs == [_plan((model, world, i)) for i in ids]


def test_a_raising_callback_stops_training_at_once_and_the_same_call_resumes(labels, small_world_dir, tmp_path):
    out = tmp_path / "model"
    events = []

    def stop_in_epoch_two(event):
        events.append(event)
        if event["event"] == "epoch":
            stop_in_epoch_two.epochs += 1
        if event["event"] == "step" and stop_in_epoch_two.epochs == 1:
            raise RuntimeError("enough")

    stop_in_epoch_two.epochs = 0
    with pytest.raises(RuntimeError, match="enough"):
        mpao.train(labels, out, world_dir=small_world_dir, epochs=2, views=1, progress=stop_in_epoch_two)
    # The callback is not called again after it raised: the job stopped after the step in hand.
    assert events[-1]["event"] == "step" and sum(e["event"] == "epoch" for e in events) == 1
    first = next(e for e in events if e["event"] == "epoch")
    resumed = []
    metrics = mpao.train(labels, out, world_dir=small_world_dir, epochs=2, views=1, progress=resumed.append)
    assert [m["epoch"] for m in metrics] == [1, 2]
    assert metrics[0]["train_loss"] == first["train_loss"]
    # Only the second epoch was trained again.
    assert sum(e["event"] == "epoch" for e in resumed) == 1
    straight = mpao.train(labels, tmp_path / "straight", world_dir=small_world_dir, epochs=2, views=1)
    assert metrics == [dict(m, seconds=s["seconds"]) for m, s in zip(straight, metrics)]


def test_ctrl_c_stops_training_with_keyboard_interrupt(labels, small_world_dir, tmp_path, sigint_raises):
    out = tmp_path / "model"
    steps = []
    timer = threading.Timer(0.0, lambda: None)

    def interrupt_on_first_step(event):
        steps.append(event)
        if event["event"] == "step" and len(steps) == 2:
            nonlocal timer
            timer = threading.Timer(0.05, lambda: os.kill(os.getpid(), signal.SIGINT))
            timer.start()

    try:
        with pytest.raises(KeyboardInterrupt):
            mpao.train(labels, out, world_dir=small_world_dir, epochs=50, views=1, progress=interrupt_on_first_step)
    finally:
        timer.cancel()
    assert sum(e["event"] == "epoch" for e in steps) < 50


def test_a_plan_with_out_writes_its_pictures_and_3d_view(small_world_dir, tmp_path):
    world = mpao.World.load(small_world_dir)
    model = mpao.Model.load()
    result = None
    for o in world.objects:
        result = model.plan(world, o["id"], out=tmp_path / o["id"])
        if result["found"]:
            break
    assert result["found"], "the shipped model opens none of the small world's objects"
    written = {p.name for p in (tmp_path / o["id"]).iterdir()}
    for name in ("ranking_heatmap.png", "observation.png", "plan_states.png", "plan.glb", "plan.html"):
        assert name in written, (name, written)
    assert (tmp_path / o["id"] / "plan.glb").read_bytes()[:4] == b"glTF"


def test_the_workflow_example_runs_end_to_end(tmp_path):
    out = subprocess.run(
        [sys.executable, str(REPO / "python" / "examples" / "workflow.py"), str(tmp_path), "--quick"],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "world" / "world.json").exists()
    assert (tmp_path / "model" / "model.safetensors").exists()
    assert (tmp_path / "plan" / "plan.html").exists()
    assert "plan found" in out.stdout


def test_the_shipped_base_motion_model_loads_by_name_pickles_and_refuses_a_mismatch(small_world_dir, trained):
    world = mpao.World.load(small_world_dir)
    view = world.render(world.objects[0]["id"])
    fixed, moving = mpao.Model.load(), mpao.Model.load(base_motion="holonomic")
    pixel = view["handle_pixel"]
    # Two networks: trained on other labels, they score the same image differently.
    assert not np.array_equal(fixed.rank(view["rgb"], pixel), moving.rank(view["rgb"], pixel))
    back = pickle.loads(pickle.dumps(moving))
    np.testing.assert_array_equal(back.rank(view["rgb"], pixel), moving.rank(view["rgb"], pixel))
    # A fixed-base model asked to decode with the base moving is refused, naming both.
    with pytest.raises(mpao.ModelError, match="base motion fixed"):
        mpao.Model.load(trained, base_motion="holonomic")
    with pytest.raises(ValueError, match="base_motion"):
        mpao.Model.load(base_motion="wheels")
