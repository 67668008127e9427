"""Shared fixtures of the Python tests (ctest runs each test function; see tests/python/CMakeLists.txt).

STRATA_EXE names the strata command and STRATA_SOURCE_DIR the source tree; PYTHONPATH leads to
the module being tested (the build tree's, or an installed one).
"""

import os
import pathlib
import subprocess

import pytest


@pytest.fixture(scope="session")
def source_dir() -> pathlib.Path:
    return pathlib.Path(os.environ.get("STRATA_SOURCE_DIR",
                                       pathlib.Path(__file__).resolve().parents[2]))


@pytest.fixture(scope="session")
def strata_exe() -> str:
    exe = os.environ.get("STRATA_EXE")
    if not exe:
        pytest.skip("STRATA_EXE is not set")
    return exe


@pytest.fixture()
def run_cli(strata_exe):
    """Runs the strata command; returns the finished process (check=False)."""

    def run(*args, cwd=None):
        return subprocess.run([strata_exe, *map(str, args)], cwd=cwd, capture_output=True,
                              text=True, timeout=600)

    return run
