"""Property-based: random scenarios end in ok, collided or diverged with finite numbers,
or in a clear validation error - never a crash.

Ranges (documented in README, Troubleshooting): obstacle centres in the box
[-0.6, 0.6] x [-0.6, 0.6] x [0, 1.1] m, radii 0-0.1 m; gains kp, kv, kn in
[1, 400]; v_m in [0, 30]; peak speed 0.01-0.6 m/s; acceleration 0.05-2 m/s²;
any of the four objectives and both distance models.
"""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lwa4_drake.metrics import compute_metrics
from lwa4_drake.robot import default_joint_limits
from lwa4_drake.scenario import ScenarioError, scenario_from_document
from lwa4_drake.simulate import simulate

coordinate = st.floats(-0.6, 0.6, allow_nan=False)
obstacle = st.fixed_dictionaries({
    "position": st.tuples(coordinate, coordinate, st.floats(0.0, 1.1)).map(list),
    "radius": st.floats(0.0, 0.1),
})
gain = st.floats(1.0, 400.0)

scenarios = st.fixed_dictionaries({
    "obstacles": st.lists(obstacle, min_size=0, max_size=3),
    "gains": st.fixed_dictionaries({"kp": gain, "kv": gain, "kn": gain}),
    "escape_velocity": st.floats(0.0, 30.0),
    "peak_speed": st.floats(0.01, 0.6),
    "acceleration": st.floats(0.05, 2.0),
    "direction": st.tuples(coordinate, coordinate, coordinate).map(list),
    "objective": st.sampled_from(["exponential", "reciprocal", "distance_sum",
                                  "distance_squared"]),
    "model": st.sampled_from(["capsule", "line"]),
})


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenarios)
def test_random_scenarios_end_cleanly(draw):
    document = {
        "name": "property",
        "duration": 0.25,
        "obstacles": [dict(o, name=f"ob{i}") for i, o in enumerate(draw["obstacles"])],
        "trajectory": {"displacement": draw["direction"], "peak_speed": draw["peak_speed"],
                       "acceleration": draw["acceleration"]},
        "control": {"gains": draw["gains"]},
        "avoidance": {"objective": draw["objective"], "distance_model": draw["model"],
                      "escape_velocity": draw["escape_velocity"]},
    }
    try:
        scenario = scenario_from_document(document, "property")
    except ScenarioError as error:
        assert "\n" not in str(error)
        return
    series = simulate(scenario)
    metrics = compute_metrics(series, scenario, default_joint_limits())
    assert metrics["status"] in ("ok", "collided", "diverged"), metrics["message"]
    for name in ("t", "q", "qdot", "torque", "task_error", "g", "distances"):
        assert np.isfinite(getattr(series, name)).all(), name
