"""The URDF package's error, and Pinocchio loaded only when a URDF file is read."""


class UrdfError(ValueError):
    """A URDF file or tip frame that cannot make a robot; the message says why."""


def _pinocchio():
    try:
        import pinocchio
    except ImportError:  # pragma: no cover - the extra is pinned in requirements.txt
        raise UrdfError("robots from URDF need Pinocchio: pip install 'rik[urdf]'") from None
    return pinocchio
