"""A perceived run judged on the truth: how late and how lossy the view was, the
protective stops of a stale view, and the margin the filter added against the error it
really had (perception/observer.py)."""

from __future__ import annotations

import numpy as np

from lwa4_drake.common.runs import true_runs
from lwa4_drake.perception.observer import (
    AGE,
    CAPTURED,
    HORIZON,
    LARGEST_MARGIN,
    LOST,
    STALE,
)
from lwa4_drake.simulation.timeseries import TimeSeries


def distance_errors(series: TimeSeries, activation: float) -> tuple[np.ndarray, np.ndarray]:
    """(T, p) the control's distance error d_seen − d_true, and the pairs within the
    activation distance on the truth, where the filter's rows can hold (NaN elsewhere)."""
    error = series.perceived_distances - series.capsule_distances
    near = series.capsule_distances < activation
    return np.where(near, error, np.nan), near


def perception_metrics(series: TimeSeries, activation: float, dt: float) -> dict:
    """Frames, stale time and protective stops (each a run of stale samples after the first
    frame), the margin used against the error on the pairs within the activation distance."""
    log = series.perception
    stale = log[:, STALE] > 0.5
    seen = np.isfinite(log[:, AGE])
    stops = true_runs(stale & seen)
    error, near = distance_errors(series, activation)
    # an error that brings a link nearer than the control thinks is the one the margin covers
    closer = np.where(near, -error, np.nan)
    covered = closer[near] <= series.perception_margin[near]
    return {
        "frames_captured": int(log[-1, CAPTURED]) if log.size else 0,
        "frames_lost": int(log[-1, LOST]) if log.size else 0,
        "stale_time_s": float(stale.sum() * dt),
        "protective_stops": [{"start_s": float(series.t[i]), "duration_s": float((j - i) * dt)}
                             for i, j in stops],
        "largest_horizon_s": float(np.nanmax(np.where(seen, log[:, HORIZON], np.nan)))
        if seen.any() else None,
        "largest_underestimate_m": float(np.nanmax(closer)) if near.any() else None,
        "largest_margin_m": float(log[:, LARGEST_MARGIN].max()) if log.size else 0.0,
        "median_margin_near_m": float(np.median(series.perception_margin[near]))
        if near.any() else None,
        "margin_covered_fraction": float(covered.mean()) if near.any() else None,
    }
