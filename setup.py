"""`pip install .`: the module is built by the project's CMake (the same target the README's scripts
build), then packaged with python/hdm. HDM_CMAKE_BUILD_DIR reuses a configured build tree (fast);
otherwise a fresh one is configured under pip's build folder, without tests and benchmarks."""

import os
import pathlib
import re
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = pathlib.Path(__file__).resolve().parent
VERSION = re.search(r"project\(hdm VERSION ([0-9.]+)", (ROOT / "CMakeLists.txt").read_text()).group(1)


class CMakeBuild(build_ext):
    def build_extension(self, ext: Extension) -> None:
        build = pathlib.Path(os.environ.get("HDM_CMAKE_BUILD_DIR") or pathlib.Path(self.build_temp).resolve() / "cmake")
        if not (build / "CMakeCache.txt").exists():
            subprocess.run(
                ["cmake", "-S", str(ROOT), "-B", str(build), "-DCMAKE_BUILD_TYPE=RelWithDebInfo", "-DHDM_BUILD_TESTS=OFF",
                 "-DHDM_BUILD_BENCHMARKS=OFF", f"-DPython_EXECUTABLE={sys.executable}"],
                check=True,
            )
        subprocess.run(["cmake", "--build", str(build), "--target", "hdm_python", "-j", str(os.cpu_count() or 1)], check=True)
        built = sorted((build / "python" / "hdm").glob("_hdm*.so"))
        if not built:
            raise RuntimeError(f"the CMake build in {build} made no python/hdm/_hdm*.so")
        target = pathlib.Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(built[0], target)


setup(
    version=VERSION,
    packages=["hdm"],
    package_dir={"hdm": "python/hdm"},
    package_data={"hdm": ["*.pyi", "py.typed"]},
    ext_modules=[Extension("hdm._hdm", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    zip_safe=False,
    # setuptools' own build folders, inside the CMake build tree (ignored by git)
    options={"build": {"build_base": "build/setuptools"}, "egg_info": {"egg_base": "build/setuptools"}},
)
