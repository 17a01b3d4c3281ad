"""Reports of harness results: self-contained HTML and paginated PDF (``harness report``).

:mod:`reports.build` is the entry point; the reports read results only (``summary.json``,
``results.csv``, the histories), never the simulation.
"""
