import functools
import os
import sys

import pytest

import rik

# the CLI entry module runs main() on import: keep doctest collection away from it
collect_ignore = [os.path.join(os.path.dirname(rik.__file__), "__main__.py")]


@functools.lru_cache(maxsize=None)
def paper_loop(key, method, variant="described", **changes):
    """One solve of a paper set-up per session, shared by every test module that checks it."""
    st = rik.paper_setup(*key)
    return rik.solve(st.robot, st.path, st.q0, method, variant, **changes)


@pytest.fixture(scope="session")
def setups():
    return {st.key: st for st in rik.paper_setups()}


@pytest.fixture
def run_cli(tmp_path):
    """Run ``python -m rik`` in a subprocess; returns CompletedProcess."""
    import subprocess

    def run(*args, cwd=None):
        return subprocess.run([sys.executable, "-m", "rik", *args], capture_output=True,
                              text=True, cwd=cwd or tmp_path, timeout=600)

    return run

