"""`lwa4-sim run`'s line: a meal is reported by its bite, margin, limits and contacts, never by
the task error of a path the spoon may leave; other scenes by the paper's measures."""

from lwa4_drake.results.summary import run_summary


def _serving(delivered: bool) -> dict:
    return {"status": "ok", "max_tracking_error_m": 0.128, "min_distance_m": 0.05,
            "min_clearance_margin_m": 0.0214, "within_limits": True,
            "max_joint_speed_ratio": 0.981,
            "person": {"serving": {"delivered": delivered, "delivered_at_s": 5.34 if delivered
                                   else None, "delivery_delay_s": 0.5 if delivered else None,
                                   "bite_time_budget_s": 15.0},
                       "contact_monitor": {"robot_approach_violations": 3, "contacts_by_cause": {
                           "robot-caused": 0, "person-caused, avoidable": 1,
                           "person-caused, unavoidable": 2}}}}


def test_a_meal_is_summarised_by_its_bite_margin_limits_and_contacts():
    line = run_summary("serve_still", _serving(True))
    assert line.startswith("serve_still: ok; bite delivered at 5.34 s (0.50 s late)")
    assert "least margin +21.4 mm" in line and "fastest joint at 0.98" in line
    assert "0 robot-caused / 1 avoidable / 2 unavoidable" in line
    assert "robot approach violations 3" in line and "tracking error" not in line
    missed = _serving(False) | {"within_limits": False}
    line = run_summary("serve_still", missed)
    assert "no bite within 15 s" in line and "NOT within the URDF's limits" in line


def test_other_scenes_keep_the_papers_measures():
    line = run_summary("benchmark", {"status": "ok", "max_tracking_error_m": 7.884e-3,
                                     "min_distance_m": 0.0213})
    assert line == "benchmark: ok; max tracking error 7.884 mm, min distance 21.300 mm"
