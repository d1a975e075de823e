"""One runner for every sweep in rik: one call of ``task`` per grid cell, on Dask, resumable.

A *sweep* maps a module-level function ``task(cell) -> dict`` over *cells*, small frozen
dataclasses that carry everything a cell needs (robot, path, settings) and say which of their
values identify them (:func:`cell_inputs`). The cells run on ``dask.distributed``: by default
a :class:`~distributed.LocalCluster` of one single-threaded worker process per core, or an
existing cluster given by its scheduler's address. Dask pays a few milliseconds per task, so
cheap cells travel in groups: one Dask task runs about ``runner.GROUP_SECONDS`` of cells, at
most ``runner.MAX_GROUP`` (their cost measured on the cells that came back; the first cells go one by
one). Every finished cell is appended to the result file (CSV: the cell's inputs, the task's
outputs, ``status`` and ``reason``) as its group comes back, so a rerun with the same file
computes only the cells that are not in it yet. A task that fails gives a row with its reason
instead of stopping the sweep; a worker that dies has its groups rescheduled by Dask, and the
cells of a group the cluster gives up on run again one at a time, each alone on the cluster,
so that only a cell that kills its worker every time is lost (and named).

Dask is an optional dependency (``pip install rik[sweep]``); ``scheduler="inline"`` runs the
cells one by one in this process, without it.

The runner is :func:`run_sweep` (``runner``); a cell's values and results as rows of text are
``rows``; the result file and its lock ``result_file``; the clusters ``cluster``.
"""
from .cluster import (CONNECT_TIMEOUT, WORKERS_PER_CORE, check_local_workers, connect,
                      default_start_method, local_cluster)
from .errors import SweepError, SweepWarning
from .rows import STATUS, cell_inputs, path_digest, robot_digest, row_texts, run_cell
from .runner import INLINE, run_sweep

__all__ = ["CONNECT_TIMEOUT", "INLINE", "STATUS", "WORKERS_PER_CORE", "SweepError",
           "SweepWarning", "cell_inputs", "check_local_workers", "connect",
           "default_start_method", "local_cluster", "path_digest", "robot_digest", "row_texts",
           "run_cell", "run_sweep"]
