"""The results package (the new layout: ``contract``, ``io``, ``requirements``, verdict, gate).

On this branch the former ``harness/results.py`` lives at :mod:`harness.results.io`; its names
are re-exported here until every importer names ``harness.results.io`` (the restructure).
"""

from harness.results.io import (  # noqa: F401 - re-exports for the modules not yet moved
    _file_mode,
    _jsonable,
    atomic_write_text,
    atomic_writer,
    read_summary,
    write_json,
)
