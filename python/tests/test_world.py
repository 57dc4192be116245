"""Worlds, the feasibility check, the search and MPAO's query against the CLI on the `small`
preset; the GIL released while the search runs."""

import json
import threading

import numpy as np
import pytest

import mpao


@pytest.fixture(scope="module")
def world(small_world_dir):
    return mpao.World.load(small_world_dir)


def test_generated_and_loaded_worlds_hold_the_same_objects(world):
    generated = mpao.World.generate("small", 0)
    a, b = world.objects, generated.objects
    assert [o["id"] for o in a] == [o["id"] for o in b]
    assert len(a) == 44
    for x, y in zip(a, b):
        assert x["type"] == y["type"] and x["category"] == y["category"]
        assert x["waypoints"].shape == (10, 4, 4)
        np.testing.assert_allclose(x["waypoints"], y["waypoints"], atol=1e-9)
    assert {o["type"] for o in a} == {"prismatic", "vertical_hinge", "down_hinge", "up_hinge", "sliding"}


def test_a_rendered_view_has_the_documented_arrays(world):
    drawer = next(o for o in world.objects if o["type"] == "prismatic")
    v = world.render(drawer["id"])
    h, w = v["depth"].shape
    assert v["rgb"].shape == (h, w, 3) and v["rgb"].dtype == np.uint8
    assert v["depth"].dtype == np.float32 and v["ids"].dtype == np.uint16
    assert v["intrinsics"].shape == (3, 3) and v["scene_from_camera"].shape == (4, 4)
    # The target marker is red at the handle pixel.
    u, vv = (int(round(c)) for c in v["handle_pixel"])
    assert tuple(v["rgb"][vv, u]) == (230, 20, 20)
    # A seen pixel's depth back-projects to a point in front of the camera.
    assert (v["depth"] > 0).mean() > 0.9


def first_solved(world, articulation):
    """Full search's plan for the first test object of this type that it solves."""
    for o in world.objects:
        if o["split"] == "test" and o["type"] == articulation:
            found = mpao.search(world, o["id"])
            if found["feasible"]:
                return found
    pytest.fail(f"full search solves no {articulation} test object")


def test_check_matches_the_cli(world, small_world_dir, cli):
    found = first_solved(world, "prismatic")
    base, arm = found["base"], found["arm"]
    # One base form everywhere: search's (x, y, height, yaw) goes straight into check, and back.
    ours = mpao.check(world, found["object"], base, arm)
    out = json.loads(
        cli([
            "check", "--world", str(small_world_dir), "--object", found["object"],
            "--base", ",".join(map(repr, base)), "--arm", ",".join(map(repr, arm)), "--json",
        ])
    )
    assert ours["feasible"] is out["feasible"] is True
    assert list(ours["base"]) == out["base"] == list(base)
    # The three-number base with yaw= is the same candidate.
    split = mpao.check(world, found["object"], base[:3], arm, yaw=base[3])
    np.testing.assert_array_equal(split["trajectory"], ours["trajectory"])
    with pytest.raises(ValueError, match="field `yaw`: the base gives the heading as its fourth number"):
        mpao.check(world, found["object"], base, arm, yaw=base[3])
    assert ours["densified_states"] == out["densified_states"]
    np.testing.assert_allclose(ours["trajectory"], out["trajectory"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(ours["trajectory"], found["trajectory"], rtol=0, atol=1e-12)


def test_a_plan_with_the_shipped_model_matches_the_cli(world, small_world_dir, cli):
    model = mpao.Model.load()
    test_ids = [o["id"] for o in world.objects if o["split"] == "test"]
    compared = 0
    for object_id in test_ids[:4]:
        ours = model.plan(world, object_id)
        out = json.loads(cli(["plan", "--world", str(small_world_dir), "--object", object_id, "--json"]))
        for key in ["found", "tries", "examined", "candidate_index", "full_check_feasible", "substeps"]:
            assert ours[key] == out[key], key
        np.testing.assert_allclose(ours["trajectory"].reshape(-1), np.ravel(out["trajectory"]), rtol=0, atol=1e-12)
        assert ours["scores"].shape == (40, 11, 16)
        assert ours["max_translation_deviation_m"] == out["max_translation_deviation_m"]
        # The old, unitless name still answers for one release, with a warning naming the new one.
        with pytest.warns(DeprecationWarning, match="max_translation_deviation_m"):
            assert ours["max_translation_deviation"] == ours["max_translation_deviation_m"]
        with pytest.warns(DeprecationWarning, match="max_rotation_deviation_rad"):
            assert ours.get("max_rotation_deviation") == ours["max_rotation_deviation_rad"]
        compared += ours["found"]
    assert compared >= 1, "at least one of the test objects gets a plan"


def test_a_plan_from_a_camera_frame_equals_the_rendered_views(world):
    model = mpao.Model.load()
    object_id = next(o["id"] for o in world.objects if o["split"] == "test")
    rendered = model.plan(world, object_id)
    view = world.render(object_id)
    # The frame as a camera gives it: no ids (the target's pixels come from its annotation), no
    # marker (drawn at the handle's projection).
    frame = model.plan(
        world, object_id, rgb=view["rgb"], depth=view["depth"],
        camera={"intrinsics": view["intrinsics"], "scene_from_camera": view["scene_from_camera"]},
    )
    assert frame["target_from_annotation"] is True
    # The same image with the marker at the same pixel: the same ranking.
    np.testing.assert_array_equal(frame["scores"], rendered["scores"])
    np.testing.assert_array_equal(frame["view_images"]["rgb"], view["rgb"])


def test_rank_scores_the_7040_candidates(world):
    model = mpao.Model.load()
    object_id = world.objects[0]["id"]
    v = world.render(object_id)
    scores = model.rank(v["rgb"], v["handle_pixel"])
    assert scores.shape == (40, 11, 16) and np.isfinite(scores).all()
    np.testing.assert_array_equal(scores, model.rank(v["rgb"], v["handle_pixel"]))


def test_search_releases_the_gil(world):
    object_id = next(o["id"] for o in world.objects if o["type"] == "vertical_hinge")
    done = threading.Event()
    result = {}

    def run():
        result.update(mpao.search(world, object_id))
        done.set()

    ticks = 0
    t = threading.Thread(target=run)
    t.start()
    while not done.is_set():
        ticks += 1
    t.join()
    # With the GIL held for the whole search, this thread could not have counted while it ran.
    assert result["seconds"] > 0.01
    assert ticks > 1000, ticks


def test_an_objects_task_path_in_a_plans_base_frame_replays_the_plan(world):
    robot = mpao.Robot.panda()
    found = first_solved(world, "vertical_hinge")
    # In the scene frame the path's waypoints are the object's own.
    scene_path = world.task_path(found["object"])
    np.testing.assert_allclose(scene_path.waypoints(10), world.object(found["object"])["waypoints"], atol=1e-12)
    # In the base frame of search's plan, SeqIK from its θ0 decodes the very same trajectory.
    path = world.task_path(found["object"], base=found["base"])
    plan = mpao.seqik(robot, found["arm"], path)
    np.testing.assert_allclose(plan["trajectory"], found["trajectory"], rtol=0, atol=1e-12)
    # and its first state holds the hand at the path's first waypoint, in that frame.
    np.testing.assert_allclose(robot.fk(plan["trajectory"][0])[:3, 3], path.waypoints(10)[0][:3, 3], atol=0.01)
    with pytest.raises(ValueError, match=r"base: expected shape \(4,\)"):
        world.task_path(found["object"], base=found["base"][:3])
