"""The kernels' on-disk caches are dropped when any kernel source changes, wherever Numba keeps
them: next to the sources, or in NUMBA_CACHE_DIR (where a stale integrator would otherwise
run an edited law's old code)."""

import os
import subprocess
import sys
from pathlib import Path

_PROBE = """
import os
import quartercar.kernels as k
print(k.cache_dir())
print(sorted(os.listdir(k.cache_dir())))
"""


def _run(code: str, cache: Path) -> list[str]:
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache))
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    return done.stdout.splitlines()


def test_cache_dir_is_where_numba_writes_the_kernels_with_numba_cache_dir(tmp_path):
    code = """
import numpy as np
import quartercar.kernels as k
from quartercar.kernels import roads as kr
kr.road_eval_many(np.array([0.0, 0.0]), np.zeros(3))  # compiles into Numba's cache
import os
print(k.cache_dir())
print(any(n.startswith("roads.road_eval_many-") and n.endswith(".nbi") for n in os.listdir(k.cache_dir())))
"""
    where, found = _run(code, tmp_path)
    assert Path(where).is_relative_to(tmp_path)
    assert found == "True"


def test_a_stale_stamp_in_numba_cache_dir_drops_the_compiled_files(tmp_path):
    where = Path(_run(_PROBE, tmp_path)[0])
    stamp = where / "kernel-sources.sha256"
    current = stamp.read_text()
    (where / "integrator.integrate-1.py311.nbi").write_bytes(b"stale")
    (where / "integrator.integrate-1.py311.1.nbc").write_bytes(b"stale")
    (where / "keep.txt").write_text("not a cache file")
    listed = _run(_PROBE, tmp_path)[1]  # the stamp matches: nothing is dropped
    assert "integrator.integrate-1.py311.nbi" in listed
    stamp.write_text("0" * 64)  # as after an edit of any kernel source
    listed = _run(_PROBE, tmp_path)[1]
    assert "integrator.integrate-1.py311.nbi" not in listed and "integrator.integrate-1.py311.1.nbc" not in listed
    assert "keep.txt" in listed
    assert stamp.read_text() == current
