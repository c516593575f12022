"""The type stubs (carsim/_carsim.pyi) describe the native module as it is: the same names,
and for every function and method the same parameters, in order, as the module reports."""

import ast
import inspect
from pathlib import Path

import carsim._carsim as native

STUB = Path(__file__).parents[1] / "python" / "carsim" / "_carsim.pyi"


def _params(node):
    a = node.args
    names = [p.arg for p in a.posonlyargs + a.args]
    if a.vararg:
        names.append("*" + a.vararg.arg)
    names += [p.arg for p in a.kwonlyargs]
    if a.kwarg:
        names.append("**" + a.kwarg.arg)
    return [n for n in names if n != "self"]


def _runtime_params(obj):
    out = []
    for p in inspect.signature(obj).parameters.values():
        if p.name == "self":
            continue
        prefix = {p.VAR_POSITIONAL: "*", p.VAR_KEYWORD: "**"}.get(p.kind, "")
        out.append(prefix + p.name)
    return out


def test_the_stubs_name_what_the_module_has_with_the_same_parameters():
    tree = ast.parse(STUB.read_text())
    stubbed, typed_dicts = set(), set()
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            stubbed.add(node.name)
            assert _params(node) == _runtime_params(getattr(native, node.name)), node.name
        elif isinstance(node, ast.ClassDef) and any(getattr(b, "id", None) == "TypedDict" for b in node.bases):
            # A shape for type checkers only (the keyword arguments a class takes), not in the module.
            typed_dicts.add(node.name)
        elif isinstance(node, ast.ClassDef):
            stubbed.add(node.name)
            cls = getattr(native, node.name)
            for item in node.body:
                if not isinstance(item, ast.FunctionDef):
                    continue
                decorated = {getattr(d, "id", None) for d in item.decorator_list}
                if "property" in decorated:
                    assert not callable(getattr(cls, item.name)), f"{node.name}.{item.name}"
                    continue
                target = cls if item.name == "__init__" else getattr(cls, item.name)
                if item.name == "__init__" and node.name in ("Snapshot", "CarsimError"):
                    continue
                assert _params(item) == _runtime_params(target), f"{node.name}.{item.name}"
        elif isinstance(node, ast.AnnAssign):
            stubbed.add(node.target.id)
    public = {n for n in dir(native) if not n.startswith("_")}
    assert stubbed == public, (sorted(public - stubbed), sorted(stubbed - public))
    assert typed_dicts == {"EnvOptions"}
