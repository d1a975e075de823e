title: "rik: repeatable inverse kinematics by the elastic band"
author: the rik developers
copyright: "2026"
only_build_toc_files: true
exclude_patterns: [".venv", "_build", "tests", "rik", "README.md", ".pytest_cache", ".hypothesis", "**.ipynb_checkpoints"]

execute:
  execute_notebooks: force
  raise_on_error: true
  allow_errors: false
  timeout: 300
  stderr_output: show

parse:
  myst_enable_extensions:
    - amsmath
    - colon_fence
    - dollarmath
    - linkify
    - substitution

html:
  use_download_button: true
  use_repository_button: false
  home_page_in_navbar: true

launch_buttons:
  notebook_interface: classic
  binderhub_url: ""
  colab_url: ""
  thebe: false

bibtex_bibfiles:
  - book/references.bib

latex:
  # its extension turns numfig back on for every builder (the numfig: false below)
  use_jupyterbook_latex: false
  latex_documents:
    targetname: rik.tex

sphinx:
  extra_extensions:
    - sphinx-mathjax-offline
    - sphinx.ext.autodoc
    - sphinx.ext.napoleon
  # the chapters are read (executed) in parallel processes, one per core (book/_ext)
  local_extensions:
    parallel_read: book/_ext
  config:
    book_read_processes: 0
    # no "Fig. N" of the book's own: the paper's figure numbers are the ones the text cites,
    # and each caption says which of them it draws again
    numfig: false
    # with two processes, the first seven documents are one process's share and the last seven
    # the other's (about 65 and 67 s of execution on this machine): the chapters that sweep on
    # a local Dask cluster (08, 09, open-points) in one share, so that their workers do not
    # compete; 07-optimal and 10-report after 05 and 06, whose loops they reuse (and wait for)
    book_read_order: [book/05-pendulum, book/06-puma, book/07-optimal, book/10-report,
                      book/01-introduction, book/03-elastic-band, book/04-models-paths,
                      book/api, book/index, book/references,
                      book/08-extensions, book/09-real-arm, book/02-newton,
                      book/open-points]
    napoleon_google_docstring: false
    napoleon_numpy_docstring: true
    napoleon_use_ivar: true
    autodoc_typehints: none
    autodoc_member_order: bysource
    # the types named in numpydoc docstrings (ndarray, float, Loop, ...) are words, not links;
    # the API page's explicit {py:func} and {py:class} references stay checked
    # and modules, data and attributes named in docstrings are not all on the API page
    nitpick_ignore_regex: [["py:class", ".*"], ["py:obj", ".*"], ["py:mod", ".*"],
                           ["py:data", ".*"], ["py:attr", ".*"]]
    html_show_copyright: true
    html_static_path: [book/_static]
    html_css_files: [rik.css]
    nb_merge_streams: true
    suppress_warnings: []
