"""Compiled kernels (Numba): no I/O, no plotting, arrays in and out."""

# Numba's on-disk cache of a function is invalidated only by a change of *its own*
# source file: the integrator inlines the damper laws and the roads, so an edit of
# laws.py or roads.py alone would leave a stale integrator that runs the old laws
# (wrong forces for new law kinds). Key the caches on all kernel sources together.
import hashlib as _hashlib
from pathlib import Path as _Path


def cache_dir() -> _Path:
    """The directory Numba keeps these kernels' compiled code in, as its cache locators
    choose it for a function of this package (``NUMBA_CACHE_DIR`` if set, else
    ``__pycache__`` here if writable, else the user's cache directory); ``__pycache__`` here
    if Numba cannot be asked."""
    try:
        from numba.core.caching import FunctionCache

        return _Path(FunctionCache(cache_dir)._cache_path)  # any function of this directory: the same path
    except Exception:  # another Numba's internals: the in-tree default
        return _Path(__file__).parent / "__pycache__"


def _drop_stale_caches() -> None:
    here = _Path(__file__).parent
    digest = _hashlib.sha256(b"".join(p.read_bytes() for p in sorted(here.glob("*.py")))).hexdigest()
    cache = cache_dir()
    stamp = cache / "kernel-sources.sha256"
    try:
        if stamp.read_text() == digest:
            return
    except OSError:
        pass
    try:
        for f in list(cache.glob("*.nbi")) + list(cache.glob("*.nbc")):
            f.unlink(missing_ok=True)
        cache.mkdir(parents=True, exist_ok=True)
        stamp.write_text(digest)
    except OSError:  # read-only install: Numba then falls back to compiling in memory
        pass


_drop_stale_caches()


def is_cached() -> bool:
    """True if the integrator's compiled code is in Numba's on-disk cache (so a
    first call loads it in well under a second instead of compiling it)."""
    return any(cache_dir().glob("integrator.integrate-*.nbi"))
