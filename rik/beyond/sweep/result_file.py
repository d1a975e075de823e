"""A sweep's result file: an append-only CSV, locked while its sweep runs."""
from __future__ import annotations

import contextlib
import csv
import io
import os
import stat
import threading
import weakref
from pathlib import Path

from .errors import SweepError
from .rows import VERSION_COLUMN

# the columns a later rik added to its sweeps' files: a file without them is an older one's
LATER_COLUMNS = {"robot_digest", "path_digest", "max_mid_error", VERSION_COLUMN}


# the result files this process's sweeps hold locked: a forked child closes its copies as
# it starts, before any code of its own (a worker of a local cluster, forked while the file
# is locked, would otherwise keep the lock for as long as it lives; closing a copy leaves the
# parent's lock as it is). A fork waits while a sweep opens and registers its file, or
# closes it, so that no child gets a copy that is not registered; re-entrant, for a fork
# from a signal handler of the thread that holds it
_tracked = weakref.WeakSet()
_tracking = threading.RLock()
_fork_waits = set()  # threads whose fork has (or is taking) _tracking


class _ResultFile:
    """The append-only CSV of one sweep: header once, one flushed row per finished cell.

    From :meth:`start` to :meth:`close` the sweep holds the file's lock (an exclusive
    ``flock``): a second sweep on the same file meanwhile is refused (it would compute the
    same cells again and write each twice, and two new files' headers could interleave).
    Where the system has no such locks (Windows, some network file systems), and for what is
    not a regular file, the file is used without one.
    """

    def __init__(self, path, layout):
        self.path, self.layout = Path(path), layout
        if str(path) == "":
            raise SweepError("the result file's name is empty")
        if self.path.is_symlink() and not self.path.exists() and _own_link(self.path):
            self.path = Path(os.path.realpath(self.path))  # a dangling link: make its target
        if _names_a_standard_stream(self.path):
            # the summary printed after the sweep would overwrite the rows at the file's start
            raise SweepError(f"the result file {path} is where this process prints (its "
                             "standard output or error); give another file's name, or no "
                             "file to have the rows printed")
        if self.path.is_dir():
            raise SweepError(f"the result file {str(path)!r} is a folder, not a file")
        if self.path.exists() and not self.path.is_file():
            # a FIFO would wait for a reader (and lose its rows to it), a device keeps nothing
            raise SweepError(f"the result file {path} is not a regular file (a FIFO or a "
                             "device): a sweep reads its file back to resume; give a file's "
                             "name, or no file to have the rows printed")
        self.columns, self.n_in = layout.columns, layout.n_in
        self.done = {}  # inputs as compared (_Layout.match) -> output texts
        self._fh = None
        self._lock, self._created = None, False  # a file object: closed if dropped unclosed

    def start(self):
        """Take the file's lock and read the cells it holds (call :meth:`close` after)."""
        self._take_lock()
        if self.path.exists() and self.path.stat().st_size:
            self._read()

    def _take_lock(self):
        try:
            import fcntl
        except ImportError:  # no advisory locks on this system: the file is used without one
            return
        for _ in range(10):  # again if the file was removed or replaced while it was locked
            with _tracking:
                self._lock = self._open_for_lock()
                if self._lock is None:  # cannot be opened: check_writable or _read says why
                    return
                _tracked.add(self)
            try:
                fcntl.flock(self._lock.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                self._release()
                raise SweepError(f"another sweep is writing {self.path} now; wait until it "
                                 "ends (a rerun then computes only the cells it has not), or "
                                 "choose another file") from None
            except OSError:  # a file system without locks: as if there were none
                self._release(remove=True)
                return
            if self._names(self._lock):
                return
            self._release()  # the sweep before this one removed the empty file it had made

    def _open(self, flags):
        """The file as an unbuffered file object on a descriptor opened with ``flags``, never
        waiting (a FIFO's open would wait for its other end); ValueError for what is not a
        regular file (a FIFO, a device). The descriptor is a file object's at once: one left
        behind by a Ctrl-C is closed with it."""
        fh = open(self.path, "rb", buffering=0,  # noqa: SIM115 -- closed by _release
                  opener=lambda path, _: os.open(path, flags | os.O_NONBLOCK, 0o666))
        if not stat.S_ISREG(os.fstat(fh.fileno()).st_mode):
            fh.close()
            raise ValueError(f"{self.path} is not a regular file")
        return fh

    def _open_for_lock(self):
        """The file to lock (created if new), or None where it cannot be opened or is not a
        regular file: check_writable or the reading then say what is wrong, as without a
        lock."""
        try:
            return self._open(os.O_RDWR)
        except FileNotFoundError:
            pass
        except PermissionError:  # a file that can only be read takes the lock all the same
            with contextlib.suppress(OSError, ValueError):
                return self._open(os.O_RDONLY)
            return None
        except (OSError, ValueError):
            return None
        try:  # a new file, created now so that it can be locked; removed if left empty
            fh = self._open(os.O_RDWR | os.O_CREAT | os.O_EXCL)
        except FileExistsError:  # another sweep created it a moment ago (or a dangling link)
            with contextlib.suppress(OSError, ValueError):
                return self._open(os.O_RDWR)
            return None
        except (OSError, ValueError):  # a folder that cannot be written (or is missing)
            return None
        self._created = True
        return fh

    def _names(self, fh) -> bool:
        """Whether the file's name still names the file ``fh`` is open on."""
        try:
            return os.path.samestat(os.fstat(fh.fileno()), os.stat(self.path))
        except OSError:
            return False

    def _release(self, remove=False):
        """Release the lock; with ``remove``, the file this sweep created if it is empty."""
        with _tracking:  # no fork while the descriptor is being closed: a child would keep it
            fh = self._lock
            if fh is None:
                return
            try:
                if (remove and self._created and self._names(fh)
                        and os.fstat(fh.fileno()).st_size == 0):
                    self.path.unlink()
            except OSError:
                pass
            finally:
                try:
                    fh.close()  # first: after a Ctrl-C here the garbage collector closes it
                finally:
                    self._lock, self._created = None, False
                    _tracked.discard(self)

    def _forget_in_child(self):
        """In a forked child: close its copy of the lock, which stays the parent's."""
        fh, self._lock = self._lock, None
        if fh is not None:
            fh.close()

    def _read(self):
        raw = self.path.read_bytes()
        whole = raw[: raw.rfind(b"\n") + 1]  # what follows, a row cut off mid-write, may end
        try:                                  # inside a character: it is not decoded whole
            text = whole.decode("utf-8-sig")  # a BOM from a spreadsheet is not part of a name
        except UnicodeDecodeError:
            raise SweepError(f"{self.path} is not a text file (not UTF-8), so not a result "
                             "file of rik's; choose another file") from None
        header = self._header()
        if not whole:  # no whole line: this sweep's header cut off mid-write, or not ours
            start = _text_cut_off(raw)
            if start is None:
                raise SweepError(f"{self.path} is not a text file (not UTF-8), so not a result "
                                 "file of rik's; choose another file")
            if not header.startswith(start):
                raise SweepError(f"{self.path} is not a result file of this sweep (it does not "
                                 f"start with the header {header.strip()}); choose another file")
            self._cut(0)
            return
        first = next(csv.reader([text[: text.index("\n")]]), [])
        if first != self.columns:  # checked before anything is changed in the file
            # this sweep's columns but for some that a later rik added (the digests of a
            # placement map or start scan): a file from before them, whose rows lack them
            added = [c for c in self.columns if c not in first]
            named = ", ".join(added[:-1]) + (" and " if len(added) > 1 else "") + added[-1] \
                if added else ""
            older = (added and set(added) <= LATER_COLUMNS
                     and first == [c for c in self.columns if c not in added])
            what = (f"has this sweep's columns but its {named} (a file that rik "
                    f"wrote before it added {'it' if len(added) == 1 else 'them'}, or another "
                    "sweep's)" if older else "holds another sweep")
            raise SweepError(f"{self.path} {what} (columns {', '.join(first)}; this one writes "
                             f"{', '.join(self.columns)}); choose another file")
        cut = len(whole) < len(raw)  # the last row was cut off mid-write
        rows = list(csv.reader(io.StringIO(text, newline="")))
        for n, row in enumerate(rows[1:], 2):
            if not row:  # a blank line, as an editor may leave at the end
                continue
            why = self.layout.damage(row)
            if why:
                raise SweepError(f"{self.path}: line {n} {why}; the file is damaged")
            # a cell's first row is its result; a later one (files joined by hand) is not
            self.done.setdefault(self.layout.match(row[: self.n_in]), row[self.n_in:])
        if cut:  # only once every whole row has been read: a refused file is left as it was
            self._cut(len(whole))

    def _cut(self, size):
        """Drop what follows the file's first ``size`` bytes (a row cut off mid-write) in one
        call: the rows before stay on disk whenever this is interrupted."""
        try:
            os.truncate(self.path, size)
        except OSError as exc:  # a file that can only be read, say
            raise SweepError(f"cannot drop the row cut off at the end of {self.path}: "
                             f"{exc.strerror or exc}") from None

    def _header(self) -> str:
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerow(self.columns)
        return buf.getvalue()

    def check_writable(self):
        """Refuse, before any cell runs, a file that cannot be written; leave nothing behind."""
        try:
            if self.path.exists():
                open(self.path, "a").close()  # noqa: SIM115 -- appending nothing changes nothing
            else:
                open(self.path, "x").close()  # noqa: SIM115
                self.path.unlink()
        except OSError as exc:
            raise SweepError(f"cannot write the result file {self.path}: "
                             f"{exc.strerror or exc}") from None

    def open(self):
        """Open the file for appending, with the header first if it is new."""
        if self._fh is None:
            new = not self.path.exists() or self.path.stat().st_size == 0
            # UTF-8 whatever the locale: the file is read back as UTF-8 (a reason may hold °)
            self._fh = open(self.path, "a", newline="",  # noqa: SIM115 -- open across appends
                            encoding="utf-8")
            if new:
                self._fh.write(self._header())

    def append(self, key, outputs):
        try:
            self.open()
            csv.writer(self._fh, lineterminator="\n").writerow(list(key) + outputs)
            self._fh.flush()  # a row on disk is a cell that is never computed again
        except OSError as exc:  # a full disk, a quota, a lost network file system
            self._drop()
            raise SweepError(f"cannot write the result file {self.path}: "
                             f"{exc.strerror or exc}; the rows written before are in it (a "
                             "row cut off is dropped), and a rerun computes the rest") from None
        self.done[self.layout.match(key)] = outputs

    def _drop(self):
        """Close the appending file after a failed write: what its buffer still holds is lost
        (its cell is computed again by a rerun), and the close's own failure is not raised."""
        fh, self._fh = self._fh, None
        if fh is not None:
            with contextlib.suppress(OSError):
                fh.close()

    def close(self):
        """Close the file and release its lock; a file this sweep created and left empty (no
        cell finished) is removed."""
        try:
            if self._fh is not None:
                fh, self._fh = self._fh, None
                try:
                    fh.close()
                except OSError as exc:
                    raise SweepError(f"cannot write the result file {self.path}: "
                                     f"{exc.strerror or exc}") from None
        finally:
            self._release(remove=True)


def _text_cut_off(data):
    """The text of UTF-8 ``data`` whose last character may be cut off mid-write (those bytes
    left out), else None: bytes that are no UTF-8, nor the start of a character, are not."""
    import codecs

    try:
        return codecs.getincrementaldecoder("utf-8-sig")().decode(data, final=False)
    except UnicodeDecodeError:
        return None


def _own_link(path) -> bool:
    """Whether the link ``path`` is this user's: one another user made (in a shared folder)
    is not followed to where it points, as the kernel's protected_symlinks would not."""
    try:
        return os.lstat(path).st_uid == os.geteuid()
    except (OSError, AttributeError):  # no such link now, or no user ids here
        return False


def _names_a_standard_stream(path) -> bool:
    """Whether ``path`` is the file this process's standard output or error is open on."""
    try:
        info = os.stat(path)
    except OSError:
        return False
    for fd in (1, 2):
        with contextlib.suppress(OSError):
            if os.path.samestat(info, os.fstat(fd)) and stat.S_ISREG(info.st_mode):
                return True
    return False


def _before_fork():
    _fork_waits.add(threading.get_ident())  # first: a Ctrl-C may end the wait below
    _tracking.acquire()  # no sweep is halfway through locking its result file at the fork


def _after_fork_in_parent():
    if threading.get_ident() in _fork_waits:
        _fork_waits.discard(threading.get_ident())
        with contextlib.suppress(RuntimeError):  # not taken: its wait was interrupted
            _tracking.release()


def _after_fork_in_child():
    global _tracking
    _tracking = threading.RLock()  # held by the parent's thread at the fork
    _fork_waits.clear()
    for store in list(_tracked):  # the parent's sweeps' result files: their locks stay theirs
        store._forget_in_child()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(before=_before_fork, after_in_parent=_after_fork_in_parent,
                        after_in_child=_after_fork_in_child)
