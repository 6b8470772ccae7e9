"""drakerelax: robot trajectory optimisation for the relaxed end-effector path.

Implements Alatartsev et al., *Robot Trajectory Optimization for the Relaxed
End-effector Path* (ICINCO 2014) on Drake, then goes beyond it::

    import drakerelax as dr
    scenario = dr.load_scenario("scenario.yaml")
    result = dr.optimize(scenario)
    result.save("out/")

The names below load on first use (PEP 562): ``import drakerelax`` is cheap, and the
command's ``--help``, ``--version``, ``list`` and ``schema`` never import Drake.
"""

import importlib
import importlib.abc
import importlib.util
import sys
from pathlib import Path

__version__ = "0.1.0"

#: Each public name and the module that defines it.
_PUBLIC = {
    "batch": "drakerelax.batch.tasks",
    "Envelope": "drakerelax.check.envelope",
    "speed_envelope": "drakerelax.check.envelope",
    "trajectory_envelope": "drakerelax.check.envelope",
    "Feasibility": "drakerelax.check.limits",
    "Violation": "drakerelax.check.limits",
    "check_limits": "drakerelax.check.limits",
    "COSTS": "drakerelax.evaluation.costs",
    "max_joint_acceleration": "drakerelax.evaluation.costs",
    "max_joint_jerk": "drakerelax.evaluation.costs",
    "rms_joint_jerk": "drakerelax.evaluation.costs",
    "Evaluation": "drakerelax.evaluation.evaluator",
    "Evaluator": "drakerelax.evaluation.evaluator",
    "DrakeRelaxError": "drakerelax.errors",
    "IKError": "drakerelax.errors",
    "ModelError": "drakerelax.errors",
    "MotionLawError": "drakerelax.errors",
    "ScenarioError": "drakerelax.errors",
    "StopReason": "drakerelax.errors",
    "MinimumJerk": "drakerelax.motion",
    "MotionLaw": "drakerelax.motion",
    "Nodes": "drakerelax.motion",
    "SCurve": "drakerelax.motion",
    "Trapezoidal": "drakerelax.motion",
    "write_report": "drakerelax.report",
    "Robot": "drakerelax.robot.robot",
    "solve_via_point": "drakerelax.robot.ik",
    "Scenario": "drakerelax.scenario.build",
    "bundled_scenario": "drakerelax.scenario.build",
    "load_scenario": "drakerelax.scenario.build",
    "scenario_from_yaml": "drakerelax.scenario.build",
    "ScenarioSpec": "drakerelax.scenario.schema",
    "expand": "drakerelax.scenario.shorthands",
    "METHODS": "drakerelax.search.driver",
    "optimize": "drakerelax.search.driver",
    "optimize_motion_law": "drakerelax.search.motion_law",
    "replan": "drakerelax.search.replan",
    "PlacementResult": "drakerelax.search.placement",
    "place": "drakerelax.search.placement",
    "Result": "drakerelax.search.results",
    "ViaPoint": "drakerelax.search.results",
    "JointMove": "drakerelax.trajectory.program",
    "Program": "drakerelax.trajectory.program",
    "robot_program": "drakerelax.trajectory.program",
    "JointTrajectory": "drakerelax.trajectory.builder",
    "Resolution": "drakerelax.trajectory.builder",
    "Samples": "drakerelax.trajectory.builder",
    "build_trajectory": "drakerelax.trajectory.builder",
    "FixedPose": "drakerelax.volumes",
    "PoseBall": "drakerelax.volumes",
    "TruncatedCone": "drakerelax.volumes",
    "ViaVolume": "drakerelax.volumes",
}

__all__ = sorted(_PUBLIC, key=str.lower)

#: Module paths of earlier releases, kept importable (``import drakerelax.evaluator``,
#: ``from drakerelax import case_study``): each old name is the module it became.
_MOVED = {
    "drakerelax.approach": "drakerelax.trajectory.program",
    "drakerelax.case_study": "drakerelax.batch.case_study",
    "drakerelax.costs": "drakerelax.evaluation.costs",
    "drakerelax.envelope": "drakerelax.check.envelope",
    "drakerelax.evaluate": "drakerelax.evaluation.evaluator",
    "drakerelax.evaluator": "drakerelax.evaluation.evaluator",
    "drakerelax.feasibility": "drakerelax.check.limits",
    "drakerelax.geometry": "drakerelax.volumes.geometry",
    "drakerelax.ik": "drakerelax.robot.ik",
    "drakerelax.motion_laws": "drakerelax.motion.spline",
    "drakerelax.pytest_plugin": "drakerelax.testing.plugin",
    "drakerelax.results": "drakerelax.search.results",
    "drakerelax.s_curve": "drakerelax.motion.s_curve",
}


#: The bundled models of a source checkout that is run without being installed
#: (``python -m pytest`` or ``python -m drakerelax`` in the repository): the top-level
#: ``models/`` folder, which an install puts in place as the package ``drakerelax.models``.
_CHECKOUT_MODELS = Path(__file__).resolve().parents[1] / "models"


class _MovedModules(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Finds an old module path of :data:`_MOVED` and answers with the module it became
    (the same object, so ``drakerelax.ik is drakerelax.robot.ik``); and, last of all the
    finders, ``drakerelax.models`` in a source checkout (:data:`_CHECKOUT_MODELS`)."""

    def find_spec(self, name, path=None, target=None):
        if name in _MOVED:
            return importlib.util.spec_from_loader(name, self)
        if name == "drakerelax.models" and (_CHECKOUT_MODELS / "package.xml").is_file():
            return importlib.util.spec_from_file_location(
                name,
                _CHECKOUT_MODELS / "__init__.py",
                submodule_search_locations=[str(_CHECKOUT_MODELS)],
            )
        return None

    def __init__(self):
        self._specs = {}

    def create_module(self, spec):
        module = importlib.import_module(_MOVED[spec.name])
        self._specs[module.__name__] = module.__spec__
        return module

    def exec_module(self, module):
        # The import system has set the old name's spec on the module: give it back its own.
        module.__spec__ = self._specs.pop(module.__name__, module.__spec__)


if not any(isinstance(finder, _MovedModules) for finder in sys.meta_path):
    sys.meta_path.append(_MovedModules())


#: The sub-packages, reachable as attributes (``dr.robot.models_dir()``).
_PACKAGES = (
    "batch", "check", "cli", "evaluation", "io", "motion", "report", "robot", "scenario",
    "search", "testing", "trajectory", "volumes",
)  # fmt: skip


def __getattr__(name):
    if name in _PUBLIC:
        value = getattr(importlib.import_module(_PUBLIC[name]), name)
    elif name in _PACKAGES or f"drakerelax.{name}" in _MOVED:
        value = importlib.import_module(f"drakerelax.{name}")
    else:
        raise AttributeError(f"module 'drakerelax' has no attribute {name!r}")
    globals()[name] = value  # the next look-up is a plain attribute
    return value


def __dir__():
    return sorted(set(__all__) | {"__version__"})
