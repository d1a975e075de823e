"""The error a sweep raises when it cannot run or finish."""


class SweepError(RuntimeError):
    """A sweep that cannot run or finish: no scheduler, another sweep's file, lost cells."""
