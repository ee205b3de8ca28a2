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

import contextlib
import os
import subprocess
import sys
import time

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
        print("quartercar: compiling the kernels (about 1 minute on 2 cores; "
              "QUARTERCAR_NO_PRECOMPILE=1 skips it)", file=sys.stderr, flush=True)
        proc = subprocess.Popen([sys.executable, "-m", "quartercar.precompile"], env=env)
        with _terminal() as tty:
            t0 = time.monotonic()
            while proc.poll() is None:
                if tty is not None:  # pip hides a backend's output without -v; the terminal still shows the wait
                    tty.write(f"\rquartercar: compiling the simulation kernels, {time.monotonic() - t0:4.0f} s "
                              "(about 1 minute on 2 cores)")
                    tty.flush()
                time.sleep(1.0)
            if tty is not None:
                tty.write(f"\rquartercar: kernels compiled in {time.monotonic() - t0:.0f} s" + " " * 40 + "\n")
        if proc.returncode != 0:
            self.warn("quartercar: precompiling the kernels failed; they will be compiled on first use")


@contextlib.contextmanager
def _terminal():
    """The controlling terminal for writing, or None (CI, a pipe, no terminal)."""
    try:
        tty = open("/dev/tty", "w")
    except OSError:
        yield None
        return
    with tty:
        yield tty


setup(cmdclass={"build_py": BuildPyPrecompiled})
