"""Sharing the book's expensive runs between its pages within one build.

Several pages need the same loops (every preset of every set-up of the paper). During a book
build (when the repository's ``_build`` directory exists) :func:`memo` keeps each result in
``_build/.rik-cache``, under a key that includes a hash of rik's own source files: a result is
reused only by code identical to the code that computed it, and ``rm -rf _build`` (what
``make book`` does) starts from nothing. Outside a build nothing is stored.
"""
from __future__ import annotations

import hashlib
import os
import pickle
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1]
BUILD = PACKAGE.parent / "_build"


def _source_hash() -> str:
    h = hashlib.sha256()
    for path in sorted(PACKAGE.rglob("*.py")):
        h.update(path.relative_to(PACKAGE).as_posix().encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


def _store(name: str, args: tuple) -> Path:
    key = hashlib.sha256(repr((_source_hash(), name, args)).encode()).hexdigest()[:24]
    store = BUILD / ".rik-cache" / f"{name}-{key}.pickle"
    store.parent.mkdir(parents=True, exist_ok=True)
    return store


def stored(name: str, args: tuple):
    """What :func:`memo` keeps for (name, args) in this build, or None if nothing is kept.

    If another process is computing it (holds its lock), waits for it. For a page that can use
    a result when another page has computed it, and otherwise computes something cheaper of
    its own.
    """
    if not BUILD.is_dir():
        return None
    import fcntl

    store = _store(name, args)
    with open(store.with_suffix(".lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not store.exists():
            return None
        with store.open("rb") as fh:
            return pickle.load(fh)


def memo(name: str, args: tuple, compute):
    """``compute()``, or its stored result for (name, args) from earlier in the same build.

    The book's chapters may execute in parallel processes (book/_ext/parallel_read.py): a
    chapter that asks for a result another one is computing waits for it (a lock file per
    result) instead of computing it a second time.
    """
    if not BUILD.is_dir():
        return compute()
    import fcntl

    store = _store(name, args)
    with open(store.with_suffix(".lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file closes
        if store.exists():
            with store.open("rb") as fh:
                return pickle.load(fh)
        result = compute()
        tmp = store.with_suffix(f".{os.getpid()}.tmp")
        with tmp.open("wb") as fh:
            pickle.dump(result, fh)
        tmp.replace(store)  # atomic: a reader without the lock sees the whole file or none
        return result
