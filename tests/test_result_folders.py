"""Result folders as input (io/read_result.py, io/targets.py): the seven corruptions the
issue saw reported "ok" are each one line naming the file and field; size limits hold
before reading; a reader never mixes two sets while a writer rewrites the folder; and
an output target that is one of the result's files, a folder, a device, a FIFO, a
symlink or an existing file (without --force) is refused, naming the path given."""

import json
import math
import os
import threading

import pytest

from drakerelax.cli.main import main
from drakerelax.errors import DrakeRelaxError
from drakerelax.io.files import write_set
from drakerelax.io.read_result import ResultFileError, read_result, seal
from drakerelax.io.targets import check_output_file

RATE, N = 10.0, 21  # 2 s at 10 Hz


def _files(value=0.0, **changes):
    """A minimal, sound result of one joint whose positions and via q all equal ``value``."""
    rows = [[k / RATE, value] for k in range(N)]
    csv_text = "t,j\n" + "".join(f"{t!r},{q!r}\n" for t, q in rows)
    points = [
        {"index": i, "time": t, "q": [value], "position": [0.0, 0.0, 0.0],
         "quaternion_wxyz": [1.0, 0.0, 0.0, 0.0], "inside": True}
        for i, t in enumerate([0.0, 1.0, 2.0])
    ]  # fmt: skip
    via_text = json.dumps(points)
    summary = {
        "scenario": "s", "cost_name": "max_joint_jerk", "units": "rad/s^3", "cost": 0.0,
        "duration_s": 2.0, "sample_rate_hz": RATE, "feasible": True,
    }  # fmt: skip
    texts = {"trajectory.csv": csv_text, "via_points.json": via_text}
    summary = seal(summary, texts)
    summary.update(changes)
    return {**texts, "summary.json": json.dumps(summary, allow_nan=True)}


def _write(folder, files):
    folder.mkdir(parents=True, exist_ok=True)
    for name, text in files.items():
        (folder / name).write_text(text)
    return folder


def _resealed(files):
    summary = json.loads(files["summary.json"])
    texts = {k: v for k, v in files.items() if k != "summary.json"}
    summary = seal({k: v for k, v in summary.items() if k != "set"}, texts)
    return {**texts, "summary.json": json.dumps(summary, allow_nan=True)}


def test_a_sound_folder_reads_back(tmp_path):
    saved = read_result(_write(tmp_path / "r", _files(0.5)))
    assert saved.t.tolist() == [k / RATE for k in range(N)] and saved.q[:, 0].tolist() == [0.5] * N
    assert saved.mismatch is None and len(saved.via_points) == 3


def _csv_cell(files, row, column, text):
    lines = files["trajectory.csv"].split("\n")
    cells = lines[row].split(",")
    cells[column] = text
    lines[row] = ",".join(cells)
    return _resealed({**files, "trajectory.csv": "\n".join(lines)})


def _via_time(files, value):
    points = json.loads(files["via_points.json"])
    points[1]["time"] = value
    return _resealed({**files, "via_points.json": json.dumps(points)})


SEVEN = {
    "NaN time": (lambda f: _csv_cell(f, 5, 0, "nan"), "trajectory.csv: row 6, column 't'"),
    "all cells NaN": (
        lambda f: _resealed(
            {**f, "trajectory.csv": "t,j\n" + "nan,nan\n" * N}
        ),
        "trajectory.csv: row 2, column 't'",
    ),
    "cost NaN": (lambda f: {**f, "summary.json": f["summary.json"].replace(
        '"cost": 0.0', '"cost": NaN')}, "summary.json: NaN is not JSON"),
    "rate NaN": (lambda f: _files(sample_rate_hz=math.nan), "summary.json: NaN is not JSON"),
    "rate 1e308": (lambda f: _files(sample_rate_hz=1e308), "summary.json: sample_rate_hz"),
    "unknown cost": (lambda f: _files(cost_name="max_joint_jerkk"),
                     "summary.json: cost_name: unknown"),
    "via time 1e308": (lambda f: _via_time(f, 1e308), "via_points.json: [1].time"),
}  # fmt: skip


@pytest.mark.parametrize("case", SEVEN)
def test_the_seven_corruptions_reported_ok_before_are_one_line_errors(tmp_path, case):
    corrupt, message = SEVEN[case]
    from drakerelax.evaluation.costs import COSTS
    from drakerelax.io.read_result import check_cost_name

    folder = _write(tmp_path / "r", corrupt(_files()))
    with pytest.raises(ResultFileError) as error:  # what check and export read
        check_cost_name(read_result(folder).summary, folder / "summary.json", COSTS)
    assert "\n" not in str(error.value)
    assert message in str(error.value), str(error.value)


def test_size_limits_hold_before_reading(tmp_path):
    folder = _write(tmp_path / "r", _files())
    with open(folder / "trajectory.csv", "r+b") as stream:
        stream.truncate(300 * 1024 * 1024)  # sparse: 300 MB that never need reading
    with pytest.raises(ResultFileError, match=r"trajectory.csv: 314,572,800 bytes, more than"):
        read_result(folder)
    _write(folder, _files())
    (folder / "summary.json").write_text("[" * 100_000 + "]" * 100_000)
    with pytest.raises(ResultFileError, match="nested more than"):
        read_result(folder)


def test_a_reader_never_mixes_two_sets_while_they_are_rewritten(tmp_path, monkeypatch):
    import time

    import drakerelax.io.read_result as read_module

    folder = tmp_path / "r"
    sets = [_files(0.0), _files(1.0)]
    write_set(folder, sets[0])
    stop, commits = threading.Event(), []
    # A pause after each file read widens the window a commit can fall into (a reader
    # without the snapshot and seal checks then mixes sets in about 1 read of 4).
    read_bytes = read_module._read_bytes
    monkeypatch.setattr(
        read_module, "_read_bytes", lambda *a: (read_bytes(*a), time.sleep(0.001))[0]
    )

    def writer():
        while not stop.is_set() and len(commits) < 1000:
            write_set(folder, sets[(len(commits) + 1) % 2])
            commits.append(1)
            time.sleep(0.05)  # a reader gets through between commits, even on a busy machine

    thread = threading.Thread(target=writer)
    thread.start()
    try:
        values, reads = set(), 0
        while (len(commits) < 30 or reads < 150) and reads < 20_000 and thread.is_alive():
            reads += 1
            saved = read_result(folder)
            value = saved.q[0, 0]
            assert set(saved.q[:, 0]) == {value}
            assert {p["q"][0] for p in saved.via_points} == {value}  # the same set's
            values.add(value)
    finally:
        stop.set()
        thread.join()
    assert values == {0.0, 1.0}  # both sets were seen: the reads did overlap the writes


def test_files_of_two_runs_are_an_error_for_export_and_a_finding_for_check(tmp_path):
    folder = _write(
        tmp_path / "r", {**_files(0.0), "trajectory.csv": _files(1.0)["trajectory.csv"]}
    )
    with pytest.raises(ResultFileError, match="trajectory.csv: not the file summary.json was"):
        read_result(folder)
    assert "not the file summary.json" in read_result(folder, mismatch="report").mismatch


def test_output_targets_are_refused_naming_the_path_given(tmp_path):
    folder = _write(tmp_path / "r", _files())
    (tmp_path / "fifo").parent.mkdir(exist_ok=True)
    os.mkfifo(tmp_path / "fifo")
    (tmp_path / "target").write_text("x")
    os.symlink(tmp_path / "target", tmp_path / "link")
    sources = [folder / n for n in ("summary.json", "trajectory.csv", "via_points.json")]
    os.link(folder / "summary.json", tmp_path / "hard")
    cases = {
        folder / "trajectory.csv": "one of the files being read",
        tmp_path / "hard": "one of the files being read",
        tmp_path: "is a folder, not a file",
        tmp_path / "fifo": "is a FIFO",
        "/dev/null": "is a device",
        tmp_path / "link": "is a symbolic link",
        tmp_path / "target": "exists; add --force",
        tmp_path / "target" / "x": "Not a directory|is not a folder",
    }
    for target, message in cases.items():
        with pytest.raises(DrakeRelaxError, match=message) as error:
            check_output_file(target, force=False, sources=sources)
        assert repr(str(target)) in str(error.value)
    assert check_output_file(tmp_path / "target", force=True) == tmp_path / "target"
    assert (tmp_path / "target").read_text() == "x" and (tmp_path / "link").is_symlink()


def test_the_export_command_refuses_its_own_files_and_needs_force(tmp_path, capsys):
    from test_export import parse_urscript  # noqa: F401  (the parsing lives there)

    folder = tmp_path / "r"
    out = tmp_path / "p.yaml"
    lines = _files()["trajectory.csv"]
    write_set(folder, _files())
    assert (
        main(["export", str(folder), "--format", "ros2", "--out", str(folder / "trajectory.csv")])
        == 2
    )
    assert (folder / "trajectory.csv").read_text() == lines  # untouched
    assert main(["export", str(folder), "--format", "ros2", "--out", str(out)]) == 0
    assert main(["export", str(folder), "--format", "ros2", "--out", str(out)]) == 2
    assert "exists; add --force" in capsys.readouterr().err
    assert main(["export", str(folder), "--format", "ros2", "--out", str(out), "--force"]) == 0
    assert main(["export", str(folder), "--format", "ros2", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("drakerelax: error: --out: ") and "folder" in err[-1]
    assert main(["export", str(folder), "--format", "ros2", "--out", "/proc/1/none/x.yaml"]) == 2
    err = capsys.readouterr().err
    assert "/proc/1/none/x.yaml" in err and ".tmp" not in err
