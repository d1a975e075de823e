"""The book's cache of expensive runs (rik.report.cache): each result computed once per build."""
import multiprocessing
import time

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
