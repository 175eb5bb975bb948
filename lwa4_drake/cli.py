"""`lwa4-sim`: the command-line front. No logic lives here; it calls the library.

Errors a user can cause (a bad scenario file, a bad --set, a missing file)
print one line on stderr and exit with status 2; a run that diverges or fails
exits with status 1 after writing what it computed.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from lwa4_drake.common.errors import ScenarioError, one_line
from lwa4_drake.common.threads import one_blas_thread

EXIT_USAGE = 2
EXIT_RUN_FAILED = 1


def _info(args) -> int:
    from lwa4_drake.robot.info import robot_info

    if args.robot and args.scenario:
        raise ScenarioError("give a scenario or --robot, not both")
    if args.scenario:
        from lwa4_drake.simulation.scenario import load_scenario

        name = load_scenario(args.scenario, []).robot
    else:
        name = args.robot or "lwa4"
    try:
        print(robot_info(name))
    except ValueError as error:  # an unknown robot, or a robot file that does not fit
        raise ScenarioError(str(error)) from None
    return 0


class ProgressBar:
    """A one-line progress bar on stderr, shown once a run has taken a second."""

    def __init__(self, label: str, width: int = 30) -> None:
        self.label, self.width = label, width
        self.start = time.perf_counter()
        self.last = 0.0

    def __call__(self, sim_time: float, duration: float) -> None:
        now = time.perf_counter()
        if now - self.start < 1.0 or now - self.last < 0.2:
            return
        self.last = now
        done = int(self.width * min(sim_time / duration, 1.0)) if duration > 0 else self.width
        bar = "#" * done + "." * (self.width - done)
        print(f"\r{self.label} [{bar}] {sim_time:6.2f}/{duration:.2f} s", end="", file=sys.stderr,
              flush=True)

    def close(self) -> None:
        if self.last:
            print(file=sys.stderr)


def _run(args) -> int:
    from lwa4_drake.results.run_folder import run_to_folder
    from lwa4_drake.results.summary import run_summary
    from lwa4_drake.simulation.scenario import load_scenario

    scenario = load_scenario(args.scenario, args.set, args.preset)
    out = Path(args.out or f"runs/{scenario.name}")
    progress = ProgressBar(scenario.name)
    try:
        if args.over_lcm:
            from lwa4_drake.hardware.over_lcm import run_over_lcm

            metrics = run_over_lcm(scenario, out, args.lockstep, args.netns,
                                   replay=not args.no_replay, force=args.force)
        else:
            if args.lockstep or args.netns:
                raise ScenarioError("--lockstep and --netns go with --over-lcm")
            metrics = run_to_folder(scenario, out, replay=not args.no_replay,
                                    progress=progress, force=args.force)
    finally:
        progress.close()
    print(f"{run_summary(scenario.name, metrics)}; wrote {out}/")
    if metrics["status"] == "interrupted":
        print(f"lwa4-sim: {metrics['message']}; wrote what was computed", file=sys.stderr)
        return 130
    if metrics["status"] in ("diverged", "failed", "stopped"):
        print(f"lwa4-sim: run {metrics['status']}: {metrics['message']}", file=sys.stderr)
        return EXIT_RUN_FAILED
    return 0


def _station(args) -> int:
    from lwa4_drake.hardware.station import station_process
    from lwa4_drake.simulation.scenario import load_scenario

    log = station_process(load_scenario(args.scenario, args.set), args.url, args.suffix,
                          args.lockstep, Path(args.log))
    stop = "" if log.stop_time is None else \
        f"; protective stop at t = {log.stop_time:.4f} s: {log.stop_cause}"
    print(f"station: {len(log.sent)} statuses, {sum(log.refused.values())} commands "
          f"refused{stop}; wrote {args.log}")
    return 0


def _control(args) -> int:
    from lwa4_drake.hardware.controller import controller_process
    from lwa4_drake.simulation.scenario import load_scenario

    log = controller_process(load_scenario(args.scenario, args.set), args.url, args.suffix,
                             args.lockstep, Path(args.log))
    print(f"control: {len(log.t)} commands; {log.status} {log.message}".rstrip()
          + f"; wrote {args.log}")
    return 0 if log.status == "ok" else EXIT_RUN_FAILED


def _validate(args) -> int:
    from lwa4_drake.simulation.scenario import load_scenario

    scenario = load_scenario(args.scenario, args.set, args.preset)
    print(f"{args.scenario}: ok (scenario {scenario.name!r}, {len(scenario.obstacles)} obstacles, "
          f"{scenario.duration:g} s)")
    return 0


def _presets(args) -> int:
    from lwa4_drake.simulation.scenario.presets import presets_markdown

    print(presets_markdown(), end="")
    return 0


def _print_row(row: dict, done: int, total: int) -> None:
    detail = row.get("error") or ""
    print(f"[{done}/{total}] {row['folder']}: {row['status']} {detail}".rstrip(), file=sys.stderr)


def _sweep(args) -> int:
    from lwa4_drake.studies.experiments import run_sweep

    out = Path(args.out or f"runs/sweep_{args.name}")
    batch = run_sweep(args.name, out, args.values, args.jobs, args.replay, _print_row,
                      args.force, args.set)
    failed = [row for row in batch.ordered_rows() if row["status"] == "error"]
    print(f"sweep {args.name}: {len(batch.rows) - len(failed)} of {len(batch.jobs)} members ran; "
          f"wrote {out}/summary.csv and {out}/{args.name}_sweep.png")
    return EXIT_RUN_FAILED if failed else 0


def _reproduce(args) -> int:
    from lwa4_drake.studies.reproduction.run import reproduce

    report, claims = reproduce(Path(args.out), args.jobs, _print_row, args.force)
    held = sum(c.holds is True for c in claims)
    failed = sum(c.holds is False for c in claims)
    print(f"reproduce: {held} claims hold, {failed} do not, "
          f"{len(claims) - held - failed} reported without a verdict; wrote {report}")
    return 0


def _campaign(args) -> int:
    from lwa4_drake.studies.campaign.execute import CampaignConfig, run_campaign
    from lwa4_drake.studies.campaign.table import FAILED_STATUSES

    methods = [m for m in (args.methods or "").split(",") if m]
    if args.faults:
        from lwa4_drake.studies.campaign.faults import with_faults

        if not methods:
            raise ScenarioError("--faults: name the --methods to run at each level")
        methods = with_faults(methods, [f for f in args.faults.split(",") if f])
    config = CampaignConfig(Path(args.out), args.scenes, args.seed, methods, args.scheduler,
                            args.workers, args.resume, args.family, args.robot)
    bar = RowProgress()
    try:
        rows = run_campaign(config, bar, lambda note: print(f"lwa4-sim: {note}", file=sys.stderr))
    finally:
        bar.close()
    failed = sum(row["status"] in FAILED_STATUSES for row in rows)
    print(f"campaign: {len(rows)} rows ({failed} failed, diverged or raised); wrote "
          f"{args.out}/results.csv and {args.out}/campaign.md")
    return 0


class RowProgress:
    """A one-line bar of finished campaign rows on stderr."""

    def __init__(self, width: int = 30) -> None:
        self.width, self.shown = width, False

    def __call__(self, row: dict, done: int, total: int) -> None:
        filled = int(self.width * done / total)
        bar = "#" * filled + "." * (self.width - filled)
        print(f"\rcampaign [{bar}] {done}/{total} {row['scene']} {row['method']}: "
              f"{row['status']}\033[K", end="", file=sys.stderr, flush=True)
        self.shown = True

    def close(self) -> None:
        if self.shown:
            print(file=sys.stderr)


def _diagram(args) -> int:
    import shutil

    from lwa4_drake.results.system_diagrams import write_diagrams

    written = write_diagrams(Path(args.out))
    print(f"wrote {len(written)} files to {args.out}/")
    if not shutil.which("dot"):
        print("lwa4-sim: Graphviz 'dot' not found: wrote .dot only (apt-get install graphviz)",
              file=sys.stderr)
    return 0


def _bench(args) -> int:
    from lwa4_drake.results.run_folder import write_json
    from lwa4_drake.studies.bench import format_bench, run_bench

    result = run_bench(repeats=args.repeats)
    print(format_bench(result))
    if args.out:
        write_json(Path(args.out), result)
        print(f"wrote {args.out}")
    return 0


def _positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError("must be >= 1")
    return value


class OneLineParser(argparse.ArgumentParser):
    """argparse whose usage errors are one line on stderr, exit status 2."""

    def error(self, message: str):
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        raise SystemExit(EXIT_USAGE)


FORCE_HELP = "write into --out even if it holds files that lwa4-sim did not write"
PRESET_HELP = ("a named group of settings (simulation/scenario/presets.py), after the file's "
               "presets and under its keys and --set; repeatable")


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(
        prog="lwa4-sim",
        description="Null-space obstacle avoidance for the Schunk LWA4 in Drake "
        "(Dede, Maaroof, Tatlicioglu).",
    )
    commands = parser.add_subparsers(dest="command", required=True)
    info = commands.add_parser("info", help="print a robot model: chain, masses, limits, "
                               "capsules, tip (the LWA4's DH table)")
    info.add_argument("scenario", nargs="?", help="print this scenario's robot")
    info.add_argument("--robot", help="a shipped robot (lwa4, kinova_gen3) or a NAME.robot.yaml "
                      "(default lwa4)")
    info.set_defaults(handler=_info)

    run = commands.add_parser("run", help="run one scenario into a folder")
    run.add_argument("scenario", help="a shipped scenario name or a YAML file")
    run.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                     help="override a scenario key (dotted, YAML value); repeatable")
    run.add_argument("--preset", action="append", default=[], metavar="NAME", help=PRESET_HELP)
    run.add_argument("--out", help="output folder (default runs/NAME)")
    run.add_argument("--no-replay", action="store_true", help="do not write replay.html")
    run.add_argument("--force", action="store_true", help=FORCE_HELP)
    run.add_argument("--over-lcm", action="store_true",
                     help="the station and the controller as two processes talking LCM")
    run.add_argument("--lockstep", action="store_true",
                     help="with --over-lcm: the station waits for each command (deterministic)")
    run.add_argument("--netns", action="store_true",
                     help="with --over-lcm: in a network namespace of the run's own")
    run.set_defaults(handler=_run)

    from lwa4_drake.hardware.bus import DEFAULT_URL

    for verb, handler, what in (("station", _station, "the simulated LWA4 station"),
                                ("control", _control, "the controller")):
        process = commands.add_parser(verb, help=f"{what}, as a process on LCM")
        process.add_argument("scenario")
        process.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
        process.add_argument("--lockstep", action="store_true", help="wait for each answer")
        process.add_argument("--suffix", default="", help="the run's channel suffix")
        process.add_argument("--url", default=DEFAULT_URL, help=f"LCM URL ({DEFAULT_URL})")
        process.add_argument("--log", default=f"{verb}.npz", help="the log file to write")
        process.set_defaults(handler=handler)

    validate = commands.add_parser("validate", help="check a scenario file without running it")
    validate.add_argument("scenario")
    validate.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    validate.add_argument("--preset", action="append", default=[], metavar="NAME",
                          help=PRESET_HELP)
    validate.set_defaults(handler=_validate)

    presets = commands.add_parser("presets", help="every named preset and exactly what it sets")
    presets.set_defaults(handler=_presets)

    sweep = commands.add_parser("sweep", help="Fig. 16 (escape) or Fig. 17 (speed) sweep")
    sweep.add_argument("name", choices=["escape", "speed"])
    sweep.add_argument("--values", type=float, nargs="+", help="values to sweep")
    sweep.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                       help="override a scenario key in every member (repeatable)")
    sweep.add_argument("--jobs", type=_positive_int, help="parallel processes (default: cores)")
    sweep.add_argument("--out", help="output folder (default runs/sweep_NAME)")
    sweep.add_argument("--replay", action="store_true", help="also write each member's replay")
    sweep.add_argument("--force", action="store_true", help=FORCE_HELP)
    sweep.set_defaults(handler=_sweep)

    reproduce = commands.add_parser("reproduce", help="all of Section 6 and REPORT.md")
    reproduce.add_argument("--out", default="runs/reproduce", help="output folder")
    reproduce.add_argument("--jobs", type=_positive_int, help="parallel processes (default: cores)")
    reproduce.add_argument("--force", action="store_true", help=FORCE_HELP)
    reproduce.set_defaults(handler=_reproduce)

    campaign = commands.add_parser(
        "campaign", help="random scenes, every method on each, on Dask (results.csv, campaign.md)")
    campaign.add_argument("--scenes", type=_positive_int, default=20, help="scenes (default 20)")
    campaign.add_argument("--seed", type=int, default=0, help="scene seed (default 0)")
    campaign.add_argument("--family", choices=("spheres", "person", "adversarial"),
                          default="spheres",
                          help="scenes: sphere obstacles by the arm's path (default), the "
                               "seated person eating while served (person), or moving at "
                               "random (adversarial)")
    campaign.add_argument("--robot", default="lwa4",
                          help="every scene's robot: lwa4 (default), kinova_gen3 or a "
                          "NAME.robot.yaml; scenes drawn in its reachable shell")
    campaign.add_argument("--methods", help="comma-separated presets (default: all supported)")
    campaign.add_argument("--faults", help="comma-separated fault levels to run every method "
                          "at (campaign/faults.py: perfect, sensing, latency150, default, ...)")
    campaign.add_argument("--scheduler", help="an existing Dask scheduler, tcp://host:port")
    campaign.add_argument("--workers", type=_positive_int, default=2,
                          help="LocalCluster worker processes (default 2)")
    campaign.add_argument("--out", default="runs/campaign", help="output folder")
    campaign.add_argument("--resume", action="store_true",
                          help="keep the rows already in OUT/results.csv, run the rest")
    campaign.set_defaults(handler=_campaign)

    diagram = commands.add_parser("diagram", help="each scenario's system diagram, .dot and .svg")
    diagram.add_argument("--out", default="diagrams", help="output folder (default diagrams/)")
    diagram.set_defaults(handler=_diagram)

    bench = commands.add_parser("bench", help="speed against Drake's C++ InverseDynamicsController")
    bench.add_argument("--out", help="also write the numbers as JSON")
    bench.add_argument("--repeats", type=_positive_int, default=5, help="runs per median (>= 5)")
    bench.set_defaults(handler=_bench)
    return parser


def main(argv: list[str] | None = None) -> int:
    one_blas_thread()  # before any command loads numpy (common/threads.py)
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as stop:  # --help (0) or a one-line usage error (2)
        return stop.code
    try:
        return args.handler(args)
    except ScenarioError as error:
        print(f"lwa4-sim: error: {one_line(error)}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("lwa4-sim: interrupted; finished results were kept", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
