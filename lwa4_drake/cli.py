"""`lwa4-sim`: the command-line front. No logic lives here; it calls the library.

Errors a user can cause (a bad scenario file, a bad --set, a missing file)
print one line on stderr and exit with status 2; a run that diverges or fails
exits with status 1 after writing what it computed.
"""

from __future__ import annotations

import argparse
import sys

from lwa4_drake.scenario import ScenarioError

EXIT_USAGE = 2
EXIT_RUN_FAILED = 1


def _info(args) -> int:
    from lwa4_drake.info import robot_info

    print(robot_info())
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="lwa4-sim",
        description="Null-space obstacle avoidance for the Schunk LWA4 in Drake "
        "(Dede, Maaroof, Tatlicioglu).",
    )
    commands = parser.add_subparsers(dest="command", required=True)
    info = commands.add_parser("info", help="print the robot model: DH table, masses, limits, tip")
    info.set_defaults(handler=_info)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.handler(args)
    except ScenarioError as error:
        print(f"lwa4-sim: error: {error}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("lwa4-sim: interrupted; finished results were kept", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
