"""Fixtures of the Python module's tests: the command line to compare with."""

import json
import os
import subprocess

import pytest

EXE = os.environ.get("SJACERT_EXE", os.path.join("build", "sjacert"))
SOURCE_DIR = os.environ.get("SJACERT_SOURCE_DIR", os.path.dirname(os.path.dirname(os.path.dirname(__file__))))


def run_cli(*args, codes=(0, 1)):
    """Runs the program; returns (exit code, stdout, stderr)."""
    p = subprocess.run([EXE, *map(str, args)], capture_output=True, text=True, timeout=120)
    assert p.returncode in codes, f"sjacert {' '.join(map(str, args))}: exit {p.returncode}\n{p.stderr}"
    return p.returncode, p.stdout, p.stderr


def unstamped(document):
    """A document without the version stamp of the program that wrote it (the commit of a
    checkout with changes is stamped when the build is configured)."""
    return {k: v for k, v in document.items() if k != "sjacert"}


def cli_json(*args, codes=(0, 1)):
    """The JSON document a command prints with --json (without its version stamp)."""
    return unstamped(json.loads(run_cli(*args, "--json", codes=codes)[1]))


def doc(result):
    """A result's document, as cli_json gives the command's."""
    return unstamped(result.to_dict())


@pytest.fixture(scope="session")
def bantam():
    import sjacert

    return sjacert.Scenario.preset("bantam")
