"""Reading a URDF file: what Pinocchio would crash on or misread, refused first, in one line."""
from __future__ import annotations

import os
import threading
from importlib import resources

import numpy as np

from .errors import UrdfError


def data_file(name: str) -> str:
    """Path of a file shipped in rik/data: the URDF files ('panda.urdf') and the Panda's
    closed paths ('panda_loop.csv', 'panda_loop_pose.csv')."""
    return str(resources.files("rik").joinpath("data", name))


def _read_model(pin, path):
    import xml.etree.ElementTree as ET

    _check_file(path)
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, UnicodeDecodeError) as exc:
        if "unbound prefix" in str(exc) and _mentions_xacro(path):  # xacro: without xmlns
            raise UrdfError(f"{path} is a xacro file (xacro: elements without their namespace); "
                            f"{XACRO_HINT}") from None
        raise UrdfError(f"{path}: not a readable URDF file ({exc})") from None
    except OSError as exc:  # there, but not readable by this user
        raise UrdfError(f"{path}: cannot read the URDF file: {exc.strerror or exc}") from None
    if root.tag != "robot":
        raise UrdfError(f"{path}: not a URDF file (the root element is <{root.tag}>, not <robot>)")
    _check_not_xacro(path, root)
    problems = _check_joints(path, root)
    _check_cycles(path, root)
    with _captured_stderr() as err:  # urdfdom prints its diagnostics on file descriptor 2
        try:
            return pin.buildModelFromUrdf(str(path)), problems
        except (ValueError, RuntimeError) as exc:  # Pinocchio's C++ errors
            failure = exc
    said = urdfdom_error(err.text)
    if said:  # urdfdom's own reason, e.g. "parent link [ghost] of joint [j3] not found"
        raise UrdfError(f"{path}: not a valid URDF file: {said}") from None
    if problems:  # urdfdom gave no reason: what rik found on a joint
        name, why = next(iter(problems.items()))
        raise UrdfError(f"{path}: joint {name!r} {why}") from None
    first = str(failure).strip().splitlines()[0] if str(failure).strip() else type(failure).__name__
    raise UrdfError(f"{path}: not a readable URDF file ({first})") from None


def _check_file(path):
    """A regular file, or one line saying what it is instead."""
    import stat

    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        raise UrdfError(f"{path}: no such URDF file") from None
    except OSError as exc:
        raise UrdfError(f"{path}: cannot read the URDF file ({exc.strerror})") from None
    if stat.S_ISDIR(mode):
        raise UrdfError(f"{path}: a folder, not a URDF file")
    if not stat.S_ISREG(mode):  # /dev/zero, a FIFO: reading it may never end
        raise UrdfError(f"{path}: not a regular file (a device, FIFO or socket), not a URDF file")


XACRO_HINT = "run xacro first to get the URDF"


def _mentions_xacro(path) -> bool:
    with open(path, "rb") as fh:
        return b"<xacro:" in fh.read()


def _check_not_xacro(path, root):
    """Refuse a xacro file: urdfdom ignores its elements and chokes on its ${...} (or not)."""
    for el in root.iter():
        tag = el.tag if isinstance(el.tag, str) else ""
        if tag.startswith("{") and "xacro" in tag[1:tag.find("}")]:  # the xacro namespace
            raise UrdfError(f"{path} is a xacro file (element xacro:{tag[tag.find('}') + 1:]}); "
                            f"{XACRO_HINT}")
        for key, value in el.attrib.items():
            if "${" in value or "$(" in value:
                raise UrdfError(f"{path} is a xacro file (substitution {value!r} in <{tag}> "
                                f"{key}); {XACRO_HINT}")


def _check_cycles(path, root):
    """Refuse joints that form a cycle of links (each link one parent, so no root among them):
    urdfdom would read the file and Pinocchio drop the cycle, and the tip go missing."""
    up = {}  # child link -> (joint, parent link)
    for joint in root.iter("joint"):
        parent, child = joint.find("parent"), joint.find("child")
        if parent is not None and child is not None:
            up[child.get("link")] = (joint.get("name", "?"), parent.get("link"))
    done = set()
    for link in up:
        seen = []
        while link in up and link not in done and link not in seen:
            seen.append(link)
            link = up[link][1]
        if link in seen:  # came back to a link of this walk: the joints from there on
            loop = seen[seen.index(link):]
            names = ", ".join(repr(up[k][0]) for k in reversed(loop))
            raise UrdfError(f"{path}: joints {names} form a cycle of links "
                            f"({' -> '.join(reversed(loop + [link]))}); a URDF is a tree")
        done.update(seen)


MOVING = ("revolute", "continuous", "prismatic")


def _check_joints(path, root) -> dict:
    """What Pinocchio would crash on or misread, before it reads the file.

    A link with two parent joints (a closed chain) is an error here. The joints rik cannot
    plan — a mimic joint, a zero axis, a lower limit above the upper one or equal to it (no
    range) — are returned (joint name -> why), an error only if they are on the planned chain.
    """
    parents, problems = {}, {}
    for joint in root.iter("joint"):
        name, kind = joint.get("name", "?"), joint.get("type", "")
        child = joint.find("child")
        link = child.get("link") if child is not None else None
        if link is not None and link in parents:
            raise UrdfError(f"{path}: link {link!r} has two parent joints ({parents[link]!r} and "
                            f"{name!r}), a closed chain; rik plans serial chains")
        parents[link] = name
        if kind not in MOVING:
            continue
        axis, limit = joint.find("axis"), joint.find("limit")
        # no <axis> is the URDF default (1, 0, 0); an <axis/> without xyz is read as zero
        xyz = _floats(axis.get("xyz", "0 0 0")) if axis is not None else [1.0, 0.0, 0.0]
        low, up = ((_floats(limit.get("lower", "0")), _floats(limit.get("upper", "0")))
                   if limit is not None and kind != "continuous" else ([0.0], [0.0]))
        if joint.find("mimic") is not None:
            problems[name] = "mimics another joint; rik plans independent joints"
        elif xyz is None or len(xyz) != 3 or not np.all(np.isfinite(xyz)):
            problems[name] = f"has no readable axis ({axis.get('xyz')!r})"
        elif np.linalg.norm(xyz) == 0:
            problems[name] = "has a zero axis"
        elif low and up and not np.isfinite(low[0] + up[0]):
            problems[name] = f"has a limit that is not a finite number ({low[0]}, {up[0]})"
        elif low and up and low[0] > up[0]:
            problems[name] = f"has its lower limit {low[0]:g} above its upper limit {up[0]:g}"
        elif low and up and low[0] == up[0] and limit is not None and kind != "continuous":
            unset = limit.get("lower") is None and limit.get("upper") is None
            problems[name] = (
                ("has no range: its <limit> gives no lower or upper, which URDF reads as 0"
                 if unset else f"has no range (lower = upper = {low[0]:g})")
                + "; give the range it moves in"
                + (' (or type="continuous" if it turns without end)' if kind == "revolute"
                   else "") + ', or make it type="fixed" if it does not move')
    return problems


def _floats(text):
    try:
        return [float(v) for v in text.split()]
    except ValueError:
        return None


# file descriptor 2 is the process's: one thread's capture at a time (two overlapping ones,
# in two threads reading URDF files, would each restore the other's copy, and leave fd 2 on a
# deleted file); re-entrant, since a thread's nested captures (a read in a signal handler
# that interrupted a read) restore fd 2 in the order they took it. A thread waits at most
# CAPTURE_WAIT seconds for another's: a capture left unreleased (a Ctrl-C between a with
# block's start and its body) delays reads, never hangs them
_STDERR_CAPTURE = threading.RLock()
CAPTURE_WAIT = 5.0


def _after_fork_in_child():
    global _STDERR_CAPTURE
    _STDERR_CAPTURE = threading.RLock()  # held, at the fork, by a thread the child has not


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_after_fork_in_child)


class _captured_stderr:
    """Catch what C++ libraries write on file descriptor 2 inside a with block (in ``.text``),
    instead of letting it reach the terminal.

    While it lasts, what other threads of the process write on file descriptor 2 is caught
    too (and dropped): the block is short (Pinocchio reading one URDF file).
    """

    def __enter__(self):
        import sys
        import tempfile

        self.text, self._saved, self._file, self._locked = "", None, None, False
        try:
            self._locked = _STDERR_CAPTURE.acquire(timeout=CAPTURE_WAIT)
            sys.stderr.flush()
            self._file = tempfile.TemporaryFile()
            self._saved = os.dup(2)
            os.dup2(self._file.fileno(), 2)
        except BaseException:
            self._restore()
            raise
        return self

    def __exit__(self, *exc):
        try:
            os.dup2(self._saved, 2)
            self._file.seek(0)
            self.text = self._file.read(1 << 16).decode("utf-8", "replace")
        finally:
            self._restore()
        return False

    def _restore(self):
        """fd 2 back where it was, the capture's file closed, the lock released."""
        try:
            if self._saved is not None:
                os.dup2(self._saved, 2)
                os.close(self._saved)
                self._saved = None
            if self._file is not None:
                self._file.close()
                self._file = None
        finally:
            if self._locked:
                self._locked = False
                _STDERR_CAPTURE.release()


# urdfdom's messages that only say that an earlier one failed
_URDFDOM_ECHOES = ("joint xml is not initialized correctly", "link xml is not initialized correctly",
                   "material xml is not initialized correctly")


def urdfdom_error(text) -> str:
    """urdfdom's diagnosis in one line: its ``Error:`` messages, without colour codes, the
    'at line N in /source/file.cpp' lines, the URDF-spec lecture after the first sentence
    and the messages that only echo an earlier one; '' when it said nothing.

    >>> urdfdom_error("Error:   Unable to parse component [abc] to a double\\n"
    ...               "         at line 105 in /project/urdfdom/pose.cpp\\n"
    ...               "Error:   Malformed parent origin element for joint [j3]\\n"
    ...               "Error:   joint xml is not initialized correctly\\n")
    'Malformed parent origin element for joint [j3] (Unable to parse component [abc] to a double)'
    """
    import re

    text = re.sub(r"\x1b\[[0-9;]*m", "", text)
    said = []
    for line in text.splitlines():
        m = re.match(r"\s*Error:\s*(.*)", line)
        if not m:
            continue
        msg = re.sub(r"^Failed to (build tree|find root link): ", "", m.group(1).strip())
        msg = msg.replace(" (while parsing a vector value)", "")
        msg = re.split(r"(?<=[a-z\]])\.\s", msg + " ")[0].strip().rstrip(".")
        if msg and msg not in _URDFDOM_ECHOES and msg not in said:
            said.append(msg)
    if len(said) > 1:  # urdfdom reports the detail first, the element that holds it after
        return f"{said[1]} ({said[0]})"
    return said[0] if said else ""
