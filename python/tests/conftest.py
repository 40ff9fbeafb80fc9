"""Shared fixtures of the sharc Python tests (run by ctest as `python`, or by hand:
PYTHONPATH=build/python SHARC_CLI=build/bin/sharc /usr/bin/python3 -m pytest python/tests)."""

import math
import os
import subprocess

import pytest

np = pytest.importorskip("numpy", reason="numpy is not installed (Debian: python3-numpy)")
sharc = pytest.importorskip("sharc", reason="the sharc package is not built or not on PYTHONPATH (build/python)")

SOURCE_DIR = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


@pytest.fixture(scope="session")
def cli():
    """The sharc executable of the same build; tests that compare with it skip without it."""
    path = os.environ.get("SHARC_CLI") or os.path.join(SOURCE_DIR, "build", "bin", "sharc")
    if not os.access(path, os.X_OK):
        pytest.skip(f"the sharc CLI is not built ({path}); set SHARC_CLI")
    return path


def run_cli(cli_path, *args, check=True):
    """Runs the CLI; returns the CompletedProcess (text)."""
    proc = subprocess.run([cli_path, *args], capture_output=True, text=True, cwd=SOURCE_DIR)
    if check and proc.returncode != 0:
        raise AssertionError(f"sharc {' '.join(args)} failed ({proc.returncode}): {proc.stderr}")
    return proc


@pytest.fixture(scope="session")
def sample_stream():
    return sharc.read_stream(sharc.data_path("data/sample_stream.csv"))


@pytest.fixture(scope="session")
def default_model():
    return sharc.Model.default()


def assert_same(a, b, where):
    """Equal structures; numbers to 1e-12 (JSON writes doubles to round-trip precision)."""
    if isinstance(b, dict):
        assert isinstance(a, dict) and set(a) == set(b), where
        for k in b:
            assert_same(a[k], b[k], f"{where}.{k}")
    elif isinstance(b, list):
        assert isinstance(a, list) and len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same(x, y, f"{where}[{i}]")
    elif b is None and isinstance(a, float):
        assert math.isnan(a), where  # JSON writes NaN as null
    elif isinstance(b, float) or isinstance(a, float):
        assert a == pytest.approx(b, abs=1e-12, nan_ok=True), where
    else:
        assert a == b, where
