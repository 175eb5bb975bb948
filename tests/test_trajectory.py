"""The C++ TrajectorySource's piecewise polynomial against the trapezoidal profile (Fig. 11)."""

from __future__ import annotations

import numpy as np
import pytest

from lwa4_drake.control.trajectory import (
    TrapezoidalProfile,
    desired_motion,
    trapezoidal_line,
)


def profile_motion(profile: TrapezoidalProfile, start, u, t) -> np.ndarray:
    s, s_dot, s_ddot = profile(t)
    return np.concatenate((start + s * u, s_dot * u, s_ddot * u))


@pytest.mark.parametrize("start_time", [0.0, 0.3])
def test_piecewise_polynomial_matches_the_profile_sample_for_sample(start_time, rng):
    for _ in range(30):
        start, displacement = rng.normal(size=3), rng.normal(size=3) * rng.choice([0.0, 0.3, 1.0])
        peak, acceleration = rng.uniform(0.05, 0.5), rng.uniform(0.1, 2.0)
        path = trapezoidal_line(start, displacement, peak, acceleration, start_time)
        length = float(np.linalg.norm(displacement))
        u = displacement / length if length else np.zeros(3)
        profile = TrapezoidalProfile(length, peak, acceleration, start_time)
        ticks = np.arange(0.0, start_time + profile.duration + 0.5, 0.001)
        breaks = np.array([start_time, start_time + profile.ramp_time,
                           start_time + profile.duration - profile.ramp_time,
                           start_time + profile.duration])
        times = np.concatenate((ticks, breaks if start_time == 0.0 else []))
        triangle = profile.reached_speed < peak
        for t in times:
            if (start_time or triangle) and np.abs(t - breaks).min() < 1e-12:
                continue  # rounding picks the side of a break (trapezoidal_line's docstring)
            np.testing.assert_allclose(desired_motion(path, t), profile_motion(
                profile, start, u, t), rtol=0, atol=1e-12)


def test_a_tick_on_the_cruise_end_cruises():
    """The benchmark's cruise ends at t = 2.5 s exactly, a control tick (1 ms)."""
    path = trapezoidal_line(np.zeros(3), [-0.6, 0.0, 0.0], 0.24, 0.3)
    assert 2500 * 0.001 == 2.5
    assert np.array_equal(desired_motion(path, 2.5)[6:], np.zeros(3))
    assert desired_motion(path, 2.5 + 1e-9)[6] == pytest.approx(0.3)  # decelerating in −x
