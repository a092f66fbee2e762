"""Shared fixtures of the kinetune Python tests.

ctest runs them with the module of the build on PYTHONPATH and the path of that build's CLI in
KINETUNE_CLI (python/CMakeLists.txt): results from Python are compared with what `kinetune`
itself prints.
"""
import json
import os
import pathlib
import subprocess

import pytest

SOURCE_DIR = pathlib.Path(
    os.environ.get("KINETUNE_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
WEIGHTS = SOURCE_DIR / "examples" / "weights" / "reference-test-vector.txt"
PAPER_CASES = ["paper-circle", "paper-lemniscate"]


class Cli:
    """The `kinetune` command line of the same build."""

    def __init__(self, path):
        self.path = path

    def run(self, *args, check=True):
        done = subprocess.run([self.path, *map(str, args)], capture_output=True, text=True)
        if check and done.returncode != 0:
            raise AssertionError(f"kinetune {' '.join(map(str, args))} exited "
                                 f"{done.returncode}: {done.stderr}")
        return done

    def json(self, *args):
        return json.loads(self.run(*args).stdout)

    def error(self, *args):
        """The one-line message of a command that fails on bad input (exit 2)."""
        done = self.run(*args, check=False)
        assert done.returncode == 2, done.stderr
        prefix = "kinetune: error: "
        assert done.stderr.startswith(prefix), done.stderr
        return done.stderr[len(prefix):].rstrip("\n")


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("KINETUNE_CLI")
    if not path:
        pytest.skip("KINETUNE_CLI is not set (ctest sets it)")
    return Cli(path)
