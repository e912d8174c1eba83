"""The stubs (granmod/__init__.pyi) against the module: the same public names, and for each
function the same parameters, in order, of the same kind, with the same defaults as the
signature pybind11 gives the compiled function; the typed user script runs.
"""
import ast
import math
import os
import runpy
from pathlib import Path

import pytest

import granmod
from granmod import _core

STUBS = Path(granmod.__file__).with_name("__init__.pyi")
USER_SCRIPT = Path(__file__).resolve().parents[1] / "typing" / "user_script.py"


def stub_definitions():
    tree = ast.parse(STUBS.read_text())
    functions = {node.name: node for node in tree.body if isinstance(node, ast.FunctionDef)}
    classes = {node.name: node for node in tree.body if isinstance(node, ast.ClassDef)}
    return functions, classes


def parameters(function):
    """(name, keyword-only, default) of an ast function definition; self left out."""
    arguments = function.args
    positional = arguments.posonlyargs + arguments.args
    defaults = [None] * (len(positional) - len(arguments.defaults)) + arguments.defaults
    listed = [(a.arg, False, d) for a, d in zip(positional, defaults)]
    listed += [(a.arg, True, d) for a, d in zip(arguments.kwonlyargs, arguments.kw_defaults)]
    return [(name, kw, None if d is None else ast.literal_eval(d)) for name, kw, d in listed if name != "self"]


def runtime_parameters(builtin):
    """The parameters of pybind11's signature line, the first of the docstring."""
    line = builtin.__doc__.splitlines()[0]
    head = line.split(" -> ")[0]
    return parameters(ast.parse("def " + head + ": ...").body[0])


def same_default(a, b):
    if isinstance(a, float) or isinstance(b, float):
        return a is not None and b is not None and math.isclose(a, b, rel_tol=1e-15)
    return a == b


def test_the_stubs_name_what_the_module_exports():
    functions, classes = stub_definitions()
    public = {name for name in granmod.__all__ if name != "__version__"}
    assert public == set(functions) | set(classes)
    for name in functions:
        assert callable(getattr(granmod, name)), name


@pytest.mark.parametrize("name", sorted(stub_definitions()[0]))
def test_each_function_s_parameters_are_the_module_s(name):
    stub = parameters(stub_definitions()[0][name])
    runtime = runtime_parameters(getattr(_core, name))
    if name in ("pack", "predict"):  # the module's own keyword, beside the compiled ones
        runtime.append(("scene", True, None))
    assert [(n, kw) for n, kw, _ in stub] == [(n, kw) for n, kw, _ in runtime]
    for (n, _, a), (_, _, b) in zip(stub, runtime):
        assert same_default(a, b), f"{name}({n}=...): stub {a!r}, module {b!r}"


def test_the_packing_s_constructor_and_members_are_the_module_s():
    packing = stub_definitions()[1]["Packing"]
    init = next(node for node in packing.body if isinstance(node, ast.FunctionDef) and node.name == "__init__")
    stub, runtime = parameters(init), runtime_parameters(_core.Packing.__init__)
    assert [(n, kw) for n, kw, _ in stub] == [(n, kw) for n, kw, _ in runtime]
    for (n, _, a), (_, _, b) in zip(stub, runtime):
        assert same_default(a, b), n
    members = {node.name for node in packing.body if isinstance(node, ast.FunctionDef)}
    members |= {node.target.id for node in packing.body if isinstance(node, ast.AnnAssign)}
    runtime_members = {name for name in dir(_core.Packing) if not name.startswith("_")}
    assert members - {"__init__", "__len__"} == runtime_members


def test_the_typed_user_script_runs(tmp_path):
    result = runpy.run_path(str(USER_SCRIPT))["main"](tmp_path)
    assert result["spheres"] == 120 and result["bulk"] > 0 and math.isfinite(result["c11"])


def test_inspect_signature_gives_each_function_s_parameters():
    import inspect

    functions, _ = stub_definitions()
    for name, definition in functions.items():
        signature = inspect.signature(getattr(granmod, name))
        assert [(p.name, p.kind == p.KEYWORD_ONLY) for p in signature.parameters.values()] == \
            [(n, kw) for n, kw, _ in parameters(definition)], name
    assert "lattice" in inspect.signature(granmod.Packing).parameters
    assert inspect.signature(granmod.predict).parameters["phi"].default == 0.64
