"""Run independent jobs on all cores (concurrent.futures), keeping their order."""
from __future__ import annotations

import os
from concurrent.futures import ProcessPoolExecutor, as_completed


def parallel_map(fn, items, workers=None, progress=None) -> list:
    """[fn(item) for item in items], computed in ``workers`` processes (default: all cores).

    ``fn`` must be a module-level function and the items picklable. ``progress(done, total)``
    is called as results arrive. With one worker (or one item) it runs in this process.
    """
    items = list(items)
    workers = workers or os.cpu_count() or 1
    if workers == 1 or len(items) <= 1:
        out = []
        for k, item in enumerate(items, 1):
            out.append(fn(item))
            if progress:
                progress(k, len(items))
        return out
    results = [None] * len(items)
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futures = {pool.submit(fn, item): k for k, item in enumerate(items)}
        for done, fut in enumerate(as_completed(futures), 1):
            results[futures[fut]] = fut.result()
            if progress:
                progress(done, len(items))
    return results
