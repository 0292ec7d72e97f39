"""The shipped type stubs (_ccplan.pyi, py.typed) match the compiled module, name for name.
After changing the bindings (bindings/python/*_py.cpp), regenerate them (see the stub's header)."""

import ast
import inspect
import pathlib

import ccplan
from ccplan import _ccplan

PACKAGE = pathlib.Path(_ccplan.__file__).parent
STUB = PACKAGE / "_ccplan.pyi"


def stub_tree():
    assert STUB.exists(), f"{STUB} is not installed with the package"
    return ast.parse(STUB.read_text())


def stub_names(body):
    names = set()
    for node in body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names.add(node.target.id)
        elif isinstance(node, ast.Assign):
            names.update(t.id for t in node.targets if isinstance(t, ast.Name))
    return names


def public(names):
    return {n for n in names if not n.startswith("_")}


def test_py_typed_is_shipped():
    assert (PACKAGE / "py.typed").exists()


def test_stub_lists_every_module_name_and_no_other():
    tree = stub_tree()
    runtime = public(n for n in dir(_ccplan) if not inspect.ismodule(getattr(_ccplan, n)))
    assert runtime - stub_names(tree.body) == set(), "missing from the stub"
    assert public(stub_names(tree.body)) - runtime == set(), "in the stub but not in the module"


def test_stub_lists_every_class_member():
    classes = {n.name: n for n in stub_tree().body if isinstance(n, ast.ClassDef)}
    for name, node in classes.items():
        cls = getattr(_ccplan, name)
        runtime = public(vars(cls))
        stubbed = stub_names(node.body)
        assert runtime - stubbed == set(), f"{name}: missing from the stub"
        assert public(stubbed) - runtime == set(), f"{name}: in the stub but not in the module"


def test_package_reexports_the_module():
    for name in public(dir(_ccplan)):
        # Functions with a robot= parameter are wrapped (robot= also takes a path or a dict).
        exported = getattr(ccplan, name)
        assert getattr(exported, "__wrapped__", exported) is getattr(_ccplan, name)
    assert set(ccplan.__all__) >= {"plan", "pose_vector", "cable_changes", "solve_ik", "Scene", "make_checker", "__version__"}
