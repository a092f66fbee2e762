"""Builds the kinetune extension with the project's CMake build (python/CMakeLists.txt) for the
interpreter that runs this script, so `pip install ./python` installs what `cmake --build`
puts in build/python/. Needs what the CMake build needs (scripts/setup installs it)."""
import os
import pathlib
import re
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent


def project_version():
    text = (ROOT / "CMakeLists.txt").read_text()
    return re.search(r"project\(kinetune VERSION ([0-9.]+)", text).group(1)


class CMakeExtension(Extension):
    def __init__(self, name):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build_dir = pathlib.Path(self.build_temp).resolve() / "cmake"
        subprocess.run(
            ["cmake", "-S", str(ROOT), "-B", str(build_dir), "-DCMAKE_BUILD_TYPE=Release",
             f"-DPython_EXECUTABLE={sys.executable}", "-DBUILD_TESTING=OFF",
             "-DKINETUNE_BUILD_EXAMPLES=OFF", "-DKINETUNE_BUILD_BENCH=OFF",
             "-DKINETUNE_BUILD_VALIDATION=OFF"], check=True)
        subprocess.run(["cmake", "--build", str(build_dir), "--target", "kinetune_python",
                        "-j", str(os.cpu_count() or 1)], check=True)
        built = next((build_dir / "python").glob("kinetune*.so"))
        target = pathlib.Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built, target)


setup(version=project_version(), ext_modules=[CMakeExtension("kinetune")],
      cmdclass={"build_ext": CMakeBuild}, zip_safe=False)
