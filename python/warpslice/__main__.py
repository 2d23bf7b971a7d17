"""`python -m warpslice ARGS` runs the warpslice command-line program with ARGS."""

import os
import pathlib
import subprocess
import sys


def cli_path() -> str:
    """The CLI: $WARPSLICE_CLI, the build tree's beside this package, or the installed one."""
    if os.environ.get("WARPSLICE_CLI"):
        return os.environ["WARPSLICE_CLI"]
    try:
        from ._cli_path import CLI  # written into the build tree by CMake

        return CLI
    except ImportError:
        # Installed as <prefix>/lib/python3*/dist-packages/warpslice: the CLI is <prefix>/bin/warpslice.
        return str(pathlib.Path(__file__).resolve().parents[4] / "bin" / "warpslice")


def main() -> int:
    cli = cli_path()
    if not os.access(cli, os.X_OK):
        print(f"warpslice: error: {cli}: the warpslice program is not there (set WARPSLICE_CLI)", file=sys.stderr)
        return 2
    return subprocess.call([cli, *sys.argv[1:]])


if __name__ == "__main__":
    sys.exit(main())
