"""The book's Sphinx extension that reads chapters in parallel (book/_ext/parallel_read.py): how
many processes, which extensions it declares safe, the order it reads documents in."""
import importlib.util
import os
import pathlib
from types import SimpleNamespace

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _extension():
    spec = importlib.util.spec_from_file_location("parallel_read_under_test",
                                                  ROOT / "book" / "_ext" / "parallel_read.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_read_processes_default_to_the_cores(monkeypatch):
    ext = _extension()
    monkeypatch.setattr(os, "cpu_count", lambda: 4)
    app = SimpleNamespace(parallel=1, extensions={})
    ext._configure(app, SimpleNamespace(book_read_processes=0))
    assert app.parallel == 4
    app = SimpleNamespace(parallel=1, extensions={})
    ext._configure(app, SimpleNamespace(book_read_processes=3))
    assert app.parallel == 3


def test_only_undeclared_known_extensions_are_declared_safe():
    ext = _extension()
    exts = {"sphinx-mathjax-offline": SimpleNamespace(parallel_read_safe=None),
            "sphinx_multitoc_numbering": SimpleNamespace(parallel_read_safe=False),
            "some_other": SimpleNamespace(parallel_read_safe=None)}
    ext._configure(SimpleNamespace(parallel=1, extensions=exts),
                   SimpleNamespace(book_read_processes=1))
    assert [e.parallel_read_safe for e in exts.values()] == [True, False, None]


def test_the_read_order_puts_named_documents_first_then_the_rest_alphabetically(monkeypatch):
    ext = _extension()
    warned = []
    monkeypatch.setattr(ext, "logger", SimpleNamespace(warning=lambda *a: warned.append(a)))
    app = SimpleNamespace(config=SimpleNamespace(book_read_order=["c", "a"]))
    env = SimpleNamespace(found_docs={"a", "b", "c", "z"})
    docnames = ["z", "b", "a", "c"]
    ext._order(app, env, docnames)
    assert docnames == ["c", "a", "b", "z"]
    # a rebuild that reads only some documents: a named document not read is no error
    docnames = ["b"]
    ext._order(app, env, docnames)
    assert docnames == ["b"] and warned == []
    app.config.book_read_order = ["nope", "a"]
    ext._order(app, env, ["a"])
    assert warned == [("book_read_order names no document %s", "nope")]


def test_the_extension_declares_itself_parallel_safe():
    ext = _extension()
    added, connected = [], []
    app = SimpleNamespace(add_config_value=lambda *a: added.append(a[:2]),
                          connect=lambda event, fn: connected.append(event))
    assert ext.setup(app) == {"parallel_read_safe": True, "parallel_write_safe": True}
    assert added == [("book_read_processes", 0), ("book_read_order", [])]
    assert connected == ["config-inited", "env-before-read-docs"]
