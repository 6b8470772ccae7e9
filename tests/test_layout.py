"""The house: the package's layout, layers and light entry points, read from the source
and from real subprocesses (no figure the code reports about itself)."""

import ast
import re
import subprocess
import sys
from pathlib import Path

import pytest
import tomllib

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "drakerelax"

#: Each top-level module or sub-package and its layer: a module imports only from its own
#: layer or below (README, *Layout*).
LAYERS = {
    "limits": 0,
    "errors": 0,
    "robot": 1,
    "volumes": 1,
    "motion": 1,
    "io": 1,
    "trajectory": 2,
    "check": 3,
    "evaluation": 4,
    "scenario": 5,
    "search": 6,
    "testing": 7,
    "report": 7,
    "batch": 7,
    "cli": 8,
    "__main__": 9,
}
MAX_LINES = 400


def _modules():
    return sorted(p for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts)


def _room(path):
    parts = path.relative_to(PACKAGE).with_suffix("").parts
    return parts[0]


def _imports(path):
    """The drakerelax modules ``path`` imports (absolute imports, as the project writes)."""
    found = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level == 0:
            module = node.module or ""
            if module == "drakerelax":
                found += [f"drakerelax.{alias.name}" for alias in node.names]
            elif module.startswith("drakerelax."):
                found.append(module)
        elif isinstance(node, ast.Import):
            found += [a.name for a in node.names if a.name.startswith("drakerelax")]
    return found


def test_no_module_is_longer_than_the_limit():
    long = {
        str(p.relative_to(ROOT)): n
        for p in _modules()
        if (n := len(p.read_text().splitlines())) > MAX_LINES
    }
    assert not long, f"modules over {MAX_LINES} lines: {long}"


def test_the_top_level_is_short():
    loose = sorted(p.name for p in PACKAGE.glob("*.py"))
    assert loose == ["__init__.py", "__main__.py", "errors.py", "limits.py"]
    rooms = {p.name for p in PACKAGE.iterdir() if p.is_dir() and p.name != "__pycache__"}
    assert rooms == set(LAYERS) - {"limits", "errors", "__main__"}


def test_no_import_runs_up_a_layer():
    upward = []
    for path in _modules():
        room = _room(path)
        if room == "__init__":
            continue  # the package facade: lazy, imports on first use only
        for module in _imports(path):
            target = module.split(".")[1] if "." in module else "__init__"
            if target == "__version__":
                assert room == "cli", f"{path}: only the command reads the package's version"
                continue
            if target not in LAYERS:
                upward.append(f"{path.relative_to(ROOT)} imports the package facade ({module})")
            elif LAYERS[target] > LAYERS[room]:
                upward.append(f"{path.relative_to(ROOT)} ({room}) imports {module}")
    assert not upward, "\n".join(upward)


def test_pyproject_lists_every_package_and_installs_models_from_the_top_level():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    folders = {".".join(p.parent.relative_to(ROOT).parts) for p in PACKAGE.rglob("__init__.py")} | {
        "drakerelax.models"
    }
    assert set(config["packages"]) == folders
    assert config["package-dir"]["drakerelax.models"] == "models"
    assert (ROOT / "models" / "package.xml").is_file()
    assert not (PACKAGE / "models").exists()


def test_bundled_models_resolve_to_the_top_level_folder():
    from importlib import resources

    from drakerelax.robot import models_dir

    here = Path(str(resources.files("drakerelax.models"))).resolve()
    assert models_dir().resolve() == here
    assert (here / "robots" / "carm_robot.urdf").is_file()
    assert {p.stem for p in (here / "scenarios").glob("*.yaml")} >= {"carm_case_a", "carm_patient"}


_PROBE = (
    "import atexit, sys\n"
    "atexit.register(lambda: sys.stderr.write("
    "'\\nIMPORTED ' + ' '.join(sorted({m.split('.')[0] for m in sys.modules})) + '\\n'))\n"
    "from drakerelax.cli import main\n"
    "sys.exit(main(sys.argv[1:]))\n"
)


@pytest.mark.parametrize(
    "argv",
    [["--help"], ["--version"], ["list"], ["schema"], ["--no-such-flag"], ["optimize"]],
    ids=["help", "version", "list", "schema", "bad-flag", "missing-argument"],
)
def test_light_commands_import_no_drake(argv):
    done = subprocess.run(
        [sys.executable, "-c", _PROBE, *argv], capture_output=True, text=True, timeout=300
    )
    imported = re.search(r"^IMPORTED (.*)$", done.stderr, re.M)
    assert imported, done.stderr[-2000:]
    top = set(imported.group(1).split())
    assert "drakerelax" in top
    heavy = top & {"pydrake", "scipy", "toppra", "matplotlib", "dask", "distributed", "numba"}
    assert not heavy, f"drakerelax {' '.join(argv)} imported {sorted(heavy)}"
    assert done.returncode == (0 if argv[0] in ("--help", "--version", "list", "schema") else 2)


def test_old_module_paths_are_the_moved_modules():
    import drakerelax.evaluation.evaluator
    import drakerelax.robot.ik
    import drakerelax.search.results
    from drakerelax import case_study, evaluator, ik, results  # noqa: F401

    assert sys.modules["drakerelax.ik"] is drakerelax.robot.ik
    assert sys.modules["drakerelax.evaluator"] is drakerelax.evaluation.evaluator
    assert sys.modules["drakerelax.results"] is drakerelax.search.results
    # The moved module keeps its own identity.
    assert drakerelax.robot.ik.__spec__.name == "drakerelax.robot.ik"


def test_dir_lists_the_public_names_only():
    import drakerelax as dr

    names = dir(dr)
    assert "optimize" in names and "load_scenario" in names and "__version__" in names
    assert not [n for n in names if n in ("importlib", "sys") or n.startswith("_M")]
    for name in dr.__all__:
        assert getattr(dr, name) is not None, name
