"""The command line's newer parts (run as a subprocess): list, --version, bundled names,
seed and the loader's branch choice without q_seed, errors before any optimisation,
progress without a TTY, CSV times as k / rate, the s_curve report, small volumes drawn."""

import json
import re

import numpy as np
import pytest
from small_case import run_cli as run
from small_case import small_carm_yaml, strict_ur5e_yaml
from test_approach import with_home

import drakerelax as dr
from drakerelax.evaluation.evaluator import Evaluator
from drakerelax.scenario.seed import seed_branches

SEED_LINE = "  q_seed: [-0.454, -0.198, 0.327, -1.314, -0.471, 1.983]\n"


def one_line_error(completed):
    lines = completed.stderr.strip().splitlines()
    assert completed.returncode == 2, completed.stderr
    assert len(lines) == 1 and "Traceback" not in completed.stderr, completed.stderr
    return lines[0]


def test_version_and_list():
    completed = run("--version")
    assert completed.returncode == 0 and completed.stdout.strip() == f"drakerelax {dr.__version__}"
    listing = run("list")
    assert listing.returncode == 0, listing.stderr
    out = listing.stdout
    for name in ["carm_case_a", "carm_case_b", "carm_case_c"]:
        assert re.search(rf"^  {name}  \S", out, re.M), out
    for robot in ["carm_robot.urdf", "ur5e.urdf"]:
        assert f"package://drakerelax/robots/{robot}  " in out
    assert all(len(line) <= 100 for line in out.splitlines())


@pytest.mark.parametrize("name", ["carm_case_b", "package://drakerelax/scenarios/carm_case_b.yaml"])
def test_bundled_names_wherever_a_scenario_goes(name, tmp_path):
    completed = run("show", name, cwd=tmp_path)
    assert completed.returncode == 0, completed.stderr
    assert completed.stdout.startswith("name: carm_case_b")
    assert "q_seed: [0.131" in completed.stdout
    assert dr.load_scenario(name).name == "carm_case_b"


def test_unknown_bundled_url_is_one_line():
    line = one_line_error(run("show", "package://drakerelax/scenarios/nope.yaml"))
    assert "no such bundled file" in line


def test_show_without_q_seed_does_not_print_an_empty_list(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(small_carm_yaml().replace(SEED_LINE, ""))
    completed = run("show", path)
    assert completed.returncode == 0, completed.stderr
    assert "q_seed: []" not in completed.stdout and "# q_seed: not given" in completed.stdout
    dr.scenario_from_yaml(completed.stdout)  # still loadable


def test_without_q_seed_the_cheapest_complete_branch_is_taken():
    text = small_carm_yaml()
    assert SEED_LINE in text
    scenario = dr.scenario_from_yaml(text.replace(SEED_LINE, ""))
    branches = seed_branches(
        scenario.robot, scenario.volumes, scenario.motion_law, scenario.cost, 250.0
    )
    assert len(branches) >= 2 and all(b.label.startswith("analytic") for b in branches)
    complete = [b for b in branches if b.reaches and b.feasible]
    best = scenario.seed_choice
    assert best.reaches and best.cost <= min(b.cost for b in complete) * (1 + 1e-6)  # ties
    assert "robot.q_seed: not given; took analytic branch" in scenario.seed_note
    # Re-derived: the chain from the chosen q_seed reaches every via-point, each inside.
    nominal = Evaluator.of(scenario).initial()
    assert nominal.cost == pytest.approx(best.cost)
    for volume, q in zip(scenario.volumes, nominal.q):
        assert volume.contains(scenario.robot.tool_pose(q))
    # The file's own q_seed is on a branch of the same cost (a wrist flip costs the same).
    given = Evaluator.of(dr.scenario_from_yaml(text)).initial()
    assert given.cost == pytest.approx(best.cost, rel=1e-6)


def test_case_a_without_q_seed_finds_the_files_branch():
    path = dr.bundled_scenario("carm_case_a")
    text = path.read_text()
    line = next(x for x in text.splitlines() if x.strip().startswith("q_seed:"))
    scenario = dr.scenario_from_yaml(text.replace(line, ""))
    np.testing.assert_allclose(
        scenario.q_seed, [0.131, -0.309, 0.247, -1.129, 0.145, 0.95], atol=1e-3
    )


def test_drake_multi_start_without_a_closed_form():
    robot = dr.Robot("package://drakerelax/robots/ur5e.urdf", "tool0", ik="drake")
    text = strict_ur5e_yaml(robot, 4, 3.0)
    text = re.sub(r"\n        q_seed: \[[^\]]*\],", "\n        ik: drake,", text)
    assert "q_seed" not in text
    scenario = dr.scenario_from_yaml(text)
    assert scenario.seed_choice.label.startswith("multi-start")
    nominal = Evaluator.of(scenario).initial()
    for volume, q in zip(scenario.volumes, nominal.q):
        assert volume.contains(scenario.robot.tool_pose(q))


def test_seed_command_lists_branches(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(small_carm_yaml().replace(SEED_LINE, ""))
    completed = run("seed", path)
    assert completed.returncode == 0, completed.stderr
    out = completed.stdout
    assert "IK branches at via-point 0 (closed-form IK)" in out
    assert re.search(
        r"analytic branch \d: q_seed \[.*\]: reaches every via-point, nominal cost", out
    )
    assert re.search(r"without q_seed the loader takes \d: analytic branch \d", out)
    bundled = run("seed", "carm_case_a")
    assert bundled.returncode == 0 and "(the file gives its own q_seed)" in bundled.stdout


def test_errors_come_before_the_optimisation(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(small_carm_yaml())
    (tmp_path / "a_file").write_text("x")
    line = one_line_error(run("optimize", path, "--out", tmp_path / "a_file"))
    assert "a_file" in line
    for budget in ["0", "-1"]:
        line = one_line_error(
            run("optimize", path, "--time-budget", budget, "--out", tmp_path / "o")
        )
        assert "--time-budget" in line
    assert not (tmp_path / "o" / "summary.json").exists()


def test_far_too_short_duration_is_refused_up_front(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(small_carm_yaml(duration=0.5))
    completed = run("optimize", path, "--out", tmp_path / "o")
    line = one_line_error(completed)
    assert re.search(
        r"motion_law.trapezoidal.duration: 0.5 s is far too short .* needs at least [\d.]+ s", line
    ), line
    assert "iteration" not in completed.stderr  # no search ran
    assert not (tmp_path / "o" / "summary.json").exists()
    # Re-derived: the nominal path under the law stretched to that duration is feasible.
    needed = float(re.search(r"needs at least ([\d.]+) s", line).group(1))
    law = dr.scenario_from_yaml(small_carm_yaml(duration=needed * 1.01))
    assert Evaluator.of(law).initial().feasibility.ok


def test_progress_without_a_tty_and_quiet(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(small_carm_yaml())
    loud = run(
        "optimize", path, "--iterations", "2", "--method", "rubber_band", "--out", tmp_path / "a"
    )
    assert loud.returncode == 0, loud.stderr
    lines = [x for x in loud.stderr.splitlines() if "iteration" in x]
    assert lines == [
        f"small_carm: iteration {k}/2, cost {c}"
        for k, c in zip([1, 2], re.findall(r"cost (\S+)", "\n".join(lines)))
    ], loud.stderr
    quiet = run("optimize", path, "--iterations", "2", "--quiet", "--out", tmp_path / "b")
    assert quiet.returncode == 0 and "iteration" not in quiet.stderr


def test_csv_times_are_k_over_rate(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(with_home(small_carm_yaml()))
    out = tmp_path / "o"
    completed = run("optimize", path, "--iterations", "1", "--with-approach", "--out", out)
    assert completed.returncode == 0, completed.stderr
    times = [line.split(",")[0] for line in (out / "trajectory.csv").read_text().splitlines()[1:]]
    assert times == [repr(k / 250) for k in range(len(times))]
    assert json.loads((out / "summary.json").read_text())["segments"][1]["name"] == "motion"


S_CURVE = "  s_curve: {duration: 4.0, max_speed: 0.5, max_acceleration: 0.5, max_jerk: 2.0}"


def test_optimize_report_with_an_s_curve_law(tmp_path):
    text = small_carm_yaml()
    old = "  trapezoidal: {duration: 4.0, accel_fraction: 0.2, nodes: 11}"
    assert old in text
    path = tmp_path / "s.yaml"
    path.write_text(text.replace(old, S_CURVE))
    out = tmp_path / "o"
    completed = run("optimize", path, "--iterations", "1", "--report", "--out", out)
    assert completed.returncode == 0, completed.stderr
    assert (out / "report.html").stat().st_size > 100_000
    assert "s_curve" in json.loads((out / "summary.json").read_text())["motion_law"]


def test_small_balls_are_drawn_at_a_visible_size():
    from drakerelax.volumes.pose_ball import MIN_DRAWN_RADIUS

    ball = dr.PoseBall([0.5, 0, 0.5], [180, 0, 0], radius=0.003, axis_tolerance_deg=10)
    scale = 0.1
    mesh = next(g for g in ball.glyphs(scale) if g.role == "ball")
    radius = np.max(np.linalg.norm(mesh.points - ball.position, axis=1))
    assert radius == pytest.approx(MIN_DRAWN_RADIUS * scale, rel=1e-6)
    big = dr.PoseBall([0.5, 0, 0.5], [180, 0, 0], radius=0.05, axis_tolerance_deg=10)
    mesh = next(g for g in big.glyphs(scale) if g.role == "ball")
    assert np.max(np.linalg.norm(mesh.points - big.position, axis=1)) == pytest.approx(0.05)
