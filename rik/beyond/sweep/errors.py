"""What a sweep says when it cannot run or finish (an error), or goes on but should be
watched (a warning)."""


class SweepError(RuntimeError):
    """A sweep that cannot run or finish: no scheduler, another sweep's file, lost cells."""


class SweepWarning(UserWarning):
    """A sweep that goes on, in a way its user should know of: a cluster with no workers
    to run its cells (it waits for one)."""
