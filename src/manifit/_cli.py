"""The ``manifit`` command line."""

from __future__ import annotations

import argparse
import sys

__all__ = ["main"]


def main(argv=None):
    parser = argparse.ArgumentParser(prog="manifit", description="Curve fitting on manifolds.")
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("demo", help="fit the paper's examples with every method and print a table")
    args = parser.parse_args(argv)
    if args.command == "demo":
        from ._demo import run_demo

        run_demo()
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
