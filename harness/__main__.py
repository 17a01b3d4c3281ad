"""Entry point of ``python -m harness``."""

from harness.cli.app import main

if __name__ == "__main__":
    raise SystemExit(main())
