"""`python -m server --host H --port P` serves the site."""

from __future__ import annotations

import argparse

import uvicorn

from server.app import create_app
from server.exercises import ExerciseError


def main() -> None:
    parser = argparse.ArgumentParser(description="Serve the Realismo visual site.")
    parser.add_argument("--host", default="127.0.0.1")
    parser.add_argument("--port", type=int, default=8000)
    args = parser.parse_args()
    try:
        app = create_app()
    except ExerciseError as error:  # an instructor's folder: say which file and field, do not start
        raise SystemExit(f"Realismo visual will not start: {error}") from None
    print(f"Realismo visual: http://{args.host}:{args.port}/")
    uvicorn.run(app, host=args.host, port=args.port, log_level="info")


if __name__ == "__main__":
    main()
