"""The type stubs (`mpao/_mpao.pyi`) name what the extension holds, with the same parameters in
the same order, so an editor's completion and a type checker tell the truth."""

import ast
import inspect
import pathlib

import mpao._mpao as native

STUB_FILE = pathlib.Path(__file__).resolve().parents[1] / "mpao" / "_mpao.pyi"


def stub_tree():
    return ast.parse(STUB_FILE.read_text())


def parameters(node):
    a = node.args
    return [x.arg for x in a.posonlyargs + a.args + a.kwonlyargs if x.arg != "self"]


def is_property(node):
    return any(isinstance(d, ast.Name) and d.id == "property" for d in node.decorator_list)


def public(names):
    return {n for n in names if not n.startswith("_")}


def result_types(tree):
    """The stubs' TypedDicts: result shapes, which exist only for type checkers."""
    names = {"TypedDict"}
    for node in tree.body:
        if isinstance(node, ast.ClassDef) and any(isinstance(b, ast.Name) and b.id in names for b in node.bases):
            names.add(node.name)
    return names - {"TypedDict"}


def test_the_stubs_name_every_public_class_and_function():
    tree = stub_tree()
    results = result_types(tree)
    stubbed = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))} - results
    assert public(dir(native)) - {"ArrayLike", "F64"} == public(stubbed)
    for cls in (n for n in tree.body if isinstance(n, ast.ClassDef) and n.name not in results):
        runtime = getattr(native, cls.name)
        if issubclass(runtime, BaseException):
            continue
        members = {f.name for f in cls.body if isinstance(f, ast.FunctionDef)}
        assert public(vars(runtime)) == public(members), cls.name


def test_each_stubbed_function_takes_the_runtime_parameters():
    mismatched = []
    tree = stub_tree()
    for node in (n for n in tree.body if getattr(n, "name", None) not in result_types(tree)):
        pairs = []
        if isinstance(node, ast.FunctionDef):
            pairs.append((node.name, node, getattr(native, node.name)))
        elif isinstance(node, ast.ClassDef):
            cls = getattr(native, node.name)
            for f in node.body:
                if isinstance(f, ast.FunctionDef) and not is_property(f):
                    pairs.append((f"{node.name}.{f.name}", f, getattr(cls, f.name)))
        for name, stub, runtime in pairs:
            ran = [p for p in inspect.signature(runtime).parameters if p not in ("self", "$self")]
            if ran != parameters(stub):
                mismatched.append(f"{name}: stub {parameters(stub)}, extension {ran}")
    assert mismatched == []


def result_fields(tree):
    """Each TypedDict's field names, its bases' included."""
    classes = {n.name: n for n in tree.body if isinstance(n, ast.ClassDef)}
    out = {}

    def fields(name):
        if name not in out:
            node = classes[name]
            own = {a.target.id for a in node.body if isinstance(a, ast.AnnAssign)}
            inherited = set().union(*(fields(b.id) for b in node.bases if isinstance(b, ast.Name) and b.id in classes))
            out[name] = own | inherited
        return out[name]

    for name in result_types(tree):
        fields(name)
    return out


def test_results_hold_the_fields_their_typed_dicts_name():
    import numpy as np

    import mpao
    from mpao._results import RENAMED

    fields = result_fields(stub_tree())
    world = mpao.World.generate("small", 0)
    robot = mpao.Robot.panda()
    found = next(r for o in world.objects if o["type"] == "prismatic" for r in [mpao.search(world, o["id"])] if r["feasible"])
    model = mpao.Model.load()
    view = world.render(found["object"])
    camera = {
        "width": 320, "height": 240,
        "fx": view["intrinsics"][0, 0], "fy": view["intrinsics"][1, 1],
        "cx": view["intrinsics"][0, 2], "cy": view["intrinsics"][1, 2],
        "scene_from_camera": {"translation": list(view["scene_from_camera"][:3, 3]),
                              "rotation": view["scene_from_camera"][:3, :3].tolist()},
    }
    results = {
        "IkResult": robot.ik(robot.fk(np.zeros(7))),
        "SeqikResult": mpao.seqik(robot, found["arm"], world.task_path(found["object"], base=found["base"])),
        "CheckResult": mpao.check(world, found["object"], found["base"], found["arm"]),
        "SearchResult": found,
        "ObjectInfo": world.object(found["object"]),
        "ViewImages": view,
        "PlanResult": model.plan(world, found["object"]),
        "FramePlanResult": model.plan_frame(view["rgb"], view["depth"], camera, pixel=view["handle_pixel"]),
        "QueryTimes": model.plan(world, found["object"])["seconds"],
    }
    for name, result in results.items():
        assert set(result) - set(RENAMED) == fields[name], name
