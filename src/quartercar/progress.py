"""Progress on stderr: a tqdm bar in a terminal, one plain line per step elsewhere.

A bar redrawn with carriage returns is unreadable in a log file or a CI job,
and tqdm's own ``disable=None`` shows nothing at all there; a long run must
still say that it is alive, so outside a terminal each step prints a line.
"""

from __future__ import annotations

import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator


def _is_terminal(stream) -> bool:
    isatty = getattr(stream, "isatty", None)
    return isatty is not None and isatty()


def progress_bar(iterable: Iterable, desc: str, unit: str = "step", total: int | None = None,
                 stream=None) -> Iterator:
    """Iterate ``iterable`` showing progress on ``stream`` (default: stderr).

    A terminal gets a :class:`tqdm.tqdm` bar; anything else one line per
    finished step: ``"<desc>: <i>/<total> <unit> done (<s> s)"``.
    """
    stream = sys.stderr if stream is None else stream
    if total is None:
        try:
            total = len(iterable)  # type: ignore[arg-type]
        except TypeError:
            total = None
    if _is_terminal(stream):
        from tqdm import tqdm

        yield from tqdm(iterable, desc=desc, unit=unit, total=total, file=stream)
        return
    yield from _lines(iterable, desc, unit, total, stream)


def _lines(iterable, desc, unit, total, stream):
    t0 = time.perf_counter()
    of = f"/{total}" if total is not None else ""
    for i, item in enumerate(iterable, 1):
        yield item
        print(f"{desc}: {i}{of} {unit} done ({time.perf_counter() - t0:.1f} s)", file=stream, flush=True)


class TimeProgress:
    """While the ``with`` block runs, report ``now()`` (s simulated, of ``total``) on
    ``stream`` from a thread: nothing if the block ends within ``after`` s; then a tqdm
    bar in a terminal, elsewhere one line every ``every`` s. For work that cannot call
    back, such as a compiled kernel writing the time it has reached into an array."""

    def __init__(self, now: Callable[[], float], total: float, desc: str, after: float = 2.0,
                 every: float = 10.0, stream=None) -> None:
        self.now, self.total, self.desc, self.after, self.every = now, total, desc, after, every
        self.stream = sys.stderr if stream is None else stream
        self.done = threading.Event()
        self.thread = threading.Thread(target=self._report, name="quartercar-progress", daemon=True)

    def __enter__(self):
        self.thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self.done.set()
        self.thread.join()

    def _report(self) -> None:
        t0 = time.perf_counter()
        if self.done.wait(self.after):
            return
        if _is_terminal(self.stream):
            from tqdm import tqdm

            fmt = "{desc}: {percentage:3.0f}%|{bar}| {n:.4g}/{total:.4g} s simulated [{elapsed}<{remaining}]"
            with tqdm(total=self.total, desc=self.desc, file=self.stream, bar_format=fmt) as bar:
                while True:
                    bar.update(self.now() - bar.n)
                    if self.done.wait(0.5):
                        return
        while True:
            now = self.now()
            print(f"{self.desc}: t = {now:.6g} of {self.total:.6g} s ({100.0 * now / self.total:.1f} %, "
                  f"{time.perf_counter() - t0:.1f} s)", file=self.stream, flush=True)
            if self.done.wait(self.every):
                return
