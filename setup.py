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
import threading
import time

from setuptools import setup
from setuptools.command.build_py import build_py

#: the compile time to expect (measured: 330 s of CPU on 2 cores)
ESTIMATE = "a few minutes on 2 cores, more on a busy machine"


class BuildPyPrecompiled(build_py):
    def run(self):
        super().run()
        if getattr(self, "editable_mode", False) or os.environ.get("QUARTERCAR_NO_PRECOMPILE"):
            return
        env = dict(os.environ)
        env.pop("NUMBA_CACHE_DIR", None)  # the cache must land next to the sources
        env["PYTHONPATH"] = os.pathsep.join(p for p in (os.path.abspath(self.build_lib), env.get("PYTHONPATH")) if p)
        print(f"quartercar: compiling the kernels ({ESTIMATE}; QUARTERCAR_NO_PRECOMPILE=1 skips it)",
              file=sys.stderr, flush=True)
        proc = subprocess.Popen([sys.executable, "-m", "quartercar.precompile"], env=env, stderr=subprocess.PIPE,
                                text=True, bufsize=1)
        step = ["the kernels"]
        lines = []
        with _terminal() as tty:
            def read():  # the step precompile() is at, from its progress lines
                for line in proc.stderr:
                    lines.append(line)
                    if tty is None:  # no terminal (CI, a pipe): the plain lines, as they come
                        sys.stderr.write(line)
                        sys.stderr.flush()
                    if line.startswith("quartercar: compiling "):
                        step[0] = line[len("quartercar: compiling "):].split(" (")[0]

            reader = threading.Thread(target=read, daemon=True)
            reader.start()
            t0 = time.monotonic()
            while proc.poll() is None:
                if tty is not None:  # pip hides a backend's output without -v; the terminal still shows the wait
                    tty.write(f"\rquartercar: compiling {step[0]}, {time.monotonic() - t0:4.0f} s ({ESTIMATE})"
                              + " " * 10)
                    tty.flush()
                time.sleep(1.0)
            reader.join(5.0)
            if tty is not None:
                tty.write(f"\rquartercar: kernels compiled in {time.monotonic() - t0:.0f} s" + " " * 60 + "\n")
                sys.stderr.writelines(lines)  # after the status line, for the log (pip -v)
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
