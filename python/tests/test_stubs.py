"""The result types of `mpao.types` name exactly the keys the real results hold (stubtest, run by
python/test.sh, checks the stubs' names, parameters and defaults against the extension)."""

import numpy as np

import mpao
import mpao.types as types
from mpao._results import RENAMED


def keys(typed_dict):
    """Every key a TypedDict names, its bases' included."""
    return set(typed_dict.__required_keys__) | set(typed_dict.__optional_keys__)


def test_results_hold_the_keys_their_types_name():
    world = mpao.World.generate("small", 0)
    robot = mpao.Robot.panda()
    found = next(
        r for o in world.objects if o["type"] == "prismatic" for r in [mpao.search(world, o["id"])] if r["feasible"]
    )
    model = mpao.Model.load()
    view = world.render(found["object"])
    k = view["intrinsics"]
    camera = {
        "width": view["rgb"].shape[1],
        "height": view["rgb"].shape[0],
        "fx": k[0, 0],
        "fy": k[1, 1],
        "cx": k[0, 2],
        "cy": k[1, 2],
        "scene_from_camera": {
            "translation": list(view["scene_from_camera"][:3, 3]),
            "rotation": view["scene_from_camera"][:3, :3].tolist(),
        },
    }
    plan = model.plan(world, found["object"])
    results = {
        types.IkResult: robot.ik(robot.fk(np.zeros(7))),
        types.SeqikResult: mpao.seqik(robot, found["arm"], world.task_path(found["object"], base=found["base"])),
        types.CheckResult: mpao.check(world, found["object"], found["base"], found["arm"]),
        types.SearchResult: found,
        types.ObjectInfo: world.object(found["object"]),
        types.ViewImages: view,
        types.PlanResult: plan,
        types.QueryTimes: plan["seconds"],
        types.FramePlanResult: model.plan_frame(view["rgb"], view["depth"], camera, pixel=view["handle_pixel"]),
    }
    for typed_dict, result in results.items():
        assert set(result) - set(RENAMED) == keys(typed_dict), typed_dict.__name__
