"""Run the reproduction of the paper's Section 7 and Tables 1-3 (see README.md here).

Equivalent to ``manifit reproduce`` with ``experiments/output`` as the default folder.
"""

import argparse
import os
import sys

from manifit.apps.reproduce import SECTIONS, run_reproduce


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--section", default="all", choices=list(SECTIONS) + ["all"])
    p.add_argument("--quick", action="store_true")
    p.add_argument("--out", default=os.path.join(os.path.dirname(__file__), "output"))
    p.add_argument("--no-progress", action="store_true")
    args = p.parse_args(argv)
    run_reproduce(args.section, quick=args.quick, out_dir=args.out,
                  progress=not args.no_progress)
    return 0


if __name__ == "__main__":
    sys.exit(main())
