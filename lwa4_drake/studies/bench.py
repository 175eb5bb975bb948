"""`lwa4-sim bench`: speed, measured honestly.

* runtimes: each control.runtime (blocks, compiled) side by side. The benchmark scenario
  (paper settings, 1 kHz control, avoidance on) as `lwa4-sim run` builds it, against a
  reference run of the same plant, integrator, control period and duration driven by Drake's
  C++ InverseDynamicsController tracking the joint trajectory our run produced; both in this
  process, median of `repeats` runs after a warm-up. The controller's tick on states of the
  blocks' run (median, p99), and the real-time factors of the serving scene (every filter row
  on) without and with perception and of the Gen3's benchmark.
* tick: the blocks' per-tick cost (objective with its SceneGraph query, kinematics, the law;
  a fresh state each time) over those states, and its parts timed alone on the same states:
  the compiled dynamics (M, N), Drake's distance query, the compiled arithmetic, and the rest,
  which is the systems framework's dispatch and the Python glue.
* compile: the first-run compile time of the numba kernels (a fresh process
  with an empty cache, against one with the cache warm); never in the tick.
* scaling: the default runtime's tick with 1 ... 32 sphere obstacles near the arm, and the
  slope in µs per (link, obstacle) pair.
* safety filter: the SafetyFilter block alone with k clearance rows active; then with the
  joint limit rows and the path variable as the limits presets run it, on states of a run
  within the limits, and at the benchmark's stiff clearance gains (a stress case).
* sweep: `sweep escape` (all its values) with one process against all cores.
* planning: the posture plan's wall time (simulation/posture_plan.py) on the first scenes of
  the static campaign's seed 0, as `plan+safety+limits` makes it before its run: median and
  worst, beside the tick it then runs at.
"""

from __future__ import annotations

import os
import platform
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.controllers import InverseDynamicsController
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, TrajectorySource, ZeroOrderHold
from pydrake.trajectories import PiecewisePolynomial

from lwa4_drake.control.law.system import model_vector
from lwa4_drake.control.objective.kernels import CLEARANCE_FIELDS
from lwa4_drake.control.safety.system import SafetyFilter
from lwa4_drake.control.trajectory import desired_motion
from lwa4_drake.geometry.critical_points import PairQuery
from lwa4_drake.robot.info import drake_version
from lwa4_drake.robot.kinematics import ChainKinematics
from lwa4_drake.simulation.diagram import (
    build_diagram,
    controller_settings,
    line_displacement,
    safety_settings,
)
from lwa4_drake.simulation.posture_plan import plan_along_path
from lwa4_drake.simulation.scenario import (
    Runtime,
    Scenario,
    load_scenario,
    scenario_from_document,
)
from lwa4_drake.simulation.scenario.presets import preset_overrides
from lwa4_drake.simulation.scene import add_scene
from lwa4_drake.simulation.simulate import simulate
from lwa4_drake.simulation.stepping import simulator_config
from lwa4_drake.simulation.timeseries import TimeSeries
from lwa4_drake.studies.campaign.methods import METHODS
from lwa4_drake.studies.campaign.scenes import scene_document, scene_name, tip_at_q0
from lwa4_drake.studies.experiments import SWEEPS, run_sweep

OBSTACLE_COUNTS = (1, 2, 4, 8, 16, 32)


def _wall_time(run: Callable[[], object]) -> float:
    start = time.perf_counter()
    run()
    return time.perf_counter() - start


def _interleaved_times(runs: dict[str, Callable[[], object]], repeats: int
                       ) -> dict[str, list[float]]:
    """Each run's wall times (s), after a warm-up of each: a round runs every one once, so
    that a slow stretch of a shared machine lands on all of them alike."""
    for run in runs.values():
        run()
    times: dict[str, list[float]] = {name: [] for name in runs}
    for _ in range(repeats):
        for name, run in runs.items():
            times[name].append(_wall_time(run))
    return times


def reference_run(scenario: Scenario, series: TimeSeries) -> Callable[[], np.ndarray]:
    """Same plant, integrator, period and duration; Drake's C++ IDC tracks our q(t).

    The returned function runs it and returns the logged joint positions (T, n)."""
    builder = DiagramBuilder()
    scene = add_scene(builder, scenario)
    plant = scene.plant
    desired = PiecewisePolynomial.FirstOrderHold(series.t, np.vstack([series.q.T, series.qdot.T]))
    source = builder.AddSystem(TrajectorySource(desired))
    n = plant.num_velocities()
    gains = scenario.control.gains
    idc = builder.AddSystem(InverseDynamicsController(
        plant, np.full(n, gains.kp), np.zeros(n), np.full(n, gains.kv), False))
    hold = builder.AddSystem(ZeroOrderHold(scenario.control.period, n))
    builder.Connect(plant.get_state_output_port(scene.model), idc.get_input_port_estimated_state())
    builder.Connect(source.get_output_port(), idc.get_input_port_desired_state())
    builder.Connect(idc.get_output_port_control(), hold.get_input_port())
    builder.Connect(hold.get_output_port(), plant.get_actuation_input_port(scene.model))
    logger = LogVectorOutput(plant.get_state_output_port(scene.model), builder,
                             scenario.log_period)
    diagram = builder.Build()

    def run() -> np.ndarray:
        simulator = Simulator(diagram)
        ApplySimulatorConfig(simulator_config(scenario), simulator)
        context = simulator.get_mutable_context()
        plant.SetPositions(plant.GetMyContextFromRoot(context), series.q[0])
        simulator.AdvanceTo(scenario.duration)
        return logger.FindLog(context).data()[:n].T

    return run


def benchmark_speed(scenario: Scenario, repeats: int) -> tuple[dict, TimeSeries]:
    """Our run against the C++ IDC reference, interleaved: the medians, and the median of the
    rounds' ratios."""
    series = simulate(scenario)
    times = _interleaved_times({"ours": lambda: simulate(scenario),
                                "reference": reference_run(scenario, series)}, repeats)
    ours, reference = float(np.median(times["ours"])), float(np.median(times["reference"]))
    return {
        "scenario": scenario.name,
        "sim_time_s": scenario.duration,
        "control_period_s": scenario.control.period,
        "repeats": repeats,
        "wall_time_s": ours,
        "real_time_factor": scenario.duration / ours,
        "reference_wall_time_s": reference,
        "reference": "Drake C++ InverseDynamicsController tracking our q(t), same plant, "
                     "RK3 step, zero-order hold and duration",
        "ratio_to_cpp_idc": float(np.median(np.divide(times["ours"], times["reference"]))),
    }, series


def _stats(samples: list[float]) -> dict:
    us = 1e6 * np.asarray(samples)
    return {"median_us": float(np.median(us)), "p99_us": float(np.percentile(us, 99))}


def tick_cost(scenario: Scenario, states: np.ndarray, times: np.ndarray,
              parts_too: bool = True) -> dict:
    """The whole tick (a loop of its own), then its parts (the blocks runtime's), on the given
    (q, q̇) states."""
    if parts_too and scenario.control.runtime != Runtime.BLOCKS.value:
        raise ValueError("the tick's parts are the blocks': set control.runtime=blocks")
    diagram, h = build_diagram(scenario)
    root = diagram.CreateDefaultContext()
    plant = h.plant
    plant_context = plant.GetMyContextFromRoot(root)
    controller_context = h.controller.GetMyContextFromRoot(root)
    objective_context = h.objective.GetMyContextFromRoot(root)
    h.objective.set_gain(objective_context, scenario.avoidance.escape_velocity)
    torque = h.controller.GetOutputPort("torque")
    ticks = []
    for t, state in zip(times, states, strict=True):
        root.SetTime(t)
        plant.SetPositionsAndVelocities(plant_context, state)
        start = time.perf_counter()
        torque.Eval(controller_context)
        ticks.append(time.perf_counter() - start)
    if not parts_too:
        return {"tick": _stats(ticks)}

    objective, controller = h.objective, h.controller
    query = PairQuery(h.pair_table)
    parts: dict[str, list[float]] = {k: [] for k in (
        "compiled_dynamics", "drake_distance_query", "compiled_arithmetic")}

    def timed(name: str, fn: Callable):
        start = time.perf_counter()
        result = fn()
        parts[name].append(time.perf_counter() - start)
        return result

    for t, state in zip(times, states, strict=True):
        root.SetTime(t)
        plant.SetPositionsAndVelocities(plant_context, state)

        M, N = timed("compiled_dynamics", lambda: controller.model_terms(state)[:2])
        query_object = objective.query_port.Eval(objective_context)
        distance = timed("drake_distance_query", lambda: query(query_object))
        motion = desired_motion(h.desired_path, t)

        def arithmetic():
            vector, _ = objective.arithmetic(state, distance, scenario.avoidance.escape_velocity,
                                            h.pair_table.obstacle_motion())
            return controller.arithmetic(state, M, N, motion, vector)

        timed("compiled_arithmetic", arithmetic)
    result = {"tick": _stats(ticks)} | {name: _stats(v) for name, v in parts.items()}
    result["dispatch_and_glue"] = {key: result["tick"][key] - sum(
        result[name][key] for name in parts) for key in ("median_us", "p99_us")}
    return result


def compile_time() -> dict:
    """Seconds for a fresh process to import the package and run a 2-step scenario, with an
    empty numba cache (first run: compiles) and again with that cache warm."""
    code = ("import time; t = time.perf_counter(); from lwa4_drake.simulation.scenario import load_scenario;"
            "from lwa4_drake.simulation.simulate import simulate;"
            "simulate(load_scenario('benchmark', ['duration=0.002']));"
            "print(time.perf_counter() - t)")
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        cold, warm = (float(subprocess.run([sys.executable, "-c", code], env=env, check=True,
                                           capture_output=True, text=True).stdout)
                      for _ in range(2))
    return {"cold_s": cold, "warm_s": warm, "compile_s": cold - warm}


#: The filter with the arm's limits as hard rows and the path variable, as the preset
#: `limits` runs it (its soft clearance gains), and the same at the benchmark's own stiff
#: gains: a stress case in which most ticks end in stage 4.
LIMITS_FILTER = preset_overrides("limits")
LIMITS_FILTER_STIFF = ("safety.joint_limits=true", "trajectory.time_scaling=true")


def safety_filter_cost(states: np.ndarray, active_rows=(1, 4, 8, 16), samples: int = 300,
                       overrides: tuple[str, ...] = ()) -> dict:
    """The SafetyFilter block's tick with k clearance rows all active (pairs just inside the
    clearance and approaching), on benchmark states; median and p99 per k. Its inputs are
    fixed, as the controller and the objective would give them (a scaled path: mid-way at
    cruise speed)."""
    scenario = load_scenario("benchmark", ["safety.enabled=true", *overrides])
    builder = DiagramBuilder()
    plant = add_scene(builder, scenario).plant
    chain = ChainKinematics(plant, plant.GetFrameByName(scenario.arm.tool_frame))
    scratch = plant.CreateDefaultContext()
    rng = np.random.default_rng(11)
    n, result = plant.num_velocities(), {}
    for k in active_rows:
        block = SafetyFilter(n, k, controller_settings(scenario),
                             safety_settings(scenario, plant))
        context = block.CreateDefaultContext()
        if block.path_port is not None:
            block.path_port.FixValue(context, [0.3, 0.24, 0.0, 0.6, -1.0, 0.0, 0.0, 0.3])
        rows = rng.normal(size=(k, n)) * (np.arange(n) < rng.integers(3, n + 1, (k, 1)))
        block.clearance_port.FixValue(context, np.concatenate((
            np.full(k, 0.008), np.full(k, -0.05), rows.ravel(),
            np.zeros((CLEARANCE_FIELDS - 2) * k))))
        block.torque_port.FixValue(context, np.zeros(n))
        block.acceleration_port.FixValue(context, np.zeros(n))
        times = []
        for state in states[:samples]:
            plant.SetPositionsAndVelocities(scratch, state)
            block.model_port.FixValue(context, model_vector(
                plant.CalcMassMatrix(scratch), plant.CalcBiasTerm(scratch),
                chain(state[:n], state[n:]).J))
            block.state_port.FixValue(context, state)
            start = time.perf_counter()
            block.GetOutputPort("torque").Eval(context)
            times.append(time.perf_counter() - start)
        result[str(k)] = _stats(times)
    return result


def obstacles_near_the_arm(count: int, rng: np.random.Generator) -> list[str]:
    """--set override placing `count` spheres of radius 0.02 m around the upper arm."""
    centres = rng.uniform([-0.3, -0.3, 0.3], [0.4, 0.3, 0.9], size=(count, 3))
    items = ", ".join(f"{{name: ob{i}, position: [{x:.4f}, {y:.4f}, {z:.4f}], radius: 0.02}}"
                      for i, (x, y, z) in enumerate(centres))
    return [f"obstacles=[{items}]"]


def scaling(scenario_name: str, states: np.ndarray, times: np.ndarray, rounds: int = 3) -> dict:
    """Tick cost per obstacle count: the best of `rounds` interleaved rounds, so that a
    noisy stretch of the machine does not land on one count alone."""
    rng = np.random.default_rng(7)
    scenarios = {count: load_scenario(scenario_name, obstacles_near_the_arm(count, rng))
                 for count in OBSTACLE_COUNTS}
    best: dict[int, dict] = {}
    for _ in range(rounds):
        for count, scenario in scenarios.items():
            cost = tick_cost(scenario, states, times, parts_too=False)["tick"]
            if count not in best or cost["median_us"] < best[count]["median_us"]:
                best[count] = cost
    rows = [{"obstacles": count, "pairs": 4 * count, **best[count]} for count in OBSTACLE_COUNTS]
    pairs = np.array([r["pairs"] for r in rows], dtype=float)
    slope = np.polyfit(pairs, [r["median_us"] for r in rows], 1)[0]
    return {"rows": rows, "slope_us_per_pair": float(slope)}


def sweep_speedup(values: tuple[float, ...]) -> dict:
    times = {}
    cores = os.cpu_count() or 1
    for jobs in sorted({1, cores}):
        with tempfile.TemporaryDirectory() as out:
            start = time.perf_counter()
            run_sweep("escape", Path(out), values, jobs)
            times[jobs] = time.perf_counter() - start
    return {"values": list(values), "wall_time_by_jobs_s": {str(k): v for k, v in times.items()},
            "cores": cores, "speedup": times[1] / times[cores]}


def scenes_speed(scenes: dict[str, tuple[str, tuple[str, ...]]], repeats: int) -> dict:
    """For each key's (shipped scene, overrides): the wall time of a whole run over the
    simulated time it covers (the allowed delay included), the runs interleaved round by
    round."""
    scenarios = {key: load_scenario(name, list(overrides))
                 for key, (name, overrides) in scenes.items()}
    pairs = {key: build_diagram(scenario)[1].pair_table.num_pairs
             for key, scenario in scenarios.items()}
    times = _interleaved_times({key: lambda s=scenario: simulate(s)
                                for key, scenario in scenarios.items()}, repeats)
    rows = {}
    for key, scenario in scenarios.items():
        wall = float(np.median(times[key]))
        rows[key] = {"scenario": scenes[key][0], "robot": scenario.robot, "pairs": pairs[key],
                     "sim_time_s": scenario.run_duration, "wall_time_s": wall,
                     "real_time_factor": scenario.run_duration / wall}
    return rows


#: Static campaign scenes (seed 0) whose posture plan the bench times, and the preset.
PLAN_SCENES = 10
PLAN_METHOD = "plan+safety+limits"


def planning_time(scenes: int = PLAN_SCENES) -> dict:
    """The posture plan's wall time on the first `scenes` static campaign scenes of seed 0
    (median and worst, s), how many plans are complete, and the tick of the first scene's run
    with it (µs: its wall time over the control steps)."""
    def scene(index: int) -> Scenario:
        return scenario_from_document(scene_document(0, index), scene_name(index),
                                      list(METHODS[PLAN_METHOD]))

    times, complete = [], 0
    for index in range(scenes):
        scenario = scene(index)
        tip0 = tip_at_q0(scenario)
        start = time.perf_counter()
        plan = plan_along_path(scenario, tip0, line_displacement(scenario, tip0))
        times.append(time.perf_counter() - start)
        complete += plan.complete
    first = scene(0)
    start = time.perf_counter()
    simulate(first)
    tick = (time.perf_counter() - start) / (first.run_duration / first.control.period) * 1e6
    return {"method": PLAN_METHOD, "scenes": scenes, "complete": complete,
            "median_s": float(np.median(times)), "worst_s": float(np.max(times)),
            "run_tick_us": tick}


#: The scenes the runtimes are compared on: the serving scene with every filter row on,
#: without and with perception, and the Gen3's benchmark; each run this many times.
RUNTIME_SCENES = {"serving": ("serve_raise_hand", ()),
                  "serving_perceived": ("serve_raise_hand", ("perception.enabled=true",)),
                  "second_arm": ("gen3_benchmark", ())}
SCENE_REPEATS = 2


def runtimes_speed(repeats: int, states: np.ndarray, times: np.ndarray) -> dict:
    """Each control.runtime's figures: the benchmark against the C++ IDC, its tick on the
    given states, the serving scene without and with perception and the Gen3 benchmark, the
    scenes interleaved across the runtimes."""
    rows = {}
    for runtime in Runtime:
        scenario = load_scenario("benchmark", [f"control.runtime={runtime.value}"])
        rows[runtime.value] = {
            "benchmark": benchmark_speed(scenario, repeats)[0],
            "tick": tick_cost(scenario, states, times, parts_too=False)["tick"]}
    scenes = {(runtime.value, key): (name, (f"control.runtime={runtime.value}", *extra))
              for key, (name, extra) in RUNTIME_SCENES.items() for runtime in Runtime}
    for (runtime, key), row in scenes_speed(scenes, SCENE_REPEATS).items():
        rows[runtime][key] = row
    return rows


def cpu_model() -> str:
    """The CPU's model name (/proc/cpuinfo, as `lscpu` gives it), else the platform's."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def run_bench(repeats: int = 5, tick_samples: int = 2000,
              sweep_values: tuple[float, ...] = SWEEPS["escape"].values) -> dict:
    scenario = load_scenario("benchmark", ["control.runtime=blocks"])  # the parts are blocks
    series = simulate(scenario)
    pick = np.linspace(0, series.t.size - 1, tick_samples).astype(int)
    states, times = np.hstack([series.q, series.qdot])[pick], series.t[pick]
    # the limit rows on states a run within the limits reaches: the benchmark's own run
    # drives joints past their speeds, which a limited run never sees
    limited = simulate(load_scenario("benchmark", list(LIMITS_FILTER)))
    limited_states = np.hstack([limited.q, limited.qdot])[
        np.linspace(0, limited.t.size - 1, tick_samples).astype(int)]
    return {
        "machine": {"cpu_count": os.cpu_count(), "cpu": cpu_model(),
                    "python": platform.python_version(), "drake": drake_version()},
        "runtimes": runtimes_speed(repeats, states, times),
        "tick": tick_cost(scenario, states, times),
        "compile": compile_time(),
        "safety_filter": safety_filter_cost(states),
        "safety_filter_limits": safety_filter_cost(limited_states, overrides=LIMITS_FILTER),
        "safety_filter_limits_stiff": safety_filter_cost(limited_states,
                                                         overrides=LIMITS_FILTER_STIFF),
        "scaling": scaling("benchmark", states[::4], times[::4]),
        "sweep": sweep_speedup(sweep_values),
        "planning": planning_time(),
    }


def format_bench(result: dict) -> str:
    tick, s, sw = result["tick"], result["scaling"], result["sweep"]
    lines = []
    if "machine" in result:
        lines.append(f"machine: {result['machine']['cpu']}, {result['machine']['cpu_count']} "
                     "cores")
    first = next(iter(result["runtimes"].values()))
    b, serving = first["benchmark"], first["serving"]
    lines += [
        f"the runtimes (control.runtime): the benchmark scenario ({b['sim_time_s']:g} s "
        f"simulated, {1e3 * b['control_period_s']:g} ms control, median of {b['repeats']}) "
        "against the C++ IDC reference run beside it, its tick (µs), and real-time factors "
        f"of {serving['scenario']} ({serving['sim_time_s']:g} s, every filter row on), without "
        "and with perception, and of gen3_benchmark:",
        f"  {'':9s} {'ours':>8s} {'C++ IDC':>8s} {'ratio':>6s} {'tick':>6s} {'p99':>6s} "
        f"{'serving':>8s} {'seen':>6s} {'gen3':>6s}"]
    for name, r in result["runtimes"].items():
        b = r["benchmark"]
        lines.append(
            f"  {name:9s} {b['wall_time_s']:7.3f}s {b['reference_wall_time_s']:7.3f}s "
            f"{b['ratio_to_cpp_idc']:6.2f} {r['tick']['median_us']:6.1f} "
            f"{r['tick']['p99_us']:6.1f} {r['serving']['real_time_factor']:8.2f} "
            f"{r['serving_perceived']['real_time_factor']:6.2f} "
            f"{r['second_arm']['real_time_factor']:6.2f}")
    lines.append("the blocks' controller tick and its parts (µs):  median      p99")
    lines += [f"  {name:26s} {v['median_us']:9.1f} {v['p99_us']:8.1f}" for name, v in tick.items()]
    if "compile" in result:
        c = result["compile"]
        lines.append(f"first-run compile of the kernels {c['compile_s']:.1f} s (fresh process: "
                     f"{c['cold_s']:.1f} s with an empty cache, {c['warm_s']:.1f} s warm)")
    for key, title in (
            ("safety_filter", "safety filter block, k clearance rows active (µs):"),
            ("safety_filter_limits", "the same with the joint limit rows and the path variable, "
                                     "as the limits presets run it (µs, ratio to the above):"),
            ("safety_filter_limits_stiff", "the same at the benchmark's stiff clearance gains "
                                           "(stress case, mostly stage 4; µs, ratio):")):
        if key in result:
            lines.append(title)
            for k, v in result[key].items():
                plain = result.get("safety_filter", {}).get(k) if key != "safety_filter" \
                    else None
                ratio = f" {v['median_us'] / plain['median_us']:6.2f}x" if plain else ""
                lines.append(f"  {k:>3s} rows {v['median_us']:22.1f} {v['p99_us']:8.1f}{ratio}")
    lines.append("scaling with obstacles (tick µs):")
    lines += [f"  {r['obstacles']:3d} obstacles ({r['pairs']:3d} pairs) {r['median_us']:9.1f} "
              f"{r['p99_us']:8.1f}" for r in s["rows"]]
    lines.append(f"  slope {s['slope_us_per_pair']:.2f} µs per (link, obstacle) pair")
    if "planning" in result:
        p = result["planning"]
        lines.append(f"posture plan ({p['method']}, static scenes 0-{p['scenes'] - 1} of seed 0, "
                     f"{p['complete']} complete): median {p['median_s']:.2f} s, worst "
                     f"{p['worst_s']:.2f} s a scene; the run's tick {p['run_tick_us']:.0f} µs")
    lines.append("sweep escape " + ", ".join(f"jobs={k}: {v:.1f} s"
                                             for k, v in sw["wall_time_by_jobs_s"].items())
                 + f"; speed-up {sw['speedup']:.2f}")
    return "\n".join(lines)
