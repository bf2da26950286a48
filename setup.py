"""Builds vklabel._core and vklabel._jobs with the project's CMake (pyproject.toml has the rest).

The build folder is $VKLABEL_BUILD_DIR, default build/python-package; an existing one is built
as it is configured (so `VKLABEL_BUILD_DIR=build pip install --no-build-isolation .` reuses a
development build), a new one is configured Release, without tests, for this Python."""
import os
import shutil
import subprocess
import sys
import sysconfig

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = os.path.dirname(os.path.abspath(__file__))
TARGETS = {"vklabel._core": "vklabel_python", "vklabel._jobs": "vklabel_python_jobs"}


class CMakeBuild(build_ext):
    def run(self):
        build = os.path.abspath(os.environ.get("VKLABEL_BUILD_DIR", os.path.join(ROOT, "build", "python-package")))
        if not os.path.isfile(os.path.join(build, "CMakeCache.txt")):
            generator = ["-G", "Ninja"] if shutil.which("ninja") else []
            self._run(["cmake", "-S", ROOT, "-B", build, *generator, "-DCMAKE_BUILD_TYPE=Release",
                       "-DVKLABEL_BUILD_TESTS=OFF", "-DVKLABEL_BUILD_PYTHON=ON", f"-DPython3_EXECUTABLE={sys.executable}"])
        jobs = os.environ.get("VKLABEL_BUILD_JOBS", str(os.cpu_count() or 1))
        self._run(["cmake", "--build", build, "-j", jobs, "--target", *TARGETS.values()])
        suffix = sysconfig.get_config_var("EXT_SUFFIX")
        for ext in self.extensions:
            built = os.path.join(build, "python", "vklabel", ext.name.split(".")[-1] + suffix)
            if not os.path.isfile(built):
                sys.exit(f"{built}: not built; {build} may be configured for another Python than {sys.executable} "
                         f"(its Python3_EXECUTABLE in CMakeCache.txt): set VKLABEL_BUILD_DIR to a new folder")
            target = self.get_ext_fullpath(ext.name)
            os.makedirs(os.path.dirname(target), exist_ok=True)
            shutil.copyfile(built, target)

    def _run(self, command):
        print(" ".join(command), flush=True)
        subprocess.check_call(command)


# setuptools' own folders go under build/ beside the CMake build, not into it.
setup(ext_modules=[Extension(name, sources=[]) for name in TARGETS], cmdclass={"build_ext": CMakeBuild},
      options={"build": {"build_base": os.path.join("build", "python-setuptools")}})
