"""Compiled kernels (Numba): no I/O, no plotting, arrays in and out."""

# Numba's on-disk cache of a function is invalidated only by a change of *its own*
# source file: the integrator inlines the damper laws and the roads, so an edit of
# laws.py or roads.py alone would leave a stale integrator that runs the old laws
# (wrong forces for new law kinds). Key the caches on all kernel sources together.
import hashlib as _hashlib
from pathlib import Path as _Path


def _drop_stale_caches() -> None:
    here = _Path(__file__).parent
    digest = _hashlib.sha256(b"".join(p.read_bytes() for p in sorted(here.glob("*.py")))).hexdigest()
    cache = here / "__pycache__"
    stamp = cache / "kernel-sources.sha256"
    try:
        if stamp.read_text() == digest:
            return
    except OSError:
        pass
    try:
        for f in list(cache.glob("*.nbi")) + list(cache.glob("*.nbc")):
            f.unlink(missing_ok=True)
        cache.mkdir(exist_ok=True)
        stamp.write_text(digest)
    except OSError:  # read-only install: Numba then falls back to compiling in memory
        pass


_drop_stale_caches()


def is_cached() -> bool:
    """True if the integrator's compiled code is in Numba's on-disk cache (so a
    first call loads it in well under a second instead of compiling it)."""
    cache = _Path(__file__).parent / "__pycache__"
    return any(cache.glob("integrator.integrate-*.nbi"))
