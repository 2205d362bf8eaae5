"""Architecture rules, checked on the source (AST), not by convention.

1. Independence and direction: no module of ``waveoptics``, ``atmosphere`` or
   ``kinematics`` imports another of the three, nor ``lightsail`` or ``validation``.
   Imports run one way, physics -> ``lightsail`` (the composition and the application)
   -> ``validation`` (quality assurance): ``lightsail`` never imports ``validation``
   except where :data:`_LIGHTSAIL_MAY_IMPORT_VALIDATION` says so (inside a function,
   with the reason), and ``validation`` never imports ``lightsail.cli`` nor the command
   modules except where :data:`_VALIDATION_MAY_IMPORT_COMMANDS` says so. Plain and
   ``from`` imports, relative imports that climb out of their package, and
   ``importlib.import_module`` / ``__import__`` calls with a literal name all count.
2. matplotlib: inside the three physics packages, matplotlib may be imported at
   module level only by modules whose file name contains ``plot`` or ``report``;
   any other module may import it only inside a function body (so the numerical
   core never needs it, and importing it costs nothing). ``validation/`` may import
   it anywhere. Checked also by behaviour: importing the three packages does not load
   matplotlib (so plot modules must not be imported by a package ``__init__``).
3. ``waveoptics/_fft.py`` (when present) holds no module-level mutable
   configuration: no ``global`` statements, no reads of ``os.environ`` at import,
   no module-level calls other than creating context variables and locks, and no
   module-level mutable containers unless they are caches (name containing
   ``cache``, or listed in ``_ALLOWED_CACHES`` with the reason). Scoped backend
   selection is checked by behaviour: leaving ``use_backend`` restores the default.

References: /work/shared/reference/STYLE.md ("Composition lives in one place ... a
test walks the imports (AST) and enforces it"; "no module-level mutable
configuration"); prysm's test_no_direct_numpy_scipy.py is the model.
"""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PHYSICS = ("waveoptics", "atmosphere", "kinematics")
FORBIDDEN_FOR_PHYSICS = set(PHYSICS) | {"lightsail", "validation"}

# module (path) -> reason; lightsail modules that may import validation, only inside a function.
_LIGHTSAIL_MAY_IMPORT_VALIDATION = {
    "lightsail/commands/validate.py": "`lightsail validate` is the command that runs the validation cases and "
                                      "writes the report; it imports validation lazily inside run(), so the "
                                      "library and every other command never load the QA package",
}
# module (path) -> reason; validation modules that may import the command layer (never lightsail.cli).
_VALIDATION_MAY_IMPORT_COMMANDS = {
    "validation/__main__.py": "`python -m validation` is `lightsail validate`: it reuses that command module "
                              "and the shared parser/error handling of lightsail.commands so the two entry "
                              "points keep the same options, exit codes and messages",
}

# name -> reason; a mutable module-level container that is a cache, not configuration.
_ALLOWED_CACHES = {
    "_defaults": "lazily built default backend instance per backend name; the same "
                 "whatever the call order (a cache of objects, not a setting)",
    "_noted": "lightsail._chain: the signals the CLI's handler raised during the current "
              "cli.main call, cleared on its entry and exit (a record of an event, not a setting: "
              "Python can drop or replace a signal's exception)",
}
_MUTABLE_CALLS = {"dict", "list", "set", "defaultdict", "OrderedDict", "deque", "bytearray", "Counter"}
_ALLOWED_MODULE_CALLS = {"ContextVar", "Lock", "RLock", "TypeVar"}


def _modules(package: str) -> list:
    return sorted((ROOT / package).rglob("*.py"))


def _all_physics_modules() -> list:
    return [p for pkg in PHYSICS for p in _modules(pkg)]


def _ids(paths) -> list:
    return [str(p.relative_to(ROOT)) for p in paths]


def _imported_names(tree: ast.AST, path: Path) -> list:
    """(lineno, dotted name) of everything ``path`` imports, relative ones resolved."""
    package = path.relative_to(ROOT).parts[:-1]  # the package holding the module
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(node.lineno, a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            found.append((node.lineno, _resolve_from(node, package)))
        elif isinstance(node, ast.Call) and _is_dynamic_import(node):
            found.append((node.lineno, node.args[0].value))
    return found


def _resolve_from(node: ast.ImportFrom, package: tuple) -> str:
    if node.level == 0:
        return node.module or ""
    up = node.level - 1  # "from . import" stays in the module's own package
    if up >= len(package):
        return "<relative import above the top-level package>"
    return ".".join(package[: len(package) - up] + ((node.module,) if node.module else ()))


def _is_dynamic_import(node: ast.Call) -> bool:
    func = node.func
    name = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", "")
    return (name in ("import_module", "__import__") and node.args
            and isinstance(node.args[0], ast.Constant) and isinstance(node.args[0].value, str))


@pytest.mark.parametrize("path", _all_physics_modules(), ids=_ids(_all_physics_modules()))
def test_physics_packages_do_not_import_each_other(path):
    """A physics package imports none of the other two, nor validation."""
    own = path.relative_to(ROOT).parts[0]
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    bad = [f"line {line}: {name}" for line, name in _imported_names(tree, path)
           if name.startswith("<") or (name.split(".")[0] in FORBIDDEN_FOR_PHYSICS - {own})]
    assert not bad, f"{path.relative_to(ROOT)} imports across packages: {bad}"


def _lightsail_modules() -> list:
    return _modules("lightsail")


def _validation_modules() -> list:
    return _modules("validation")


def _rel(path: Path) -> str:
    return path.relative_to(ROOT).as_posix()


def _function_level_names(tree: ast.AST, path: Path) -> set:
    """Dotted names imported inside function bodies (not at module or class level)."""
    top = {id(n) for n in _module_level_imports(tree)}
    inner = ast.Module(body=[n for n in ast.walk(tree) if isinstance(n, (ast.Import, ast.ImportFrom))
                             and id(n) not in top], type_ignores=[])
    return {name for _, name in _imported_names(inner, path)}


@pytest.mark.parametrize("path", _lightsail_modules(), ids=_ids(_lightsail_modules()))
def test_lightsail_does_not_import_validation(path):
    """physics -> lightsail -> validation: the application never needs the QA package,
    except the allow-listed command, and that only inside a function."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    names = [(line, n) for line, n in _imported_names(tree, path) if n.split(".")[0] == "validation"
             or n.startswith("<")]
    if _rel(path) in _LIGHTSAIL_MAY_IMPORT_VALIDATION:
        lazy = _function_level_names(tree, path)
        names = [(line, n) for line, n in names if n not in lazy]
    assert not names, f"{_rel(path)} imports validation: {names}"


@pytest.mark.parametrize("path", _validation_modules(), ids=_ids(_validation_modules()))
def test_validation_uses_the_library_not_the_cli(path):
    """validation imports the lightsail library; never lightsail.cli, and the command
    modules only where allow-listed."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    names = [n for _, n in _imported_names(tree, path)]
    assert not [n for n in names if n == "lightsail.cli" or n.startswith("lightsail.cli.")], _rel(path)
    commands = [n for n in names if n == "lightsail.commands" or n.startswith("lightsail.commands.")]
    if _rel(path) not in _VALIDATION_MAY_IMPORT_COMMANDS:
        assert not commands, f"{_rel(path)} imports CLI command modules {commands}; use the library API"


def test_allow_lists_name_existing_modules():
    """An exception for a module that no longer exists is stale and must go."""
    for rel in [*_LIGHTSAIL_MAY_IMPORT_VALIDATION, *_VALIDATION_MAY_IMPORT_COMMANDS]:
        assert (ROOT / rel).is_file(), rel


def _module_level_imports(tree: ast.AST) -> list:
    """Import nodes not nested in a function body (module or class level)."""
    out, stack = [], [(tree, False)]
    while stack:
        node, in_function = stack.pop()
        if isinstance(node, (ast.Import, ast.ImportFrom)) and not in_function:
            out.append(node)
        inside = in_function or isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda))
        stack += [(child, inside) for child in ast.iter_child_nodes(node)]
    return out


def _imports_matplotlib(node) -> bool:
    if isinstance(node, ast.Import):
        return any(a.name.split(".")[0] == "matplotlib" for a in node.names)
    return node.level == 0 and (node.module or "").split(".")[0] == "matplotlib"


@pytest.mark.parametrize("path", _all_physics_modules(), ids=_ids(_all_physics_modules()))
def test_matplotlib_only_in_plot_modules_or_inside_functions(path):
    """Module-level matplotlib imports only in *plot*/*report* modules."""
    if "plot" in path.stem or "report" in path.stem:
        return
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    bad = [n.lineno for n in _module_level_imports(tree) if _imports_matplotlib(n)]
    assert not bad, (f"{path.relative_to(ROOT)} imports matplotlib at module level (lines {bad}); "
                     "import it inside the plotting function or move it to a *plot* module")


@pytest.mark.parametrize("packages", [PHYSICS, ("lightsail",)], ids=["physics", "lightsail"])
def test_importing_packages_does_not_load_matplotlib(packages):
    """The physics packages and the lightsail library import matplotlib only to plot."""
    code = ("import sys, " + ", ".join(packages) + "; "
            "print(sorted(m for m in sys.modules if m.split('.')[0] == 'matplotlib'))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]", f"importing {packages} loaded {out.stdout.strip()}"


def test_rules_catch_violations():
    """The walkers flag a cross-package import, a climbing relative import, a dynamic
    import and a module-level matplotlib import (so the tests above can fail)."""
    src = ("import numpy\nfrom atmosphere.screens import x\nfrom ... import y\n"
           "importlib.import_module('kinematics.rhs')\nimport matplotlib.pyplot as plt\n"
           "def f():\n    import matplotlib\n")
    tree = ast.parse(src)
    names = [n for _, n in _imported_names(tree, ROOT / "waveoptics" / "fake.py")]
    assert "atmosphere.screens" in names and "kinematics.rhs" in names
    assert any(n.startswith("<") for n in names)
    assert [n.lineno for n in _module_level_imports(tree) if _imports_matplotlib(n)] == [5]
    lazy = ast.parse("import lightsail\ndef run():\n    from validation.runner import run_cases\n")
    assert _function_level_names(lazy, ROOT / "lightsail" / "fake.py") == {"validation.runner"}
    assert _fft_violations(ast.parse("X = {}\n_plan_cache = {}\nimport os\nY = os.environ['A']\n"
                                     "def g():\n    global X\n")) == [
        "line 1: mutable module-level X", "line 4: module-level call/environment read",
        "line 6: global X"]


def _target_names(node) -> list:
    targets = node.targets if isinstance(node, ast.Assign) else [node.target]
    return [t.id for t in targets if isinstance(t, ast.Name)]


def _is_mutable(value) -> bool:
    if isinstance(value, (ast.List, ast.Dict, ast.Set, ast.ListComp, ast.DictComp, ast.SetComp)):
        return True
    if isinstance(value, ast.Call):
        f = value.func
        return (f.attr if isinstance(f, ast.Attribute) else getattr(f, "id", "")) in _MUTABLE_CALLS
    return False


def _bad_module_call(value) -> bool:
    calls = [n for n in ast.walk(value) if isinstance(n, ast.Call)]
    names = {(c.func.attr if isinstance(c.func, ast.Attribute) else getattr(c.func, "id", "")) for c in calls}
    environ = any(isinstance(n, ast.Attribute) and n.attr in ("environ", "getenv") for n in ast.walk(value))
    return environ or bool(names - _ALLOWED_MODULE_CALLS - _MUTABLE_CALLS)


def _fft_violations(tree: ast.Module) -> list:
    bad = []
    for node in tree.body:
        if isinstance(node, (ast.Assign, ast.AnnAssign, ast.AugAssign)) and node.value is not None:
            names = [n for n in _target_names(node) if not (n.startswith("__") and n.endswith("__"))]
            if _is_mutable(node.value):
                bad += [f"line {node.lineno}: mutable module-level {n}" for n in names
                        if "cache" not in n.lower() and n not in _ALLOWED_CACHES]
            elif _bad_module_call(node.value):
                bad.append(f"line {node.lineno}: module-level call/environment read")
        elif isinstance(node, ast.Expr) and isinstance(node.value, ast.Call):
            bad.append(f"line {node.lineno}: module-level call/environment read")
    bad += [f"line {n.lineno}: global {', '.join(n.names)}" for n in ast.walk(tree) if isinstance(n, ast.Global)]
    return bad


_FFT = ROOT / "waveoptics" / "_fft.py"


@pytest.mark.skipif(not _FFT.exists(), reason="waveoptics/_fft.py not written yet")
def test_fft_module_has_no_module_level_mutable_configuration():
    """Backend choice is scoped (context variable), never a module-level setting."""
    tree = ast.parse(_FFT.read_text(encoding="utf-8"))
    assert not _fft_violations(tree), _fft_violations(tree)


@pytest.mark.skipif(not _FFT.exists(), reason="waveoptics/_fft.py not written yet")
def test_fft_backend_selection_is_scoped():
    """Leaving ``use_backend`` restores the previous backend (scipy.fft.set_backend model)."""
    from waveoptics import _fft

    before = _fft.describe()
    with _fft.use_backend("scipy"):
        assert _fft.get_backend().name == "scipy"
    assert _fft.describe() == before


# ---------------------------------------------------------------- issue 11 item 8 rules
# 4. FFT libraries (pyfftw, scipy.fft) are imported, and numpy.fft transforms called, only
#    by the packages' FFT modules; path -> reason for each exception.
_FFT_TRANSFORMS = {"fft", "ifft", "fft2", "ifft2", "fftn", "ifftn", "rfft", "irfft", "rfft2", "irfft2",
                   "rfftn", "irfftn"}
_FFT_MAY_BE_USED = {
    "waveoptics/_fft.py": "the FFT owner of waveoptics (backends, plans, wisdom)",
    "atmosphere/_fft.py": "atmosphere's private FFT (the physics packages never import each other)",
    "atmosphere/screens.py": "the screen draw's in-place pyfftw inverse transform (the hot loop of issue 16); "
                             "to move into atmosphere/_fft.py with the speed work",
    "atmosphere/ao.py": "one zero-padded far-field transform of a pupil (numpy.fft.fft2 with s=)",
    "atmosphere/extrusion.py": "one real transform of the screen weights (the exact ribbon covariance)",
    "atmosphere/segment_draws.py": "the lattice-draw inverse transform",
    "lightsail/meta.py": "reads pyfftw's version for the provenance record (no transform)",
    "validation/benchmarks/_timing.py": "the bare pyfftw FFT pair: the floor every benchmark is a ratio of; "
                                        "scipy.fft's worker count for a peer timed on it",
    "validation/cases/propagation_trust.py": "an independent reference: the exact sum of a grating's "
                                             "diffraction orders by numpy.fft",
}
# 5. astropy only in the application and QA (units only at the edge).
_ASTROPY_PACKAGES = ("lightsail", "validation")
# 6. Function length: a body (docstring excluded) of at most 60 lines.
_MAX_BODY_LINES = 60


def _all_modules() -> list:
    return [p for pkg in (*PHYSICS, "lightsail", "validation") for p in _modules(pkg)]


def _fft_uses(tree: ast.AST) -> list:
    found = []
    for node in ast.walk(tree):
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module or ""]
            found += [f"line {node.lineno}: import {n}" for n in names
                      if n.split(".")[0] == "pyfftw" or n.startswith("scipy.fft")]
            if isinstance(node, ast.ImportFrom) and node.module == "scipy":
                found += [f"line {node.lineno}: from scipy import fft" for a in node.names if a.name == "fft"]
        elif (isinstance(node, ast.Attribute) and node.attr in _FFT_TRANSFORMS
              and isinstance(node.value, ast.Attribute) and node.value.attr == "fft"):
            found.append(f"line {node.lineno}: numpy.fft.{node.attr}")
    return found


@pytest.mark.parametrize("path", _all_modules(), ids=_ids(_all_modules()))
def test_fft_libraries_only_in_the_fft_modules(path):
    rel = str(path.relative_to(ROOT))
    if rel in _FFT_MAY_BE_USED:
        return
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    assert not _fft_uses(tree), f"{rel}: {_fft_uses(tree)} (use the package's _fft module)"


@pytest.mark.parametrize("path", _all_physics_modules(), ids=_ids(_all_physics_modules()))
def test_astropy_only_in_lightsail_and_validation(path):
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    bad = [f"line {line}: {name}" for line, name in _imported_names(tree, path) if name.split(".")[0] == "astropy"]
    assert not bad, f"{path.relative_to(ROOT)} imports astropy: {bad}; units are parsed in lightsail only"


def _long_functions(tree: ast.AST) -> list:
    out = []
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            doc = (isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant)
                   and isinstance(body[0].value.value, str))
            start = (body[1].lineno if len(body) > 1 else body[0].end_lineno + 1) if doc else body[0].lineno
            if node.end_lineno - start + 1 > _MAX_BODY_LINES:
                out.append(f"{node.name} (line {node.lineno}): {node.end_lineno - start + 1} lines")
    return out


@pytest.mark.parametrize("path", _all_modules(), ids=_ids(_all_modules()))
def test_no_function_body_over_60_lines(path):
    """Functions short enough to read at once (STYLE.md); the numpydoc block is not counted."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    assert not _long_functions(tree), f"{path.relative_to(ROOT)}: {_long_functions(tree)}"


def _mutable_module_state(tree: ast.AST) -> list:
    bad = []
    for node in tree.body:
        targets = node.targets if isinstance(node, ast.Assign) else [node.target] if isinstance(
            node, ast.AnnAssign) and node.value is not None else []
        value = getattr(node, "value", None)
        mutable = isinstance(value, (ast.List, ast.Dict, ast.Set)) or (
            isinstance(value, ast.Call) and getattr(value.func, "id", getattr(value.func, "attr", "")) in _MUTABLE_CALLS)
        for t in targets:
            name = getattr(t, "id", "")
            if mutable and name and not (name.isupper() or name.startswith("__") or "cache" in name.lower()
                                         or name in _ALLOWED_CACHES):
                bad.append(f"line {node.lineno}: {name}")
    return bad


@pytest.mark.parametrize("path", _all_modules(), ids=_ids(_all_modules()))
def test_no_module_level_mutable_state_outside_a_named_cache(path):
    """Module-level mutable containers are constants (UPPER_CASE, never mutated by design)
    or caches (a name containing "cache", or in _ALLOWED_CACHES with its reason)."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    assert not _mutable_module_state(tree), f"{path.relative_to(ROOT)}: {_mutable_module_state(tree)}"


def test_item_8_rules_catch_violations():
    long_body = "def f():\n    '''doc'''\n" + "    x = 1\n" * 61
    assert _long_functions(ast.parse(long_body)) and not _long_functions(ast.parse(long_body.replace("    x = 1\n", "", 1)))
    assert _fft_uses(ast.parse("import pyfftw\nfrom scipy import fft\nnp.fft.fft2(a)\n")) == [
        "line 1: import pyfftw", "line 2: from scipy import fft", "line 3: numpy.fft.fft2"]
    assert not _fft_uses(ast.parse("np.fft.fftfreq(4)\nnp.fft.fftshift(a)\n"))
    assert _mutable_module_state(ast.parse("state = {}\nCONST = (1,)\n_cache = {}\nTABLE = {}\n")) == ["line 1: state"]


def test_item_8_allow_lists_name_existing_modules():
    assert all((ROOT / p).exists() for p in _FFT_MAY_BE_USED)
