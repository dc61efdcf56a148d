# SPDX-License-Identifier: GPL-3.0-or-later
"""The package as a whole: its version is the project's, every function and
class says what it does, and the type stubs describe the module as it is
(names, members, read-only or not, parameter names)."""

import ast
import inspect
import re

import numpy as np
import pytest

import catageo
from conftest import SOURCE

STUB = SOURCE / "python" / "catageo" / "_catageo.pyi"
EXCEPTIONS = {n for n in catageo.__all__ if inspect.isclass(getattr(catageo, n))
              and issubclass(getattr(catageo, n), BaseException)}


def is_enum(cls):
    return hasattr(cls, "__members__") and hasattr(cls, "name") and hasattr(cls, "value")


def own_members(cls):
    """Public members defined by the bindings (enum values included)."""
    names = {k for k in vars(cls) if not k.startswith("_")}
    if is_enum(cls):
        return names - {"name", "value"}
    return names | {k for k in ("__init__", "__add__", "__len__", "__copy__") if k in vars(cls)
                    and not type(vars(cls)[k]).__name__ == "wrapper_descriptor"}


def doc_text(obj):
    """The docstring less pybind11's signature lines."""
    doc = inspect.getdoc(obj) or ""
    lines = [ln for ln in doc.splitlines()
             if not re.match(r"^(\d+\. )?\w+\(.*\)( -> .*)?$", ln) and ln != "Overloaded function."]
    return "\n".join(lines).strip()


def test_the_version_is_the_projects():
    cmake = (SOURCE / "CMakeLists.txt").read_text()
    assert catageo.__version__ == re.search(r"project\(catageo VERSION (\S+)", cmake).group(1)


def test_every_function_class_and_member_has_a_docstring():
    missing = []
    for name in catageo.__all__:
        obj = getattr(catageo, name)
        if isinstance(obj, int):
            continue
        if not doc_text(obj):
            missing.append(name)
        if inspect.isclass(obj) and name not in EXCEPTIONS:
            for member in own_members(obj):
                value = vars(obj)[member]
                if isinstance(value, (obj, int, float)):  # an enum value, a constant
                    continue
                target = value.__func__ if isinstance(value, staticmethod) else value
                if not doc_text(target) and not (member == "__init__" and doc_text(obj)):
                    missing.append(f"{name}.{member}")
    assert missing == []


def stub_tree():
    return ast.parse(STUB.read_text())


def stub_parameters(node):
    a = node.args
    names = [x.arg for x in a.posonlyargs + a.args + a.kwonlyargs]
    return [n for n in names if n != "self"]


def runtime_signatures(obj):
    """Parameter names of each pybind11 signature in the docstring."""
    sigs = []
    for line in (obj.__doc__ or "").splitlines():
        m = re.match(r"^(?:\d+\. )?(\w+)\((.*)\)(?: -> .*)?$", line)
        if not m or m.group(2) == "*args, **kwargs":  # the header of overloads
            continue
        depth, part, parts = 0, "", []
        for ch in m.group(2):
            depth += ch in "([{<"
            depth -= ch in ")]}>"
            if ch == "," and depth == 0:
                parts.append(part)
                part = ""
            else:
                part += ch
        parts.append(part)
        names = [p.strip().split(":")[0].split("=")[0].strip() for p in parts if p.strip()]
        sigs.append([n for n in names if n not in ("self", "*args") and not n.startswith("**")])
    return sigs


def test_the_stubs_name_what_the_module_has():
    tree = stub_tree()
    stub = {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            stub.setdefault(node.name, node)
        elif isinstance(node, ast.AnnAssign):
            stub[node.target.id] = node
        elif isinstance(node, ast.Assign):
            stub[node.targets[0].id] = node
    public = {n for n in stub if not n.startswith("_")} | {"__version__"}
    assert public == set(catageo.__all__) | {"__version__"}
    for name, node in stub.items():
        if not isinstance(node, ast.ClassDef) or name in EXCEPTIONS - {"PlanningError"}:
            continue
        cls = getattr(catageo, name)
        members = {}
        for item in node.body:
            if isinstance(item, ast.FunctionDef):
                members[item.name] = item
            elif isinstance(item, ast.AnnAssign):
                members[item.target.id] = item
            elif isinstance(item, ast.Assign):
                members[item.targets[0].id] = item
        if name == "PlanningError":
            assert cls.Reason is catageo.PlanningErrorReason
            continue
        assert set(members) == own_members(cls), name
        for member, item in members.items():
            value = vars(cls)[member]
            if isinstance(item, ast.AnnAssign) and "ClassVar" not in ast.unparse(item.annotation):
                assert isinstance(value, property) and value.fset is not None, f"{name}.{member} is read-only"
            decorators = [ast.unparse(d) for d in getattr(item, "decorator_list", [])]
            if "property" in decorators:
                assert isinstance(value, property) and value.fset is None, f"{name}.{member} is writable"
            if "staticmethod" in decorators:
                assert isinstance(value, staticmethod), f"{name}.{member} is not static"


def test_the_stubs_name_every_parameter():
    checked = 0

    def compare(qualname, obj, nodes):
        nonlocal checked
        runtime = runtime_signatures(obj)
        stubbed = [stub_parameters(n) for n in nodes]
        if qualname.endswith("__init__") and runtime == [[]] and stubbed == [[]]:
            return
        assert sorted(map(tuple, stubbed)) == sorted(map(tuple, runtime)), qualname
        checked += 1

    def overloads(body):
        groups = {}
        for n in body:
            if isinstance(n, ast.FunctionDef):
                groups.setdefault(n.name, []).append(n)
        return groups

    tree = stub_tree()
    for name, nodes in overloads(tree.body).items():
        compare(name, getattr(catageo, name), nodes)
    for cls in (n for n in tree.body if isinstance(n, ast.ClassDef) and n.name not in EXCEPTIONS):
        for name, nodes in overloads(cls.body).items():
            if "property" in [ast.unparse(d) for d in nodes[0].decorator_list]:
                continue
            compare(f"{cls.name}.{name}", getattr(getattr(catageo, cls.name), name), nodes)
    assert checked > 90


def test_enum_values_take_their_strings():
    assert catageo.PathMetric.floor.name == "floor"
    o = catageo.PlanningOptions(metric="euclidean")
    assert o.metric == catageo.PathMetric.euclidean
    o.metric = catageo.PathMetric.sphere
    assert o.metric == catageo.PathMetric.sphere
    with pytest.raises(TypeError):
        o.metric = 3


def test_options_objects_hold_their_fields():
    o = catageo.PlanningOptions(saturation=0.5, snap=True)
    o.mesh.max_edge = 2.5
    o.backtrack.step = 0.1
    assert (o.saturation, o.snap, o.mesh.max_edge, o.backtrack.step) == (0.5, True, 2.5, 0.1)
    # The planner's mesh defaults, as in C++ (PlanningOptions::defaultMeshOptions).
    assert (o.mesh.simplify_tolerance, o.mesh.lattice_seeds) == (1.0, True)
    c = catageo.CdtOptions(size_metric=catageo.MetricField.euclidean(), max_vertices=10)
    assert c.size_metric is not None and c.max_vertices == 10 and c.max_edge == 8.0
    f = catageo.FreeSpaceOptions()
    f.colour.max_anisotropy = 2.0
    assert f.colour.max_anisotropy == 2.0 and f.colour.epsilon == 1e-8
    assert "PlanningOptions(metric=riemannian" in repr(o)


def test_arrays_out_share_memory_with_the_result():
    mesh = catageo.grid_mesh((30, 20))
    v = mesh.vertices
    assert v.shape == (600, 2) and not v.flags.writeable and np.shares_memory(v, mesh.vertices)
    with pytest.raises(ValueError):
        v[0, 0] = 1.0  # a view of an immutable mesh
    camera = catageo.Camera(image_size=(30, 20), xi=1.0, fx=20.0, fy=20.0, cx=14.5, cy=9.5)
    m = camera.domain_mask()
    assert m.flags.writeable and not m.flags.owndata  # the library's own buffer, handed over
