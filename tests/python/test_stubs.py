"""The shipped stubs (.pyi) agree with the module: mypy's stubtest, and mypy on the examples."""

import os
import pathlib
import subprocess
import sys

import pytest

import hdm

SOURCE = pathlib.Path(os.environ.get("HDM_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))


@pytest.mark.parametrize("module", ["hdm", "hdm._hdm"])
def test_stubtest_finds_no_difference(module):
    r = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", module, "--allowlist", str(SOURCE / "python" / "stubtest-allowlist.txt")],
        capture_output=True, text=True, env={**os.environ, "MYPY_CACHE_DIR": "/dev/null"},
    )
    assert r.returncode == 0, r.stdout + r.stderr


def test_the_examples_type_check_against_the_stubs():
    examples = sorted(str(p) for p in (SOURCE / "examples" / "python").glob("*.py"))
    assert examples
    r = subprocess.run(
        [sys.executable, "-m", "mypy", "--ignore-missing-imports", "--no-incremental", "--cache-dir=/dev/null", *examples],
        capture_output=True, text=True,
    )
    assert r.returncode == 0, r.stdout + r.stderr


def test_every_public_name_is_in_the_stubs():
    stub = (pathlib.Path(hdm.__file__).parent / "_hdm.pyi").read_text()
    for name in hdm.__all__:
        assert f" {name}" in stub or f"{name}:" in stub, name
