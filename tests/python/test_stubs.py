"""Every module of the package is typed for a user's type checker (py.typed): the compiled
extension has a stub of its own, `_osid.pyi`, that declares every name it defines (its
submodules `hqp` and `tasks` by `hqp.pyi` and `tasks.pyi`, which it imports); `__init__.pyi`
re-exports its public names; and every pure-Python module either has a stub or annotates each
public function's parameters and return."""
import ast
import importlib
import inspect
import pkgutil
from pathlib import Path

import osid
import osid._osid as compiled

PKG = Path(osid.__file__).parent
# Compiled helpers that only a Python module of ours calls (re-exported by none of the package's
# public names; declared in `_osid.pyi` all the same).
HELPERS = {"recover_log", "render_figures", "figure_names"}


def _declared(stub: Path) -> set:
    names = set()
    for node in ast.walk(ast.parse(stub.read_text())):
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names.add(node.target.id)
        elif isinstance(node, ast.Assign):
            names |= {t.id for t in node.targets if isinstance(t, ast.Name)}
        elif isinstance(node, ast.ImportFrom):
            names |= {a.asname or a.name for a in node.names}
    return names


def test_py_typed_marker():
    assert (PKG / "py.typed").exists()


def _names(module) -> list:
    """The names a module defines, its single-underscore ones included (our modules import them)."""
    return [n for n in dir(module) if not n.startswith("__")]


def test_the_compiled_module_has_its_own_stub():
    stub = _declared(PKG / "_osid.pyi")
    missing = [n for n in _names(compiled) if n not in stub]
    assert not missing, f"osid._osid names missing from _osid.pyi: {missing}"
    for sub in ("hqp", "tasks"):
        declared = _declared(PKG / f"{sub}.pyi")
        missing = [n for n in _names(getattr(compiled, sub)) if n not in declared]
        assert not missing, f"osid._osid.{sub} names missing from {sub}.pyi: {missing}"


def test_the_stub_declares_nothing_the_module_lacks():
    tree = ast.parse((PKG / "_osid.pyi").read_text())
    top = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    top |= {a.asname or a.name for n in tree.body if isinstance(n, ast.ImportFrom) and n.level == 1 and n.module is None for a in n.names}
    extra = top - set(dir(compiled))
    assert not extra, f"declared in _osid.pyi but not in the compiled module: {sorted(extra)}"


def test_compiled_names_are_declared():
    top = _declared(PKG / "__init__.pyi")
    for name in (n for n in dir(compiled) if not n.startswith("_")):
        if name in HELPERS:
            continue
        assert name in top, f"osid._osid.{name} is not declared in __init__.pyi"


def _modules():
    for info in pkgutil.walk_packages([str(PKG)], prefix="osid."):
        if info.name.split(".")[-1].startswith("_") and info.name != "osid.__main__":
            continue
        yield info.name


def test_every_module_is_typed():
    untyped = []
    for name in _modules():
        rel = Path(*name.split(".")[1:])
        stub = next((p for p in (PKG / rel.with_suffix(".pyi"), PKG / rel / "__init__.pyi") if p.exists()), None)
        try:
            mod = importlib.import_module(name)
        except ImportError:  # an optional extra that is not installed
            continue
        if stub is not None:
            declared = _declared(stub)
            public = [n for n, f in inspect.getmembers(mod, inspect.isfunction) if not n.startswith("_") and f.__module__ == name]
            untyped += [f"{name}.{n} (missing from {stub.name})" for n in public if n not in declared]
            continue
        for fname, fn in inspect.getmembers(mod, inspect.isfunction):
            if fname.startswith("_") or fn.__module__ != name:
                continue
            sig = inspect.signature(fn)
            params = [p for p in sig.parameters.values() if p.name not in ("self", "cls") and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]
            if sig.return_annotation is inspect.Signature.empty or any(p.annotation is inspect.Parameter.empty for p in params):
                untyped.append(f"{name}.{fname}{sig}")
    assert not untyped, "unannotated public functions:\n" + "\n".join(untyped)
