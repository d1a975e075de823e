"""Beyond the paper: the optimal loop (and its IPOPT check), drift over repeated cycles,
obstacles, the choice of q(0) and of the path's placement, and the runner of sweeps over many
of them (on Dask). Built on :mod:`rik.core`."""
