"""Read the book's pages, and so execute its chapters, in parallel processes.

Jupyter Book 1.x builds with one process and offers no ``-j``; Sphinx reads documents in
parallel when its application is given more than one process and every extension declares
that reading in parallel is safe. This extension does both, from the configuration value
``book_read_processes`` (0, the default: one process per core).

Sphinx splits the documents into as many chunks as processes, in alphabetical order: the
first of two processes executes chapters 1 to 7, which compute the paper's loops that
chapters 10 and open-points usually find in the build's cache by the time they run
(rik.report.cache; a chapter that comes first computes them itself).

Three of Jupyter Book's extensions declare nothing. None of them keeps state while a document
is read, so they are declared safe here, each for the reason below; any other extension that
is undeclared or unsafe still makes Sphinx read serially (with its own warning).
"""
from __future__ import annotations

import os

SAFE_UNDECLARED = {
    "sphinx-mathjax-offline": "it copies MathJax's files when the build has finished",
    "sphinx_multitoc_numbering": "it numbers sections after reading, in the main process",
    "sphinx_jupyterbook_latex": "its transforms act on one document at a time, for LaTeX",
}


def _configure(app, config):
    processes = config.book_read_processes or os.cpu_count() or 1
    if processes > 1:
        app.parallel = processes
    for name in SAFE_UNDECLARED:
        ext = app.extensions.get(name)
        if ext is not None and ext.parallel_read_safe is None:
            ext.parallel_read_safe = True


def setup(app):
    app.add_config_value("book_read_processes", 0, "", int)
    app.connect("config-inited", _configure)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
