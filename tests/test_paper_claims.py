"""Section 6 end to end: the paper's reported behaviour, as our model shows it.

All runs of this module go through one parallel batch (lwa4_drake.studies.experiments),
shortened where the claim is decided early. Where our model differs from the
paper, the test asserts what the model shows and says why (see REPORT.md).
"""

from __future__ import annotations

import numpy as np
import pytest

from lwa4_drake.results.figures import link_two_distance
from lwa4_drake.results.run_folder import load_metrics, load_series
from lwa4_drake.studies.experiments import Job, run_jobs
from lwa4_drake.studies.reproduction.claims import (
    BALANCED_MARGIN_M,
    CLOSER_FACTOR,
    balance_gap,
    final_gap,
)


def two_obstacles(model, objective, decay, v_m, duration=6.0):
    return Job(f"two_{model}_{objective}_{decay:g}", "two_obstacles",
               (f"avoidance.distance_model={model}", f"avoidance.objective={objective}",
                f"avoidance.decay_length={decay}", f"avoidance.escape_velocity={v_m}",
                f"duration={duration}"))


JOBS = [
    two_obstacles("line", "exponential", 0.02, 168.0),
    two_obstacles("line", "reciprocal", 0.02, 168.0),
    two_obstacles("line", "exponential", 1.0, 5.0),
    two_obstacles("line", "reciprocal", 1.0, 5.0),
    two_obstacles("capsule", "exponential", 0.02, 168.0),
    two_obstacles("capsule", "reciprocal", 0.02, 168.0),
    Job("benchmark", "benchmark"),
    Job("benchmark_full_n_strict", "benchmark",
        ("control.nonlinear_terms=full", "control.null_space=strict", "duration=4.5")),
    *[Job(f"escape_{v:g}", "escape_sweep", (f"avoidance.escape_velocity={v}", "duration=2.5"),
          value=v) for v in (0.1, 5.0, 12.0, 15.0, 20.0)],
    *[Job(f"speed_{v:g}", "speed_sweep", (f"trajectory.peak_speed={v}",), fit_duration=True,
          value=v) for v in (0.06, 0.24, 0.48)],
    Job("perpendicular", "drawback_perpendicular", ("duration=7.5",)),
    Job("extension_line", "drawback_extension", ("duration=2.0",)),
    Job("extension_capsule", "drawback_extension",
        ("duration=2.0", "avoidance.distance_model=capsule")),
]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    batch = run_jobs(JOBS, out, workers=2)
    failed = {r["folder"]: r.get("error") for r in batch.ordered_rows() if r["status"] == "error"}
    assert not failed, failed

    class Runs:
        def series(self, name):
            return load_series(out / name)

        def metrics(self, name):
            return load_metrics(out / name)

    return Runs()


from lwa4_drake.studies.reproduction.claims import link_two_pair as pair  # noqa: E402


@pytest.mark.parametrize("model, expected", [("line", (71.66, 78.43)),
                                             ("capsule", (71.83, 78.43))])
def test_two_obstacles_initial_distances_and_held_tip(runs, model, expected):
    for objective in ("exponential", "reciprocal"):
        name = f"two_{model}_{objective}_0.02"
        s = runs.series(name)
        assert 1e3 * pair(s, "link2/ob1")[0] == pytest.approx(expected[0], abs=0.05)
        assert 1e3 * pair(s, "link2/ob2")[0] == pytest.approx(expected[1], abs=0.05)
        assert runs.metrics(name)["max_tracking_error_m"] < 1e-4  # tip within 0.1 mm


def assert_balanced_against_reciprocal(exp, rec):
    """The margins of Figs 9-10 (as in REPORT.md): the exponential run keeps
    |do1 − do2| under 30 mm throughout; the reciprocal run ends with link two
    closer to ob2 than the exponential's, and do1 − do2 at least 1.5 times the
    exponential's."""
    assert balance_gap(exp) < BALANCED_MARGIN_M
    assert pair(rec, "link2/ob2")[-1] < pair(exp, "link2/ob2")[-1]
    assert final_gap(rec) > CLOSER_FACTOR * final_gap(exp) > 0


def test_exponential_balances_and_reciprocal_drifts_to_ob2_short_decay(runs):
    """Figs 9-10 under the line model, λ = 0.02 m, both starting at the same escape speed."""
    exp, rec = runs.series("two_line_exponential_0.02"), runs.series("two_line_reciprocal_0.02")
    assert_balanced_against_reciprocal(exp, rec)
    start = [runs.metrics(n)["objective_gain"] for n in ("two_line_exponential_0.02",
                                                         "two_line_reciprocal_0.02")]
    d0 = pair(exp, "link2/ob1")[0]
    assert start[1] / d0**2 == pytest.approx(start[0] * np.exp(-d0 / 0.02), rel=1e-9)


def test_with_unit_decay_the_exponential_acts_like_the_distance_sum(runs):
    """λ = 1 m (eq. 18 with d in metres): weights differ < 1 % at 72-78 mm, so ob1's
    longer lever wins and link two is pushed onto ob2 - the paper's claim fails here."""
    exp, rec = runs.series("two_line_exponential_1"), runs.series("two_line_reciprocal_1")
    assert balance_gap(exp) > 2 * BALANCED_MARGIN_M
    assert pair(exp, "link2/ob2")[-1] < pair(rec, "link2/ob2")[-1] - 0.01


def test_capsule_model_keeps_the_short_decay_conclusion(runs):
    assert_balanced_against_reciprocal(runs.series("two_capsule_exponential_0.02"),
                                       runs.series("two_capsule_reciprocal_0.02"))


def test_benchmark_avoids_the_obstacle_with_bounded_null_space_error(runs):
    m, s = runs.metrics("benchmark"), runs.series("benchmark")
    assert m["status"] == "ok" and not m["collided"]
    assert m["min_capsule_distance_m"] > 0.05  # v_m = 20 keeps every link clear
    eN = np.linalg.norm(s.null_space_error, axis=1)
    assert eN.max() < 5.0 and eN[s.t > 4].max() < 0.5  # bounded, and settling
    # The paper: < 0.2 mm after 4 s. Ours, with gravity-only N and our inertia
    # estimates, is about 1 mm (REPORT.md says why); hold it to 2 mm.
    assert m["max_tracking_error_after_4s_m"] < 2e-3
    final = np.linalg.norm(s.task_error[-1])
    assert final < m["max_tracking_error_m"] / 5  # the error decays as the motion ends
    assert m["tracking_settling_time_s"] is not None  # ... below 0.2 mm before the end


def test_benchmark_error_after_4s_comes_from_the_paper_law_and_gravity_only_n(runs):
    """The same run with full N and the strict law: the self-motion no longer reaches the
    task (J θ̈_N = 0, exact model), so the error stays at the integrator's level."""
    paper = runs.metrics("benchmark")["max_tracking_error_after_4s_m"]
    exact = runs.metrics("benchmark_full_n_strict")
    assert exact["max_tracking_error_m"] < 1e-4
    assert exact["max_tracking_error_after_4s_m"] < min(2e-5, paper / 20)


def test_escape_sweep_small_v_m_nearly_collide_and_20_keeps_clear(runs):
    minima = {}
    for v in (0.1, 5.0, 20.0):
        s = runs.series(f"escape_{v:g}")
        d = link_two_distance(s)
        minima[v] = d.min()
        if v < 5.1:
            # Almost collides near t = 1 s: the link passes the vertical, 60 mm from X_O,
            # i.e. 60 - 40 = 20 mm, which joint 1 cannot change (drawback 1).
            assert abs(s.t[d.argmin()] - 1.0) < 0.3
            assert d.min() < 0.021
    assert minima[0.1] == pytest.approx(0.020, abs=5e-4)  # v_m = 0.1: no penetration
    assert minima[20.0] > 0.05


def test_escape_sweep_unfinished_escape_is_worse_than_none(runs):
    """Just below the critical v_m (capsules: 12) joint 1 turns part of the way before link
    two arrives; the link passes later and tilted and enters the obstacle, where v_m = 5
    stays at the 20 mm floor and v_m = 15 clears it (REPORT.md, Fig. 16)."""
    minimum = {v: link_two_distance(runs.series(f"escape_{v:g}")).min() for v in (5, 12, 15)}
    assert minimum[12] < 0.0 < 0.015 < minimum[5]
    assert minimum[15] > 0.05


def test_faster_task_comes_closer(runs):
    minima = [link_two_distance(runs.series(f"speed_{v:g}")).min() for v in (0.06, 0.24, 0.48)]
    assert np.all(np.diff(minima) <= 5e-4)
    assert minima[0] > minima[2] + 0.01


def test_drawback_perpendicular_joint_one_never_reacts(runs):
    s, m = runs.series("perpendicular"), runs.metrics("perpendicular")
    assert np.abs(s.q[:, 0]).max() < 1e-9
    assert m["collided"] and m["min_capsule_distance_m"] < -0.01
    assert m["max_tracking_error_m"] < 1e-3


def test_drawback_extension_line_reacts_capsule_does_not(runs):
    line, capsule = runs.series("extension_line"), runs.series("extension_capsule")
    assert np.abs(line.q - line.q[0]).max() > np.radians(1.0)
    assert np.abs(capsule.q - capsule.q[0]).max() < 1e-9
    assert line.distances[0, 0] == pytest.approx(0.03, abs=1e-3)
    assert capsule.distances[0, 0] > 0.1
