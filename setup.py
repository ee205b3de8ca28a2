"""Build hook: compile the Numba kernels while the package is built.

The metadata lives in ``pyproject.toml``; this file only extends ``build_py``.
After the sources are copied to the build directory, ``python -m
quartercar.precompile`` runs there, so Numba writes its cache (keyed on the
sources' content, the CPU and the Numba version) into the package's
``kernels/__pycache__`` and the wheel ships it. The user's first simulation
then loads the compiled code instead of compiling it.

Set ``QUARTERCAR_NO_PRECOMPILE=1`` to skip this (the kernels are then compiled
on first use). A failure here only warns: the package works either way.
"""

import os
import subprocess
import sys

from setuptools import setup
from setuptools.command.build_py import build_py


class BuildPyPrecompiled(build_py):
    def run(self):
        super().run()
        if getattr(self, "editable_mode", False) or os.environ.get("QUARTERCAR_NO_PRECOMPILE"):
            return
        env = dict(os.environ)
        env.pop("NUMBA_CACHE_DIR", None)  # the cache must land next to the sources
        env["PYTHONPATH"] = os.pathsep.join(p for p in (os.path.abspath(self.build_lib), env.get("PYTHONPATH")) if p)
        print("quartercar: compiling the kernels (about 2 minutes on 2 cores; QUARTERCAR_NO_PRECOMPILE=1 skips it)",
              file=sys.stderr, flush=True)
        done = subprocess.run([sys.executable, "-m", "quartercar.precompile"], env=env)
        if done.returncode != 0:
            self.warn("quartercar: precompiling the kernels failed; they will be compiled on first use")


setup(cmdclass={"build_py": BuildPyPrecompiled})
