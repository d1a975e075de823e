"""The paper's core: models and paths, the Newton algorithm, quality functions, the band and
both schemes, the trackers, the result and :func:`solve`. Nothing here imports
:mod:`rik.beyond` or :mod:`rik.report`."""
