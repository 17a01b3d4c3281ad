"""What a campaign worker needs, loaded once by the process executor's forkserver.

The forkserver imports this module before it forks the first worker (see
:class:`harness.run.executors.ProcessExecutor`), so each worker starts with the runner, the
point-mass plant, the reference reader and the guidance laws imported, and numba's compiler
context (its typing and lowering registries, which numba loads on the first call of any
kernel) ready. Otherwise every worker spends its first case on them, about 1.5 s apiece,
all workers at once on cores they share. What is left per worker is loading each kernel's
compiled code from the on-disk cache on its first call (a few tenths of a second).

Importing it elsewhere only loads what a case would.
"""

from __future__ import annotations

import guidance.dynamics  # noqa: F401 - imported by the point-mass plant on first use
import harness.config.reference_io  # noqa: F401
import harness.config.vehicle_data  # noqa: F401
import harness.run.campaign  # noqa: F401 - the task function
import harness.sim.closed_loop  # noqa: F401
import harness.sim.plants.point_mass  # noqa: F401 - make_plant imports it on first use


def _load_numba_context() -> None:
    """Load numba's typing and target registries (what the first kernel call would do)."""
    try:
        from numba.core.registry import cpu_target

        cpu_target.target_context.refresh()
        cpu_target.typing_context.refresh()
    except Exception:  # noqa: BLE001 - only a head start: the first kernel call does it anyway
        pass


_load_numba_context()
