"""`python -m server.grading check [--hidden] <id>… | --all`: exercises checked end to end.

Starts the site on a free port, grades the solution, the starter and every wrong answer
in the real grader, prints each one's mean FLIP and score per configuration, and exits
non-zero unless the solution scores 100 and the starter and every wrong answer score
below the pass mark. With --hidden, grades them instead on the hidden draws alone of 40
seeds (server/grading/hidden_check.py), and exits non-zero when a right answer fails one
or a wrong answer passes more than one.
"""

from __future__ import annotations

import argparse
import sys

from server.exercises.exercise import ExerciseError, load_exercises
from server.grading.check import check
from server.grading.hidden_check import check_hidden, print_check
from server.grading.renderer import Renderer
from server.local_site import live_server


def main() -> None:
    parser = argparse.ArgumentParser(prog="python -m server.grading", description=__doc__.split("\n\n")[0])
    commands = parser.add_subparsers(dest="command", required=True)
    checking = commands.add_parser("check", help="grade the known answers of exercises")
    checking.add_argument("ids", nargs="*", metavar="id", help="exercise ids (folder names in web/exercises/)")
    checking.add_argument("--all", action="store_true", help="every exercise")
    checking.add_argument("--hidden", action="store_true", help="the hidden draws alone, for 40 seeds")
    args = parser.parse_args()
    try:
        exercises = load_exercises()
    except ExerciseError as error:
        sys.exit(f"not a valid exercise: {error}")
    unknown = [name for name in args.ids if name not in exercises]
    if unknown or not (args.ids or args.all):
        parser.error(f"unknown exercise {', '.join(unknown)}" if unknown else "name exercises or give --all")
    chosen = list(exercises.values()) if args.all else [exercises[name] for name in args.ids]
    with live_server() as url:
        renderer = Renderer(url)
        try:
            results = [print_check(check_hidden(renderer, exercise)) if args.hidden else check(renderer, exercise)
                       for exercise in chosen]
        finally:
            renderer.close()
    if not all(results):
        sys.exit(1)


if __name__ == "__main__":
    main()
