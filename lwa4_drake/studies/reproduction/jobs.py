"""The reproduction's runs: every experiment of Section 6 as a Job (two obstacles, the
benchmark and its ablations, the sweeps, the drawbacks, their filtered twins)."""

from __future__ import annotations

import dataclasses

from lwa4_drake.studies.experiments import SWEEPS, Job
from lwa4_drake.studies.reproduction.safety import safety_jobs

#: Decay lengths λ (m) of the two-obstacle comparison, with v_m chosen so that every
#: variant starts with the same escape speed, 5·exp(−0.0717) ≈ 4.65, on the nearest pair.
TWO_OBSTACLE_DECAYS = {"1": (1.0, 5.0), "0.02": (0.02, 168.0)}
TWO_OBSTACLE_MODELS = ("line", "capsule")
TWO_OBSTACLE_OBJECTIVES = ("exponential", "reciprocal")
#: The report's sweeps: folder name -> (sweep, extra overrides, label). The escape sweep
#: runs under exact capsules and again under the paper's line model.
SWEEP_VARIANTS = {
    "escape": ("escape", (), "capsule model"),
    "escape_line": ("escape", ("avoidance.distance_model=line",), "the paper's line model"),
    "speed": ("speed", (), ""),
}
#: The benchmark again with the controller's model terms changed, to locate its tracking
#: error: folder -> (label, overrides); both runs otherwise identical to "benchmark".
BENCHMARK_ABLATIONS = {
    "benchmark_ablation/full_n": ("full N", ("control.nonlinear_terms=full",)),
    "benchmark_ablation/full_n_strict": ("full N + strict law", (
        "control.nonlinear_terms=full", "control.null_space=strict")),
}


def two_obstacle_folder(decay: str, model: str, objective: str) -> str:
    return f"two_obstacles/lambda_{decay}/{model}_{objective}"


def reproduction_jobs() -> list[Job]:
    jobs = [
        Job(two_obstacle_folder(name, model, objective), "two_obstacles",
            (f"avoidance.objective={objective}", f"avoidance.distance_model={model}",
             f"avoidance.decay_length={decay}", f"avoidance.escape_velocity={v_m}"))
        for name, (decay, v_m) in TWO_OBSTACLE_DECAYS.items()
        for model in TWO_OBSTACLE_MODELS
        for objective in TWO_OBSTACLE_OBJECTIVES
    ]
    jobs.append(Job("benchmark", "benchmark", replay=True))
    jobs += [Job(folder, "benchmark", overrides) for folder, (_, overrides) in
             BENCHMARK_ABLATIONS.items()]
    for name, (sweep, extra, _) in SWEEP_VARIANTS.items():
        jobs += [Job(f"sweep_{name}/{job.folder}", job.scenario, job.overrides + extra,
                     job.fit_duration, False, job.value) for job in SWEEPS[sweep].jobs()]
    jobs += [
        Job("drawback_perpendicular/in_plane", "drawback_perpendicular"),
        Job("drawback_perpendicular/off_plane", "drawback_perpendicular",
            ("obstacles=[{name: ob, position: [0.153, -0.03, 0.429], radius: 0.0}]",)),
        Job("drawback_extension/line", "drawback_extension"),
        Job("drawback_extension/capsule", "drawback_extension",
            ("avoidance.distance_model=capsule",)),
    ]
    jobs += safety_jobs(jobs)
    # REPORT.md draws its figures from the series: the members need none of their own,
    # but for the benchmark, whose folder is the showcase (its replay too).
    return [job if job.folder == "benchmark" else dataclasses.replace(job, figures=False)
            for job in jobs]
