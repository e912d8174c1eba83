"""pip's build of the package: the extension granmod._core made by the project's CMake build.

CMake configures a build folder (setuptools' build_temp, or GRANMOD_CMAKE_BUILD_DIR to reuse a
configured one), builds the target granmod_python with the interpreter pip runs, and the
extension is copied where setuptools packs it. The pure Python, the stubs and py.typed come
from python/granmod (pyproject.toml).
"""
import glob
import os
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = os.path.dirname(os.path.abspath(__file__))


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        folder = os.environ.get("GRANMOD_CMAKE_BUILD_DIR") or os.path.join(os.path.abspath(self.build_temp), "cmake")
        if not os.path.exists(os.path.join(folder, "CMakeCache.txt")):
            subprocess.run(["cmake", "-S", ROOT, "-B", folder, "-DCMAKE_BUILD_TYPE=Release",
                            "-DGRANMOD_BUILD_TESTS=OFF", "-DGRANMOD_BUILD_BENCHMARKS=OFF",
                            f"-DPython_EXECUTABLE={sys.executable}"], check=True)
        jobs = str(os.cpu_count() or 2)
        subprocess.run(["cmake", "--build", folder, "--target", "granmod_python", "-j", jobs], check=True)
        built = glob.glob(os.path.join(folder, "python", "granmod", "_core*.so"))
        if len(built) != 1:
            raise RuntimeError(f"expected one granmod/_core extension under {folder}/python, found {built}")
        target = self.get_ext_fullpath(ext.name)
        os.makedirs(os.path.dirname(target), exist_ok=True)
        shutil.copyfile(built[0], target)


setup(ext_modules=[Extension("granmod._core", sources=[])], cmdclass={"build_ext": CMakeBuild})
