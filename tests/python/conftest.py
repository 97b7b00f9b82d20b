"""Shared fixtures of the Python suite: the hdm executable and the project's own CMU walk."""

import os
import pathlib
import subprocess

import pytest

import hdm

SOURCE_DIR = pathlib.Path(os.environ.get("HDM_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
CMU = SOURCE_DIR / "data" / "trials" / "cmu-02_01-walk.c3d"


@pytest.fixture(scope="session")
def hdm_exe() -> str:
    exe = os.environ.get("HDM_EXECUTABLE", str(SOURCE_DIR / "build" / "hdm"))
    assert os.access(exe, os.X_OK), f"the hdm executable is not at {exe} (set HDM_EXECUTABLE)"
    return exe


@pytest.fixture(scope="session")
def cmu_path() -> str:
    assert CMU.is_file(), f"{CMU} is missing: it ships with the project"
    return str(CMU)


@pytest.fixture(scope="session")
def cmu_trial(cmu_path: str) -> hdm.Trial:
    return hdm.read(cmu_path)


@pytest.fixture(scope="session")
def cmu_analysis(cmu_trial: hdm.Trial) -> hdm.Analysis:
    return hdm.analyze(cmu_trial, mass_kg=70)


def run_hdm(exe: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([exe, *args], capture_output=True, text=True, check=False)
