"""The command line: one module per command (``harness <command>``), shared options in one place."""

from harness.cli.app import main

__all__ = ["main"]
