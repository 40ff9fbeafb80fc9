"""The type stubs (sharc/*.pyi) name what the module has, with the same parameters."""

import ast
import os
import re

import pytest

from conftest import sharc

STUB_DIR = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "sharc")


def stub(name):
    with open(os.path.join(STUB_DIR, name)) as f:
        return ast.parse(f.read())


def parameters(fn):
    """Parameter names of a stub function, without self."""
    a = fn.args
    names = [p.arg for p in a.posonlyargs + a.args + a.kwonlyargs]
    if a.kwarg:
        names.append("**" + a.kwarg.arg)
    return [n for n in names if n != "self"]


def runtime_parameters(obj):
    """Parameter names from a pybind11 signature line: 'name(self: T, a: int, *, b: float = 1) -> R'."""
    doc = (obj.__doc__ or "").strip().splitlines()
    line = next((l for l in doc if "(" in l), "")
    inside = line[line.index("(") + 1: line.rindex(")")] if "(" in line else ""
    names = []
    for part in re.split(r",\s*(?![^\[]*\])", inside):
        part = part.strip()
        if not part or part == "*":
            continue
        name = part.split(":")[0].strip()
        names.append(name)
    return [n for n in names if n != "self"]


def check_function(fn, obj, where):
    assert obj is not None, f"{where} is in the stub but not in the module"
    if isinstance(obj, property):
        return
    expected = parameters(fn)
    got = runtime_parameters(obj)
    if got:  # pybind11 functions carry their signature in the docstring
        assert got == expected, f"{where}: module {got}, stub {expected}"


def test_package_stub_matches_module():
    tree = stub("__init__.pyi")
    names = set()
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            names.add(node.name)
            obj = getattr(sharc, node.name, None)
            if node.name != "data_path":  # pure Python
                check_function(node, obj, node.name)
        elif isinstance(node, ast.ClassDef):
            names.add(node.name)
            cls = getattr(sharc, node.name, None)
            assert cls is not None, node.name
            for item in node.body:
                if isinstance(item, ast.FunctionDef) and not item.name.startswith("__"):
                    check_function(item, getattr(cls, item.name, None), f"{node.name}.{item.name}")
                if isinstance(item, ast.Assign) and isinstance(cls, type) and issubclass(cls, int):
                    for target in item.targets:  # enum members and their values
                        assert getattr(cls, target.id).value == item.value.value, f"{node.name}.{target.id}"
            if isinstance(cls, type) and issubclass(cls, int):
                members = {t.id for item in node.body if isinstance(item, ast.Assign) for t in item.targets}
                assert members == set(cls.__members__), node.name
        elif isinstance(node, ast.AnnAssign):
            names.add(node.target.id)
    public = {n for n in sharc.__all__}
    assert public - {"learn", "sim"} <= names, f"not in the stub: {sorted(public - names - {'learn', 'sim'})}"


@pytest.mark.parametrize("module", ["learn", "sim"])
def test_submodule_stubs(module):
    tree = stub(module + ".pyi")
    mod = getattr(sharc, module)
    declared = set()
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            declared.add(node.name)
            check_function(node, getattr(mod, node.name, None), f"{module}.{node.name}")
    assert declared == set(mod.__all__)
