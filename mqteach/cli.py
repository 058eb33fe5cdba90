"""The ``mqteach`` command. Each subcommand lives in its own module, imported only
when that subcommand runs, so ``mqteach --help`` stays fast.

A subcommand module provides ``add_arguments(parser)`` and ``run(args) -> int``.
"""

from __future__ import annotations

import argparse
import sys
from importlib import import_module

COMMANDS = {
    "reproduce": (
        "mqteach.reproduce",
        "run the paper's experiment; write Figures 2-4 and the claims table",
    ),
    "drift": (
        "mqteach.driftworld.cli",
        "evaluate controllers in the pymunk drift world; print the table",
    ),
    "grade": (
        "mqteach.grading.cli",
        "grade submitted notebooks with the hidden tests; write grades.csv (instructors)",
    ),
}


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = argparse.ArgumentParser(prog="mqteach", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (_, help_text) in COMMANDS.items():
        sub.add_parser(name, help=help_text, add_help=False)
    if not argv or argv[0] not in COMMANDS:
        parser.parse_args(argv or ["--help"])
        return 2
    module_name, help_text = COMMANDS[argv[0]]
    module = import_module(module_name)
    cmd = argparse.ArgumentParser(prog=f"mqteach {argv[0]}", description=help_text)
    module.add_arguments(cmd)
    return int(module.run(cmd.parse_args(argv[1:])) or 0)


if __name__ == "__main__":
    raise SystemExit(main())
