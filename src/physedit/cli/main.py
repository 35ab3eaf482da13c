"""The ``physedit`` command: argparse subcommands, each a small module with add_parser() and run()."""

from __future__ import annotations

import argparse
import importlib
import sys
import warnings

from physedit.errors import PhyseditError, PhyseditWarning

#: Subcommand modules under physedit.cli, in the order the help lists them.
COMMANDS = ("info", "contacts", "terrain", "edit", "check", "track", "report")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="physedit", description="Fit motion-capture clips to uneven terrain and check them with physics."
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    subcommands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMANDS:
        importlib.import_module(f"physedit.cli.{name}").add_parser(subcommands)
    return parser


def _version() -> str:
    from physedit import __version__

    return __version__


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:  # noqa: ANN001
    print(f"physedit: warning: {message}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    """Run one command; returns the exit code (0 ok, 1 a check failed, 2 bad input)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    with warnings.catch_warnings():
        warnings.showwarning = _show_warning
        warnings.simplefilter("always", PhyseditWarning)
        try:
            return int(args.handler(args) or 0)
        except PhyseditError as error:
            print(f"physedit: error: {error}", file=sys.stderr)
            return 2


if __name__ == "__main__":
    sys.exit(main())
