"""Bad arrays, ids and files are refused with a message naming the argument and what is accepted."""

import numpy as np
import pytest

import mpao


@pytest.fixture(scope="module")
def robot():
    return mpao.Robot.panda()


@pytest.mark.parametrize(
    "q, words",
    [
        (np.zeros(6), ["q", "(7,)", "[6]"]),
        (np.zeros((3, 6)), ["q", "(m, 7)"]),
        ([0, 0, 0, np.nan, 0, 0, 0], ["q", "element 3", "finite"]),
        ([0, 0, 0, np.inf, 0, 0, 0], ["q", "finite"]),
        (np.zeros(7, dtype=complex), ["q", "real numbers", "complex"]),
        (["a"] * 7, ["q", "real numbers"]),
    ],
)
def test_fk_refuses_bad_configurations(robot, q, words):
    with pytest.raises(ValueError) as e:
        robot.fk(q)
    for w in words:
        assert w in str(e.value), str(e.value)


def test_integer_and_list_inputs_are_converted(robot):
    np.testing.assert_array_equal(robot.fk([0] * 7), robot.fk(np.zeros(7)))
    np.testing.assert_array_equal(robot.fk(np.zeros(7, dtype=np.int32)), robot.fk(np.zeros(7)))


def test_ik_refuses_a_target_that_is_not_a_rigid_transform(robot):
    target = robot.fk(np.zeros(7))
    target[0, 0] = 2.0
    with pytest.raises(ValueError, match="target: not a rigid transform"):
        robot.ik(target)
    with pytest.raises(ValueError, match=r"target: expected shape \(4, 4\)"):
        robot.ik(np.eye(3))
    with pytest.raises(ValueError, match=r"seed: expected shape \(7,\)"):
        robot.ik(np.eye(4), seed=np.zeros(3))


def test_errors_are_mpao_exceptions_with_the_librarys_message(tmp_path):
    with pytest.raises(mpao.RobotError, match="no_such_link"):
        mpao.Robot.panda("no_such_link")
    with pytest.raises(mpao.RobotError, match="nothing.urdf"):
        mpao.Robot.from_urdf(tmp_path / "nothing.urdf", "tip")
    with pytest.raises(mpao.WorldError, match="world.json"):
        mpao.World.load(tmp_path)
    with pytest.raises(mpao.ModelError, match="model.json"):
        mpao.Model.load(tmp_path)
    assert issubclass(mpao.WorldError, mpao.Error) and issubclass(mpao.Error, Exception)


def test_world_calls_name_a_bad_object_id():
    world = mpao.World.generate("small", 0)
    with pytest.raises(mpao.WorldError, match='object_id "../etc": no such object'):
        world.render("../etc")
    with pytest.raises(mpao.WorldError, match="no such object"):
        mpao.search(world, "nope")
    with pytest.raises(ValueError, match="preset"):
        mpao.World.generate("huge", 0)


@pytest.fixture(scope="module")
def rendered():
    """The small world, the shipped model, its first object, a view of it and that view's camera."""
    world = mpao.World.generate("small", 0)
    object_id = world.objects[0]["id"]
    v = world.render(object_id)
    camera = {"intrinsics": v["intrinsics"], "scene_from_camera": v["scene_from_camera"]}
    return world, mpao.Model.load(), object_id, v, camera


def test_a_camera_frame_needs_consistent_arrays(rendered):
    world, model, object_id, v, camera = rendered
    with pytest.raises(ValueError, match="give all three or none"):
        model.plan(world, object_id, rgb=v["rgb"])
    with pytest.raises(ValueError, match=r"depth: expected shape"):
        model.plan(world, object_id, rgb=v["rgb"], depth=v["depth"][:10], camera=camera)
    with pytest.raises(ValueError, match="rgb: expected a uint8 array"):
        model.plan(world, object_id, rgb=v["rgb"].astype(float), depth=v["depth"], camera=camera)
    bad = dict(camera, intrinsics=np.diag([1e6, 1e6, 1.0]))
    with pytest.raises(ValueError, match="fx"):
        model.plan(world, object_id, rgb=v["rgb"], depth=v["depth"], camera=bad)


def test_a_view_that_sees_nothing_is_refused_with_the_reason(rendered):
    world, model, object_id, v, camera = rendered
    black = np.zeros_like(v["rgb"])
    with pytest.raises(mpao.QueryError, match="no valid value in any of its 76800 pixels"):
        model.plan(world, object_id, rgb=black, depth=np.zeros_like(v["depth"]), camera=camera)
    # Depth everywhere but around the target: its surroundings unseen.
    u, w = (int(round(c)) for c in v["handle_pixel"])
    holed = v["depth"].copy()
    holed[max(w - 12, 0) : w + 13, max(u - 12, 0) : u + 13] = 0.0
    with pytest.raises(mpao.QueryError, match="within 10 px of the target pixel"):
        model.plan(world, object_id, rgb=v["rgb"], depth=holed, camera=camera)
