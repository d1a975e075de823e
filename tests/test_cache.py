"""The book's cache of expensive runs (rik.report.cache): each result computed once per build."""
import multiprocessing
import time

import pytest

from rik.report import cache


def _slow_count(log):
    with open(log, "a") as fh:
        fh.write("computed\n")
    time.sleep(0.5)  # long enough for the other process to ask meanwhile
    return {"length": 241.0}


def _ask(build, log, out):
    cache.BUILD = build
    result = cache.memo("test", ("key",), lambda: _slow_count(log))
    with open(out, "a") as fh:
        fh.write(f"{result['length']}\n")


def test_outside_a_build_nothing_is_stored(tmp_path, monkeypatch):
    monkeypatch.setattr(cache, "BUILD", tmp_path / "missing")
    calls = []
    for _ in range(2):
        cache.memo("test", ("key",), lambda: calls.append(1) or len(calls))
    assert calls == [1, 1] and not (tmp_path / "missing").exists()


def test_two_chapters_asking_at_once_compute_it_once(tmp_path):
    build, log, out = tmp_path / "_build", tmp_path / "log", tmp_path / "out"
    build.mkdir()
    ctx = multiprocessing.get_context("fork")
    procs = [ctx.Process(target=_ask, args=(build, log, out)) for _ in range(2)]
    for p in procs:
        p.start()
    for p in procs:
        p.join(30)
        assert p.exitcode == 0
    assert log.read_text().splitlines() == ["computed"]
    assert out.read_text().splitlines() == ["241.0", "241.0"]


def test_stored_gives_what_memo_kept_and_none_before(tmp_path, monkeypatch):
    monkeypatch.setattr(cache, "BUILD", tmp_path / "_build")
    assert cache.stored("test", ("key",)) is None  # outside a build
    (tmp_path / "_build").mkdir()
    assert cache.stored("test", ("key",)) is None  # nothing computed yet: not computed here
    cache.memo("test", ("key",), lambda: {"length": 241.0})
    assert cache.stored("test", ("key",)) == {"length": 241.0}
    assert cache.stored("test", ("other",)) is None


def test_stored_waits_for_a_result_being_computed(tmp_path):
    build, log, out = tmp_path / "_build", tmp_path / "log", tmp_path / "out"
    build.mkdir()
    ctx = multiprocessing.get_context("fork")
    computing = ctx.Process(target=_ask, args=(build, log, out))
    computing.start()
    while not log.exists():  # the other process holds the lock and is computing
        time.sleep(0.01)
    cache.BUILD, saved = build, cache.BUILD
    try:
        assert cache.stored("test", ("key",)) == {"length": 241.0}
    finally:
        cache.BUILD = saved
    computing.join(30)
    assert log.read_text().splitlines() == ["computed"]


@pytest.mark.slow  # the paper's runs of one set-up, Scheme 1 node by node among them
def test_the_optimum_table_takes_the_builds_setup_runs_and_the_loops_are_the_same(
        tmp_path, monkeypatch):
    import numpy as np

    from rik.report import beyond, tables

    key = ("pendulum", 1)
    monkeypatch.setattr(cache, "BUILD", tmp_path / "_build")
    own, reused = {}, {}
    first, _ = beyond.optimum_comparison(keys=[key], schemes=own)  # no build: its own runs
    (tmp_path / "_build").mkdir()
    runs = tables.run_setup(key)  # what chapters 05 and 06 compute in a build
    again, _ = beyond.optimum_comparison(keys=[key], schemes=reused)
    for (k, method, variant), loop in reused.items():
        assert loop.options["batch"] == runs[(variant, method)].options["batch"]  # theirs
        assert np.array_equal(loop.q, own[(k, method, variant)].q)  # and the same loops
    assert own[(key, "scheme1", "table")].options["batch"] is True
    assert reused[(key, "scheme1", "table")].options["batch"] is False
    assert first.equals(again)


def test_a_stored_result_is_kept_per_arguments_and_per_source(tmp_path, monkeypatch):
    from rik.report import cache

    monkeypatch.setattr(cache, "BUILD", tmp_path / "_build")
    (tmp_path / "_build").mkdir()
    cache.memo("test", ("a",), lambda: 1)
    assert cache.memo("test", ("b",), lambda: 2) == 2  # other arguments: computed anew
    assert cache.memo("test", ("a",), lambda: 3) == 1
    # the key hashes the source files' text, not only their names
    package = tmp_path / "pkg"
    (package / "sub").mkdir(parents=True)
    (package / "sub" / "m.py").write_text("x = 1\n")
    monkeypatch.setattr(cache, "PACKAGE", package)
    before = cache._source_hash()
    (package / "sub" / "m.py").write_text("x = 2\n")
    assert cache._source_hash() != before
    assert cache.memo("test", ("a",), lambda: 4) == 4  # changed code: not the old result
