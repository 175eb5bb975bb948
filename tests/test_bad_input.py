"""Bad input and hard states: one-line errors, honest fallbacks, nothing lost."""

from __future__ import annotations

import contextlib
import dataclasses
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from lwa4_drake.cli import main
from lwa4_drake.common.atomic import write_atomically
from lwa4_drake.results.run_folder import load_metrics, load_series, run_to_folder
from lwa4_drake.simulation.scenario import (
    load_scenario,
    scenario_from_document,
    shipped_scenarios,
)

BAD_FILES = {
    "unknown_key.yaml": ("duration: 1.0\nwhatever: 3\n", "whatever: unknown key"),
    "nested_unknown.yaml": ("control:\n  gains: {kq: 1}\n", "control.gains.kq: unknown key"),
    "wrong_type.yaml": ("duration: soon\n", "duration: expected a number"),
    "malformed.yaml": ("obstacles: [\n", "malformed YAML"),
    "negative_gain.yaml": ("control:\n  gains: {kp: -5}\n", "control.gains.kp: must be > 0"),
    "negative_period.yaml": ("control: {period: -0.001}\n", "control.period: must be > 0"),
    "negative_radius.yaml": ("obstacles: [{name: a, position: [0, 0, 1], radius: -0.1}]\n",
                             "obstacles[0].radius: must be >= 0"),
    "zero_duration.yaml": ("duration: 0\n", "duration: must be > 0"),
    "nan.yaml": ("avoidance: {escape_velocity: .nan}\n", "avoidance.escape_velocity: must be finite"),
    "bad_choice.yaml": ("avoidance: {objective: magnetic}\n", "avoidance.objective: must be one of"),
    "bad_runtime.yaml": ("control: {runtime: jit}\n", "control.runtime: must be one of"),
    "short_vector.yaml": ("obstacles: [{name: a, position: [0, 1]}]\n",
                          "obstacles[0].position: must have 3 entries"),
    "not_a_mapping.yaml": ("- 1\n- 2\n", "must be a mapping"),
    "unsafe_name.yaml": ("name: ../../escaped\n", "name: '../../escaped' is not a safe name"),
    "unsafe_obstacle.yaml": ("obstacles: [{name: a/b, position: [0, 0, 1]}]\n",
                             "obstacles[0].name: 'a/b' is not a safe name"),
    "long_duration.yaml": ("duration: 1.0e+9\n", "duration: must be <= 3600 s"),
    "tiny_period.yaml": ("control: {period: 1.0e-9}\nlog_period: 0.001\n",
                         "control.period: must be >= 1e-05 s"),
    "many_samples.yaml": ("duration: 3000\nlog_period: 0.001\n",
                          "log_period: gives more than 1000000 samples"),
    "yaml11_exponent.yaml": ("duration: 1e-1\n", "duration: expected a number, got '1e-1' (YAML"),
    "repeated_key.yaml": ("control: {period: 0.01, period: 0.02}\n",
                          "control.period: key given twice"),
    "not_utf8.yaml": ("duration: \udcff\n", "not UTF-8 text"),
    "deep.yaml": ("q0_deg: " + "[" * 65 + "]" * 65 + "\n", "nested more than 64 levels deep"),
    "huge_file.yaml": ("#" * 1_000_001 + "\n", "larger than a scenario file can be"),
    "huge_integer.yaml": ("duration: 1" + "0" * 400 + "\n", "duration: must be finite"),
}


@pytest.mark.parametrize("name", sorted(BAD_FILES))
def test_bad_scenario_files_exit_2_with_one_line(name, tmp_path, capsys):
    text, expected = BAD_FILES[name]
    path = tmp_path / name
    path.write_bytes(text.encode("utf-8", "surrogateescape"))
    for command in (["validate", str(path)], ["run", str(path), "--out", str(tmp_path / "o")]):
        assert main(command) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1, err
        assert str(path) in err and expected in err, err
    assert not (tmp_path / "o").exists()


def test_missing_file_and_bad_override(tmp_path, capsys):
    assert main(["validate", str(tmp_path / "nope.yaml")]) == 2
    assert "no such file or shipped scenario" in capsys.readouterr().err
    assert main(["validate", "benchmark", "--set", "control.gains.kv=-1"]) == 2
    assert "control.gains.kv: must be > 0" in capsys.readouterr().err
    assert main(["validate", "benchmark", "--set", "novalue"]) == 2
    assert "expected key=value" in capsys.readouterr().err
    assert main(["validate", "benchmark"]) == 0


def test_validate_accepts_every_shipped_scenario():
    names = shipped_scenarios()
    assert {"two_obstacles", "benchmark", "escape_sweep", "speed_sweep",
            "drawback_perpendicular", "drawback_extension"} <= set(names)
    for name in names:
        assert load_scenario(name).name == name


def short(**document):
    base = {"name": "t", "duration": 0.3}
    base.update(document)
    return scenario_from_document(base, "test")


def test_obstacle_inside_a_link_at_start_saturates_and_is_reported(tmp_path):
    # The midpoint of link two at q0 (shoulder (0,0,0.3), elbow (0.139,0,0.597)).
    inside = {"name": "in", "position": [0.0695, 0.0, 0.4485], "radius": 0.01}
    for objective in ("exponential", "reciprocal"):
        scenario = short(obstacles=[inside], avoidance={"objective": objective, "links": [2]},
                         control={"nonlinear_terms": "full"})
        metrics = run_to_folder(scenario, tmp_path / objective, replay=False)
        series = load_series(tmp_path / objective)
        assert metrics["initial_penetration"] and metrics["collided"]
        assert metrics["status"] == "collided"
        assert np.isfinite(series.g).all() and np.isfinite(series.torque).all()
        assert np.isfinite(series.directions).all()


def test_singular_pose_uses_damping_and_reports_it(tmp_path):
    scenario = short(q0_deg=[0.0] * 7, duration=0.5,
                     trajectory={"displacement": [0.0, 0.0, -0.05], "peak_speed": 0.1})
    metrics = run_to_folder(scenario, tmp_path, replay=False)
    series = load_series(tmp_path)
    assert metrics["damping_active_s"] > 0
    assert metrics["status"] in ("ok", "collided")
    for name in ("q", "qdot", "torque", "task_error", "null_space_error", "g"):
        assert np.isfinite(getattr(series, name)).all(), name


def test_divergence_stops_at_once_and_keeps_the_series(tmp_path, capsys):
    path = tmp_path / "wild.yaml"
    path.write_text("name: wild\nduration: 2.0\ndivergence_speed: 5.0\n"
                    "trajectory: {displacement: [-0.5, 0, 0], peak_speed: 50, acceleration: 500}\n")
    code = main(["run", str(path), "--out", str(tmp_path / "out"), "--no-replay"])
    assert code == 1
    assert "diverged" in capsys.readouterr().err
    metrics = load_metrics(tmp_path / "out")
    series = load_series(tmp_path / "out")
    assert metrics["status"] == "diverged" and "joint speed" in metrics["message"]
    assert series.t[-1] < 2.0 and series.t.size > 1
    assert np.isfinite(series.q).all()
    json.loads((tmp_path / "out" / "metrics.json").read_text())  # strict JSON


def test_a_failing_block_ends_the_run_cleanly(tmp_path, capsys):
    """No damping at an exact singularity: (JJᵀ)⁻¹ does not exist; the run says so."""
    path = tmp_path / "singular.yaml"
    path.write_text("name: singular\nduration: 0.5\nq0_deg: [0, 0, 0, 0, 0, 0, 0]\n"
                    "control: {max_damping: 0.0}\n")
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--no-replay"]) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "run failed" in err and "singular" in err.lower()
    metrics = load_metrics(tmp_path / "out")
    assert metrics["status"] == "failed" and "t = 0.0000 s" in metrics["message"]
    assert (tmp_path / "out" / "timeseries.npz").is_file()


@contextlib.contextmanager
def interruptible(command: list[str]):
    """The command as a child in its own session, with SIGINT at its default disposition:
    a suite started in the background (`pytest &`) runs with SIGINT ignored, and a child
    would inherit that and never see the Ctrl-C. Killed on the way out if still running."""
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               start_new_session=True,
                               preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        yield process
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
            process.communicate()


def test_interrupting_a_run_swaps_in_the_partial_run_marked_interrupted(tmp_path):
    out = tmp_path / "o"
    assert main(["run", "benchmark", "--set", "duration=0.05", "--out", str(out)]) == 0
    assert (out / "replay.html").is_file()
    command = [sys.executable, "-m", "lwa4_drake.cli", "run", "benchmark", "--no-replay",
               "--set", "duration=60", "--out", str(out)]
    with interruptible(command) as process:
        deadline = time.time() + 120
        while time.time() < deadline and not list(tmp_path.glob(".o.partial-*/scenario.yaml")):
            assert process.poll() is None, process.communicate()[1]
            time.sleep(0.1)  # written just before the simulation starts
        time.sleep(2.0)  # well into the simulated 60 s
        assert load_metrics(out)["sim_time_s"] < 0.1  # the previous run, until the swap
        os.killpg(process.pid, signal.SIGINT)
        _, err = process.communicate(timeout=60)
    assert process.returncode == 130, err
    metrics = load_metrics(out)
    series = load_series(out)
    assert metrics["status"] == "interrupted"
    assert 0.1 < series.t[-1] < 60.0
    assert not (out / "replay.html").exists()  # nothing of the previous run is left
    assert [p.name for p in tmp_path.iterdir()] == ["o"]


def test_atomic_write_leaves_nothing_on_failure(tmp_path):
    target = tmp_path / "result.txt"

    def broken(tmp: Path) -> None:
        tmp.write_text("half")
        raise RuntimeError("disk on fire")

    with pytest.raises(RuntimeError):
        write_atomically(target, broken)
    assert list(tmp_path.iterdir()) == []
    write_atomically(target, lambda tmp: tmp.write_text("whole"))
    assert target.read_text() == "whole" and oct(target.stat().st_mode & 0o777) != "0o600"


def test_same_scenario_twice_is_bit_identical(tmp_path):
    scenario = load_scenario("benchmark", ["duration=0.4"])
    first = run_to_folder(scenario, tmp_path / "a", replay=False)
    second = run_to_folder(scenario, tmp_path / "b", replay=False)
    a, b = load_series(tmp_path / "a"), load_series(tmp_path / "b")
    for name in ("t", "q", "qdot", "torque", "task_error", "distances", "critical_points", "g"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    first.pop("wall_time_s"), second.pop("wall_time_s")
    assert first == second


def test_sweep_member_failure_is_reported_and_others_kept(tmp_path):
    from lwa4_drake.studies.experiments import run_sweep

    batch = run_sweep("escape", tmp_path, values=[-1.0, 0.1], workers=2)
    rows = {row["folder"]: row for row in batch.ordered_rows()}
    assert rows["escape_velocity_-1"]["status"] == "error"
    assert "escape_velocity: must be >= 0" in rows["escape_velocity_-1"]["error"]
    assert rows["escape_velocity_0.1"]["status"] == "ok"
    summary = (tmp_path / "summary.csv").read_text()
    assert "escape_velocity_-1,-1.0,error" in summary
    assert (tmp_path / "escape_velocity_0.1" / "metrics.json").is_file()


def test_interrupting_a_sweep_keeps_finished_members(tmp_path):
    command = [sys.executable, "-m", "lwa4_drake.cli", "sweep", "escape", "--jobs", "1",
               "--values", "20", "10", "5", "1", "--out", str(tmp_path)]
    summary = tmp_path / "summary.csv"
    with interruptible(command) as process:
        deadline = time.time() + 240
        while time.time() < deadline and not (summary.is_file() and
                                              len(summary.read_text().splitlines()) >= 2):
            assert process.poll() is None, process.communicate()[1]
            time.sleep(0.2)
        os.killpg(process.pid, signal.SIGINT)
        _, err = process.communicate(timeout=60)
    assert process.returncode == 130, err
    assert b"interrupted" in err
    rows = summary.read_text().splitlines()[1:]
    assert 1 <= len(rows) < 4
    finished = rows[0].split(",")[0]
    assert (tmp_path / finished / "metrics.json").is_file()
    assert not list(tmp_path.rglob("*.tmp"))


def test_replay_escapes_text_from_the_scenario(tmp_path):
    from lwa4_drake.results.replay import write_replay

    scenario = dataclasses.replace(short(duration=0.1), name="<script>alert(1)</script>")
    run_to_folder(scenario, tmp_path, replay=False)
    write_replay(load_series(tmp_path), scenario, tmp_path / "replay.html")
    page = (tmp_path / "replay.html").read_text()
    assert "<script>alert(1)</script>" not in page
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in page


def test_report_cells_escape_scenario_text():
    from lwa4_drake.studies.reproduction.report import markdown_cell

    assert markdown_cell("<img src=x onerror=alert(1)> | next") == \
        "&lt;img src=x onerror=alert(1)&gt; \\| next"



def test_overrides_leave_the_callers_document_as_it_was():
    document = {"name": "mine", "avoidance": {"escape_velocity": 5.0}}
    scenario = scenario_from_document(document, "mine.yaml",
                                      ["avoidance.escape_velocity=7", "safety.enabled=true"])
    assert scenario.avoidance.escape_velocity == 7.0 and scenario.safety.enabled
    assert document == {"name": "mine", "avoidance": {"escape_velocity": 5.0}}


@pytest.mark.parametrize("name, overrides, expected", [
    ("benchmark", ["controller=drake_diffik"], "controller: only task_space runs over LCM"),
    ("benchmark", ["log_period=0.0015"],
     "log_period: must be a multiple of control.period over LCM"),
])
def test_what_the_hardware_path_cannot_run_is_refused_in_one_line(name, overrides, expected,
                                                                  tmp_path, capsys):
    """Before any process starts or any LCM traffic goes (no namespace needed)."""
    sets = [item for override in overrides for item in ("--set", override)]
    assert main(["run", name, "--over-lcm", *sets, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and expected in err, err
    assert not (tmp_path / "o").exists()
