"""Labelling and training from Python write what the CLI writes, byte for byte, and report their
progress to a callback."""

import filecmp
import pathlib
import json
import struct

import pytest

import mpao
import mpao.types


def tensors(path):
    """A safetensors file's tensor entries (name → dtype, shape, offsets) and its data bytes."""
    raw = path.read_bytes()
    n = struct.unpack("<Q", raw[:8])[0]
    header = json.loads(raw[8 : 8 + n])
    header.pop("__metadata__", None)
    return header, raw[8 + n :]


def test_label_and_train_equal_the_cli(small_world_dir, cli, tmp_path):
    events = []
    ours = tmp_path / "labels_py"
    done = mpao.label(small_world_dir, ours, progress=events.append)
    assert done == {"labelled": 44, "in_shard": 44}
    assert events[0] == {"event": "start", "todo": 44, "in_shard": 44}
    assert sum(e["event"] == "labelled" for e in events) == 44
    theirs = tmp_path / "labels_cli"
    cli(["label", "--world", str(small_world_dir), "--out", str(theirs)])
    objects = sorted(p.name for p in (ours / "objects").iterdir())
    assert objects == sorted(p.name for p in (theirs / "objects").iterdir()) and len(objects) == 44
    match, mismatch, errors = filecmp.cmpfiles(ours / "objects", theirs / "objects", objects, shallow=False)
    assert mismatch == [] and errors == [] and len(match) == 44
    # A rerun resumes: nothing left to label.
    assert mpao.label(small_world_dir, ours)["labelled"] == 0

    steps = []
    model_py = tmp_path / "model_py"
    metrics = mpao.train(ours, model_py, world_dir=small_world_dir, epochs=1, views=1, progress=steps.append)
    assert len(metrics) == 1 and metrics[0]["epoch"] == 1
    assert [e["event"] for e in steps][0] == "start" and steps[-1]["event"] == "epoch"
    assert any(e["event"] == "step" and e["loss"] > 0 for e in steps)
    model_cli = tmp_path / "model_cli"
    cli(["train", "--data", str(theirs), "--world", str(small_world_dir), "--out", str(model_cli), "--epochs", "1", "--views", "1"])
    for name in ["prior.json", "task_prior.json", "theta.json"]:
        assert filecmp.cmp(model_py / name, model_cli / name, shallow=False), name
    # The same tensors, bit for bit (burn writes the header's metadata keys in no fixed order).
    assert tensors(model_py / "model.safetensors") == tensors(model_cli / "model.safetensors")
    # The model trained from Python plans.
    world = mpao.World.load(small_world_dir)
    result = mpao.Model.load(model_py).plan(world, world.objects[0]["id"])
    assert result["tries"] >= 1


def test_label_with_base_motion_writes_what_the_cli_writes(small_world_dir, cli, tmp_path):
    ours = tmp_path / "moving_py"
    done = mpao.label(small_world_dir, ours, shard="0/11", base_motion="holonomic")
    assert done == {"labelled": 4, "in_shard": 4}
    assert json.loads((ours / "manifest.json").read_text())["base_motion"] == "holonomic"
    theirs = tmp_path / "moving_cli"
    cli(["label", "--world", str(small_world_dir), "--out", str(theirs), "--shard", "0/11", "--base-motion", "holonomic"])
    objects = sorted(p.name for p in (ours / "objects").iterdir())
    match, mismatch, errors = filecmp.cmpfiles(ours / "objects", theirs / "objects", objects, shallow=False)
    assert mismatch == [] and errors == [] and len(match) == 4


def test_an_unknown_base_motion_is_refused_by_name(small_world_dir, tmp_path):
    with pytest.raises(ValueError, match="base_motion.*sideways"):
        mpao.label(small_world_dir, tmp_path / "never", base_motion="sideways")
    assert not (tmp_path / "never").exists()


def test_another_robot_labels_trains_and_plans_and_is_never_mixed(small_world_dir, cli, tmp_path):
    robot = pathlib.Path(__file__).resolve().parents[2] / "robots" / "baxter" / "mpao"
    ours = tmp_path / "baxter_py"
    assert mpao.label(small_world_dir, ours, robot=robot)["labelled"] == 44
    assert (small_world_dir / "theta-baxter.json").exists()
    theirs = tmp_path / "baxter_cli"
    cli(["label", "--world", str(small_world_dir), "--out", str(theirs), "--robot", str(robot), "--shard", "0/11"])
    objects = sorted(p.name for p in (theirs / "objects").iterdir())
    match, mismatch, errors = filecmp.cmpfiles(ours / "objects", theirs / "objects", objects, shallow=False)
    assert mismatch == [] and errors == [] and len(match) == 4
    model = tmp_path / "baxter_model"
    mpao.train(ours, model, world_dir=small_world_dir, epochs=1, views=1)
    world = mpao.World.load(small_world_dir)
    result = mpao.Model.load(model, robot=robot).plan(world, "s003_o007")
    assert result["found"] and result["full_check_feasible"]
    assert result["trajectory"].shape[1] == 7
    with pytest.raises(mpao.ModelError, match="robot baxter.*built-in Panda"):
        mpao.Model.load(model)
    with pytest.raises(mpao.ModelError, match="built-in Panda.*robot baxter"):
        mpao.Model.load(None, robot=robot)


def without_times(report):
    """An evaluation's per-query outcomes and verdicts, without wall times."""
    queries = [{k: v for k, v in r.items() if k not in ("seconds", "rank_seconds")} for r in report["results"]]
    return queries, report["full_search"]


def test_eval_equals_the_cli_and_reports_progress(small_world_dir, cli, tmp_path):
    events = []
    methods = ["mpao", "no-nn", "random"]
    ours = mpao.eval(small_world_dir, tmp_path / "eval_py", methods=methods, max_tries=20, progress=events.append)
    cli(["eval", "--world", str(small_world_dir), "--methods", ",".join(methods), "--max-tries", "20", "--out", str(tmp_path / "eval_cli")])
    theirs = json.loads((tmp_path / "eval_cli" / "eval.json").read_text())
    assert without_times(ours) == without_times(theirs)
    assert json.loads((tmp_path / "eval_py" / "eval.json").read_text())["command"] == ours["command"]
    objects = len(ours["full_search"])
    assert objects > 0 and len(ours["results"]) == 3 * objects
    assert [e for e in events if e["event"] == "start"] == [{"event": "start", "objects": objects}]
    assert sum(e["event"] == "evaluated" for e in events) == objects
    assert "| type | method |" in ours["markdown"]
    for r in ours["results"]:
        assert r["max_translation_deviation_m"] == r["translation_deviation"]


def test_eval_stops_at_a_callback_exception_and_writes_nothing(small_world_dir, tmp_path):
    def stop(event):
        if event["event"] == "evaluated":
            raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        mpao.eval(small_world_dir, tmp_path / "eval", methods=["random"], max_tries=5, progress=stop)
    assert not (tmp_path / "eval" / "eval.json").exists()


def test_ctrl_c_during_eval_stops_it(small_world_dir, tmp_path, sigint_raises):
    import os
    import signal

    def interrupt(event):
        if event["event"] == "start":
            os.kill(os.getpid(), signal.SIGINT)

    with pytest.raises(KeyboardInterrupt):
        mpao.eval(small_world_dir, tmp_path / "eval", methods=["random"], max_tries=5, progress=interrupt)
    assert not (tmp_path / "eval" / "eval.json").exists()


@pytest.mark.parametrize(
    "kwargs, words",
    [
        ({"methods": ["mpao", "best"]}, r"methods: \"best\" is not a method"),
        ({"max_tries": 0}, r"max_tries: 0 is not in 1…7040"),
        ({"split": "dev"}, r"split: \"dev\""),
        ({"per_type": -1}, r"per_type: -1"),
        ({"methods": ["il"]}, r"need --imitation"),
    ],
)
def test_eval_refuses_bad_arguments_by_name(small_world_dir, tmp_path, kwargs, words):
    with pytest.raises(ValueError, match=words):
        mpao.eval(small_world_dir, tmp_path / "eval", **kwargs)


def without_timings(value, out_dir):
    """`mpao demo --json`'s fields without its wall times, its output directory as `OUT`."""
    if isinstance(value, dict):
        return {k: without_timings(v, out_dir) for k, v in value.items() if "seconds" not in k and "micros" not in k}
    if isinstance(value, list):
        return [without_timings(v, out_dir) for v in value]
    if isinstance(value, str):
        return value.replace(str(out_dir), "OUT")
    return value


def test_demo_equals_the_cli_and_reports_progress(cli, tmp_path):
    events = []
    ours = mpao.demo(tmp_path / "py", quick=True, random_theta0=20, epochs=1, train_views=1, progress=events.append)
    theirs = json.loads(cli(["demo", "--quick", "--json", "--random-theta0", "20", "--epochs", "1", "--train-views", "1", "--out", str(tmp_path / "cli")]))
    assert set(ours) == set(mpao.types.DemoResult.__annotations__)
    assert ours["text"].startswith("mpao demo: SeqIK+θ0 on the built-in problems")
    assert "success within 1 / 10 / 100 tries" in ours["text"]
    del ours["text"]
    assert without_timings(ours, tmp_path / "py") == without_timings(theirs, tmp_path / "cli")
    assert ours["paper_scale"] is None and ours["mpao"]["labelled_objects"] == 44
    assert [e for e in events if e["event"] == "label_start"] == [{"event": "label_start", "todo": 44}]
    assert sum(e["event"] == "labelled" for e in events) == 44
    assert [e["epoch"] for e in events if e["event"] == "epoch"] == [1]
    for name in ["README.md", "table_ii.md", "eval/fig6.md"]:
        assert (tmp_path / "py" / "report" / name).is_file()


def test_demo_stops_at_a_callback_exception(tmp_path):
    def stop(event):
        if event["event"] == "labelled":
            raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        mpao.demo(tmp_path / "demo", quick=True, random_theta0=0, progress=stop)
    assert not (tmp_path / "demo" / "model").exists()


@pytest.mark.parametrize(
    "kwargs, words",
    [({"epochs": 0}, r"epochs: 0 is not in 1…10000"), ({"train_views": 65}, r"train_views: 65 is not in 1…64"), ({"seed": -1}, r"seed: -1")],
)
def test_demo_refuses_bad_arguments_by_name(tmp_path, kwargs, words):
    with pytest.raises(ValueError, match=words):
        mpao.demo(tmp_path / "demo", **kwargs)
