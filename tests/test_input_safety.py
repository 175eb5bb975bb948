"""Names never choose a path; a run folder holds one run, replaced whole; foreign folders
are left alone unless --force."""

from __future__ import annotations

import json

import pytest

from lwa4_drake.cli import main
from lwa4_drake.common.errors import ScenarioError, is_interrupt, one_line
from lwa4_drake.common.names import MAX_NAME_LENGTH, checked_name, is_safe_name, slug
from lwa4_drake.results import run_folder
from lwa4_drake.results.output_folder import MARKER_FILE, replaced
from lwa4_drake.results.run_folder import load_metrics, load_series, run_to_folder
from lwa4_drake.simulation.scenario import load_scenario
from lwa4_drake.studies.experiments import SWEEPS, Job, run_job, run_jobs

SHORT = ["--set", "duration=0.05", "--set", "control.period=0.01", "--set", "log_period=0.01"]
UNSAFE = ["../../escaped", "a/b", "a\\b", "", ".hidden", "..", "x" * (MAX_NAME_LENGTH + 1),
          "tab\there", "new\nline", "nul\x00", "naïve", "space d"]


def one_error_line(capsys) -> str:
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1, err
    return err


@pytest.mark.parametrize("name", UNSAFE)
def test_unsafe_names_are_refused(name):
    with pytest.raises(ScenarioError, match="is not a safe name") as error:
        checked_name(name, "name")
    assert "\n" not in one_line(error.value)


@pytest.mark.parametrize("name", ["benchmark", "a.b-c_1", "-x", "exp_vm5+safety",
                                  "x" * MAX_NAME_LENGTH])
def test_safe_names_are_kept_as_they_are(name):
    assert checked_name(name, "name") == name


def test_the_campaigns_folder_names_follow_the_rule():
    from lwa4_drake.studies.campaign.methods import METHODS
    from lwa4_drake.studies.campaign.scenes import scene_name

    assert all(is_safe_name(method) for method in METHODS)
    assert is_safe_name(scene_name(0)) and is_safe_name(scene_name(99_999))


def test_slug_turns_labels_into_safe_names():
    assert slug("Fig. 16, line model") == "fig__16__line_model"
    assert slug("drawback 1 (Figs 4-5)") == "drawback_1__figs_4_5"
    assert slug("λ = 1 m") == "1_m"
    assert len(slug("a" * 200)) == MAX_NAME_LENGTH
    with pytest.raises(ScenarioError):
        slug("λ, μ")


def test_a_name_cannot_write_outside_the_output_root(tmp_path, monkeypatch, capsys):
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    assert main(["run", "two_obstacles", "--set", "name=../../escaped", "--no-replay",
                 *SHORT]) == 2
    assert "name: '../../escaped' is not a safe name" in one_error_line(capsys)
    assert list(tmp_path.rglob("*")) == [work]
    assert main(["validate", "benchmark", "--set", "obstacles=[{name: ../x, position: [0,0,1]}]"
                 ]) == 2
    assert "obstacles[0].name" in one_error_line(capsys)


def test_error_messages_stay_on_one_line(tmp_path, capsys):
    path = tmp_path / "bad.yaml"
    path.write_text("q0_deg: [" + ", ".join(["[1]"] * 10_000) + "]\n")
    assert main(["validate", str(path)]) == 2
    assert len(one_error_line(capsys)) < 300


def test_reusing_a_folder_replaces_the_old_run_entirely(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["run", "benchmark", "--out", str(out), *SHORT]) == 0
    assert (out / "replay.html").is_file() and (out / MARKER_FILE).is_file()
    stale = out / "figures" / "distance_link2_ob9.png"  # a figure only the old run drew
    stale.write_bytes(b"old")
    assert main(["run", "benchmark", "--out", str(out), "--no-replay", *SHORT,
                 "--set", "duration=0.08"]) == 0
    assert not (out / "replay.html").exists() and not stale.exists()
    assert load_metrics(out)["sim_time_s"] == pytest.approx(0.08)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["o"]  # no temporary folder left
    capsys.readouterr()


def test_a_folder_that_is_not_ours_is_left_alone_unless_forced(tmp_path, capsys):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "thesis.tex").write_text("precious")
    assert main(["run", "benchmark", "--out", str(out), "--no-replay", *SHORT]) == 2
    assert "use --force" in one_error_line(capsys)
    assert [p.name for p in out.iterdir()] == ["thesis.tex"]
    (tmp_path / "file").write_text("x")
    assert main(["run", "benchmark", "--out", str(tmp_path / "file"), *SHORT]) == 2
    assert "is not a folder" in one_error_line(capsys)
    assert main(["run", "benchmark", "--out", str(out), "--no-replay", "--force", *SHORT]) == 0
    assert not (out / "thesis.tex").exists() and (out / "metrics.json").is_file()
    capsys.readouterr()


def test_a_run_folder_is_not_taken_for_a_batch_folder(tmp_path):
    run_folder_ours = tmp_path / "o"
    run_folder_ours.mkdir()
    (run_folder_ours / MARKER_FILE).write_text(json.dumps({"kind": "run"}))
    with pytest.raises(ScenarioError, match="is a run folder of lwa4-sim, not a batch folder"):
        run_jobs([], run_folder_ours)
    run_jobs([], run_folder_ours, force=True)  # forced: it becomes a batch folder
    (tmp_path / "file").write_text("x")
    with pytest.raises(ScenarioError, match="is not a folder"):
        run_jobs([], tmp_path / "file", force=True)  # a batch needs a folder, even forced
    with pytest.raises(ScenarioError, match="not a run folder"):
        run_to_folder(load_scenario("benchmark"), run_folder_ours)


def test_a_failing_late_step_keeps_what_was_written_and_says_so(tmp_path, monkeypatch):
    def broken(series, folder, separation=None, approach=None, activation=0.15):
        raise OSError("disk full")

    monkeypatch.setattr(run_folder, "run_figures", broken)
    scenario = load_scenario("benchmark", ["duration=0.05"])
    metrics = run_to_folder(scenario, tmp_path / "o", replay=True)
    assert metrics["status"] == "failed"
    assert metrics["message"] == "drawing the figures: OSError: disk full"
    assert load_metrics(tmp_path / "o") == metrics
    assert load_series(tmp_path / "o").t.size > 1  # the series is kept
    assert not (tmp_path / "o" / "replay.html").exists()


def test_ctrl_c_in_a_late_step_swaps_in_the_run_marked_interrupted(tmp_path, monkeypatch):
    def interrupted(series, folder, separation=None, approach=None, activation=0.15):
        raise KeyboardInterrupt

    monkeypatch.setattr(run_folder, "run_figures", interrupted)
    metrics = run_to_folder(load_scenario("benchmark", ["duration=0.05"]), tmp_path / "o")
    assert metrics["status"] == "interrupted"
    assert load_metrics(tmp_path / "o")["message"] == "interrupted while drawing the figures"


def test_a_failure_before_the_simulation_is_a_failed_run(tmp_path, monkeypatch, capsys):
    def no_diagram(scenario, progress=None):
        raise RuntimeError("cannot build")

    monkeypatch.setattr(run_folder, "simulate", no_diagram)
    assert main(["run", "benchmark", "--out", str(tmp_path / "o"), *SHORT]) == 1
    assert "run failed: simulating: RuntimeError: cannot build" in one_error_line(capsys)
    assert load_metrics(tmp_path / "o")["status"] == "failed"


def test_a_crash_while_writing_leaves_the_previous_run(tmp_path):
    out = tmp_path / "o"
    with replaced(out) as folder:
        (folder / "metrics.json").write_text('{"status": "ok"}')
    with pytest.raises(RuntimeError):
        with replaced(out) as folder:
            (folder / "metrics.json").write_text('{"status": "half"}')
            raise RuntimeError("killed")
    assert json.loads((out / "metrics.json").read_text()) == {"status": "ok"}
    assert [p.name.split("-")[0] for p in tmp_path.iterdir() if p.name != "o"] == [".o.partial"]


def test_a_sweep_member_is_replaced_whole_even_by_an_error(tmp_path):
    good = Job("m", "benchmark", ("duration=0.05", "control.period=0.01", "log_period=0.01"))
    assert run_job(good, str(tmp_path))["status"] == "ok"
    assert (tmp_path / "m" / "metrics.json").is_file()
    bad = Job("m", "benchmark", ("duration=-1",))
    row = run_job(bad, str(tmp_path))
    assert row["status"] == "error" and "duration: must be > 0" in row["error"]
    assert sorted(p.name for p in (tmp_path / "m").iterdir()) == ["error.txt", MARKER_FILE]


def test_a_foreign_member_folder_is_reported_not_touched(tmp_path):
    (tmp_path / "m").mkdir()
    (tmp_path / "m" / "notes.txt").write_text("mine")
    row = run_job(Job("m", "benchmark", ("duration=0.05",)), str(tmp_path))
    assert row["status"] == "error" and "use --force" in row["error"]
    assert [p.name for p in (tmp_path / "m").iterdir()] == ["notes.txt"]


def test_job_folders_are_safe_and_distinct(tmp_path):
    with pytest.raises(ScenarioError, match="is not a safe name"):
        Job("sweep/../../x", "benchmark")
    with pytest.raises(ScenarioError, match="share a folder: a"):
        run_jobs([Job("a", "benchmark"), Job("a", "benchmark")], tmp_path)
    assert not tmp_path.joinpath(MARKER_FILE).exists()


def test_sweep_values_of_any_size_make_safe_folders_and_valid_overrides():
    jobs = SWEEPS["escape"].jobs([1e20, 1e-5, -1.0])
    assert [job.folder for job in jobs] == ["escape_velocity_1e20", "escape_velocity_1e-05",
                                            "escape_velocity_-1"]
    scenario = load_scenario(jobs[0].scenario, list(jobs[0].overrides))
    assert scenario.avoidance.escape_velocity == 1e20


def test_ctrl_c_is_recognised_through_the_error_a_compiled_block_makes_of_it():
    def compiled_block_hit_by_ctrl_c():
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as interrupt:
            raise SystemError("CPUDispatcher returned a result with an exception set") \
                from interrupt

    with pytest.raises(SystemError) as error:
        compiled_block_hit_by_ctrl_c()
    assert is_interrupt(error.value) and is_interrupt(KeyboardInterrupt())
    assert not is_interrupt(RuntimeError("singular matrix"))
