"""`pip install .` from the checkout: offline, into a venv that sees Debian's numpy, reusing the
project's CMake build tree (a fresh one would rebuild the library)."""

import os
import pathlib
import subprocess
import sys

SOURCE = pathlib.Path(os.environ.get("HDM_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))


def test_pip_install_from_the_checkout(tmp_path):
    import hdm

    build = pathlib.Path(hdm.__file__).resolve().parents[2]  # build/python/hdm/__init__.py -> build
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", str(venv)], check=True)
    python = str(venv / "bin" / "python")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["HDM_CMAKE_BUILD_DIR"] = str(build)
    r = subprocess.run(
        [python, "-m", "pip", "install", "--no-build-isolation", "--no-deps", "--no-index", "--quiet", str(SOURCE)],
        capture_output=True, text=True, env=env, cwd=tmp_path,
    )
    assert r.returncode == 0, r.stdout + r.stderr
    r = subprocess.run([python, "-c", "import hdm; print(hdm.__file__); print(hdm.__version__); print(hdm.Model.default().dof_count)"],
                       capture_output=True, text=True, env=env, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    where, version, dofs = r.stdout.split()
    assert where.startswith(str(venv)), where
    assert version == hdm.__version__ and dofs == "48"
    installed = pathlib.Path(where).parent
    assert (installed / "_hdm.pyi").is_file() and (installed / "py.typed").is_file()
