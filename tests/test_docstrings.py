"""Every public function, class and method of the documented Python API has a docstring
(the API reference, docs/api/, is generated from them)."""

import importlib
import inspect
import pathlib
import re

ROOT = pathlib.Path(__file__).resolve().parents[1]


def api_modules():
    names = []
    for page in sorted((ROOT / "docs" / "api").glob("*.md")):
        names += re.findall(r"^::: ([\w.]+)$", page.read_text(), re.M)
    return names


def undocumented(module):
    missing = []
    for name, obj in vars(module).items():
        if name.startswith("_") or getattr(obj, "__module__", None) != module.__name__:
            continue
        if inspect.isfunction(obj) or inspect.isclass(obj):
            if not inspect.getdoc(obj):
                missing.append(f"{module.__name__}.{name}")
        if inspect.isclass(obj):
            for mname, member in vars(obj).items():
                if mname.startswith("_") or not (inspect.isfunction(member) or isinstance(member, property)):
                    continue
                doc = inspect.getdoc(getattr(obj, mname)) if inspect.isfunction(member) else member.__doc__
                if not (doc or "").strip():
                    missing.append(f"{module.__name__}.{name}.{mname}")
    return missing


def test_the_api_reference_covers_its_modules():
    assert len(api_modules()) >= 12 and "gebt.analysis.results" in api_modules()


def test_every_public_function_of_the_api_has_a_docstring():
    missing = [m for name in api_modules() for m in undocumented(importlib.import_module(name))]
    assert not missing, f"{len(missing)} without a docstring: {missing}"
