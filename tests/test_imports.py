"""What a search run imports, seen from a fresh interpreter: not matplotlib.pyplot
(toppra's algorithm module imports it for a plot helper; check/envelope.py keeps it a
stand-in), not Dask (only ``batch`` and the executors use it)."""

import subprocess
import sys

RUN = """
import sys
import drakerelax as dr
from drakerelax.scenario import MinimaxSettings
scenario = dr.load_scenario(dr.bundled_scenario("carm_case_a"))
scenario.optimizer.minimax = MinimaxSettings(iterations=1)
result = dr.optimize(scenario, "minimax")
assert result.envelope is not None  # toppra ran
print(sorted(m for m in sys.modules if m.split(".")[0] in ("matplotlib", "dask", "distributed")))
"""


def test_optimize_imports_neither_pyplot_nor_dask():
    out = subprocess.run([sys.executable, "-c", RUN], capture_output=True, text=True, check=True)
    loaded = eval(out.stdout.strip().splitlines()[-1])
    assert "matplotlib.pyplot" not in loaded, loaded
    assert not [m for m in loaded if m.startswith(("dask", "distributed"))], loaded


def test_toppras_pyplot_still_works_when_asked_for():
    code = (
        "import drakerelax.check.envelope, toppra.algorithm.algorithm as a, sys;"
        "assert 'matplotlib.pyplot' not in sys.modules;"
        "import matplotlib; matplotlib.use('Agg'); a.plt.figure(); print('ok')"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "ok"
