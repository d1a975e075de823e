"""Read the book's pages, and so execute its chapters, in parallel processes.

Jupyter Book 1.x builds with one process and offers no ``-j``; Sphinx reads documents in
parallel when its application is given more than one process and every extension declares
that reading in parallel is safe. This extension does both, from the configuration value
``book_read_processes`` (0, the default: one process per core).

Sphinx cuts the list of documents into one piece per process and gives each process a piece.
``book_read_order`` (a list of document names) sets that list's order, so that each piece
takes about the same time; documents it does not name follow, in alphabetical order. A
chapter that needs a result another one is computing waits for it (rik.report.cache).

Three of Jupyter Book's extensions declare nothing. None of them keeps state while a document
is read, so they are declared safe here, each for the reason below; any other extension that
is undeclared or unsafe still makes Sphinx read serially (with its own warning).
"""
from __future__ import annotations

import os

from sphinx.util import logging

logger = logging.getLogger(__name__)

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


def _order(app, env, docnames):
    """Put the documents to read in the order of ``book_read_order`` (in place)."""
    order = list(app.config.book_read_order)
    unknown = [name for name in order if name not in env.found_docs]
    if unknown:
        logger.warning("book_read_order names no document %s", ", ".join(unknown))
    rank = {name: k for k, name in enumerate(order)}
    docnames.sort(key=lambda name: (rank.get(name, len(rank)), name))


def setup(app):
    app.add_config_value("book_read_processes", 0, "", int)
    app.add_config_value("book_read_order", [], "", list)
    app.connect("config-inited", _configure)
    app.connect("env-before-read-docs", _order)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
