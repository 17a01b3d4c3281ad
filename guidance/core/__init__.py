"""Compiled numerical core: numba kernels on plain floats and arrays (the poliastro split).

The friendly API (``guidance.atmosphere``, ``guidance.dynamics``, ``guidance.tmpsp``, ...) keeps
its signatures, dataclasses and exceptions and calls these kernels; the kernels know nothing of
dataclasses or exceptions. A kernel that can leave its data returns a status code and the
offending value first, and its wrapper raises the same exception, with the same text, as the
pure-Python code did (:func:`guidance.core.errors.raise_status`).

Every kernel is ``@njit(cache=True)``: the machine code is cached on disk beside the sources
(or in ``NUMBA_CACHE_DIR``), so a new process, a campaign worker, loads it instead of compiling.
``NUMBA_DISABLE_JIT=1`` runs the same functions as plain Python, for debugging.

Numba alone stamps a cached kernel with its own file, so a caller in another file would be
loaded stale after an edit of what it calls; :mod:`~guidance.core.cache` (installed here, before
any kernel is decorated) stamps every kernel with all the core's sources and
``guidance.ghame_constants``: editing any of them recompiles every kernel on the next call.

Layout: :mod:`~guidance.core.atmosphere` (US76, gravity), :mod:`~guidance.core.tables`
(GHAME3 tables as arrays), :mod:`~guidance.core.dynamics` (forces (2), (7), equations of
motion (1)/(10), their Jacobians, the measurement (13)-(14)), :mod:`~guidance.core.tmpsp` (Euler
rollout (50), sensitivities (32)-(33), the constraint rows (38), (42)), :mod:`~guidance.core.ekf`
(prediction (15)-(16)), :mod:`~guidance.core.plant` (RK4 of the truth plant and the reference),
:mod:`~guidance.core.qp` (DAQP's C API called from a kernel, for the T-MPSP window iteration),
:mod:`~guidance.core.lapack` (numpy's own dgesv called from a kernel, for its Newton step).
"""

from guidance.core import cache as _cache

_cache.install()
