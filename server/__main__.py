"""`python -m server --host H --port P` serves the site."""

from __future__ import annotations

import argparse

import uvicorn

from server.app import create_app


def main() -> None:
    parser = argparse.ArgumentParser(description="Serve the Realismo visual site.")
    parser.add_argument("--host", default="127.0.0.1")
    parser.add_argument("--port", type=int, default=8000)
    args = parser.parse_args()
    print(f"Realismo visual: http://{args.host}:{args.port}/")
    uvicorn.run(create_app(), host=args.host, port=args.port, log_level="info")


if __name__ == "__main__":
    main()
