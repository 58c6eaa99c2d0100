"""The `rig` command line.

This release only reports its version; the shaker-test subcommands (`configs`, `run`,
`linear`, `show`, `export`) come with the MJCF model and the test runner (issues 3 and 4).
"""

from __future__ import annotations

import argparse
import sys

from . import __version__


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="rig", description="Virtual shaker test rig.")
    parser.add_argument("--version", action="version", version=f"rig {__version__}")
    parser.parse_args(argv)
    print(f"rig {__version__}: no shaker-test subcommands yet (see README, 'Status').")
    return 0


if __name__ == "__main__":
    sys.exit(main())
