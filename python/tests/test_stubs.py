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


def test_the_stubs_name_every_public_class_and_function():
    tree = stub_tree()
    stubbed = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    assert public(dir(native)) - {"ArrayLike", "F64"} == public(stubbed)
    for cls in (n for n in tree.body if isinstance(n, ast.ClassDef)):
        runtime = getattr(native, cls.name)
        if issubclass(runtime, BaseException):
            continue
        members = {f.name for f in cls.body if isinstance(f, ast.FunctionDef)}
        assert public(vars(runtime)) == public(members), cls.name


def test_each_stubbed_function_takes_the_runtime_parameters():
    mismatched = []
    for node in stub_tree().body:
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
