"""Sweeps on a real Dask cluster on loopback: identical to local runs, bit for
bit; an unreachable scheduler is a clear, fast error."""

from __future__ import annotations

import contextlib
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pandas as pd
import pytest

from quartercar.errors import InputError
from quartercar.studies import sweep as sw
from conftest import PKG_PATH

distributed = pytest.importorskip("distributed")

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def cluster():
    c = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                 dashboard_address=None, silence_logs=40)
    yield c
    c.close()


def _spec():
    return sw.spec_from_dict({"base": {"scenario": "paper", "damper": "piecewise"},
                              "sweep": {"samples": 24, "seed": 5, "chunk_size": 5},
                              "parameters": {"k_s": {"min": 15e3, "max": 40e3}, "c_c2": {"min": 300.0, "max": 3000.0},
                                             "m_s": {"values": [400.0, 476.0]}}})


def test_dask_results_identical_to_local(tmp_path, cluster):
    s = _spec()
    local = sw.run_sweep(s, tmp_path / "local.csv", progress=False)
    remote = sw.run_sweep(s, tmp_path / "dask.csv", scheduler=cluster.scheduler_address, progress=False)
    assert len(local) == 48
    a, b = local.to_numpy(dtype=float), remote.to_numpy(dtype=float)
    assert a.tobytes() == b.tobytes()  # bit for bit
    assert (tmp_path / "local.csv").read_bytes() == (tmp_path / "dask.csv").read_bytes()


def test_cli_with_scheduler(tmp_path, cluster):
    env = {"PYTHONPATH": PKG_PATH, "PATH": "/usr/bin:/bin"}
    args = [sys.executable, "-m", "quartercar", "sweep", str(ROOT / "examples" / "sweep_linear.toml"),
            "--samples", "12", "--no-progress"]
    r1 = subprocess.run(args + ["--out", str(tmp_path / "a.parquet"), "--scheduler", cluster.scheduler_address],
                        capture_output=True, text=True, env=env, timeout=300)
    assert r1.returncode == 0, r1.stderr
    r2 = subprocess.run(args + ["--out", str(tmp_path / "b.parquet")], capture_output=True, text=True, env=env,
                        timeout=300)
    assert r2.returncode == 0, r2.stderr
    # bit for bit: the workers may run a freshly compiled kernel and this process
    # a cached one (or the reverse); the kernels use IEEE arithmetic so that this
    # cannot change a result (see test_kernel_has_no_fastmath)
    a, b = pd.read_parquet(tmp_path / "a.parquet"), pd.read_parquet(tmp_path / "b.parquet")
    assert list(a.columns) == list(b.columns)
    assert a.to_numpy(dtype=float).tobytes() == b.to_numpy(dtype=float).tobytes()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_unreachable_scheduler_is_a_fast_clear_error(tmp_path):
    addr = f"tcp://127.0.0.1:{_free_port()}"  # nothing listens there
    env = {"PYTHONPATH": PKG_PATH, "PATH": "/usr/bin:/bin"}
    out = tmp_path / "r.csv"
    t0 = time.monotonic()
    r = subprocess.run([sys.executable, "-m", "quartercar", "sweep", str(ROOT / "examples" / "sweep_linear.toml"),
                        "--samples", "4", "--out", str(out), "--scheduler", addr],
                       capture_output=True, text=True, env=env, timeout=120)
    elapsed = time.monotonic() - t0
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "'--scheduler'" in lines[0] and addr in lines[0], r.stderr
    assert elapsed < sw.CONNECT_TIMEOUT + 15  # the connect timeout plus interpreter start-up
    assert not out.exists() and not sw.chunk_dir(out).exists()


def test_bad_scheduler_address():
    for bad in ("localhost", "inproc://127.0.0.1/1/1", "tls://127.0.0.1:8786", "tcp://127.0.0.1:99999",
                "tcp://127.0.0.1"):
        with pytest.raises(InputError, match="'--scheduler' must be a TCP address tcp://host:port"):
            sw.connect(bad)


@contextlib.contextmanager
def _server(kind: str):
    """A TCP server on loopback that is not a Dask scheduler: ``silent`` accepts
    and says nothing, ``http`` is an HTTP server, ``banner`` greets with text."""
    if kind == "http":
        import http.server

        srv = http.server.ThreadingHTTPServer(("127.0.0.1", 0), http.server.SimpleHTTPRequestHandler)
        th = threading.Thread(target=srv.serve_forever, daemon=True)
        th.start()
        try:
            yield f"tcp://127.0.0.1:{srv.server_address[1]}"
        finally:
            srv.shutdown()
            srv.server_close()
        return
    lsock = socket.socket()
    lsock.bind(("127.0.0.1", 0))
    lsock.listen(8)
    stop = threading.Event()
    conns = []

    def serve():
        lsock.settimeout(0.1)
        while not stop.is_set():
            try:
                c, _ = lsock.accept()
            except OSError:
                continue
            conns.append(c)
            if kind == "banner":
                c.sendall(b"SSH-2.0-OpenSSH_9.6\r\n" * 4)

    th = threading.Thread(target=serve, daemon=True)
    th.start()
    try:
        yield f"tcp://127.0.0.1:{lsock.getsockname()[1]}"
    finally:
        stop.set()
        th.join()
        for c in conns:
            c.close()
        lsock.close()


@pytest.mark.parametrize("kind", ["silent", "http", "banner"])
def test_a_server_that_is_not_a_scheduler_is_refused_within_the_timeout(kind):
    with _server(kind) as addr:
        t0 = time.monotonic()
        with pytest.raises(InputError) as e:
            sw.connect(addr, timeout=1.0)
        elapsed = time.monotonic() - t0
    msg = str(e.value)
    assert "'--scheduler'" in msg and addr in msg and "is not a Dask scheduler" in msg and "\n" not in msg
    assert elapsed < 1.0 + 0.5


def test_cli_refuses_silent_and_http_servers_in_one_line(tmp_path):
    env = {"PYTHONPATH": PKG_PATH, "PATH": "/usr/bin:/bin"}

    def run(addr, out):
        t0 = time.monotonic()
        r = subprocess.run([sys.executable, "-m", "quartercar", "sweep", str(ROOT / "examples" / "sweep_linear.toml"),
                            "--samples", "4", "--out", str(out), "--scheduler", addr], capture_output=True, text=True,
                           env=env, timeout=120)
        return r, time.monotonic() - t0

    for kind in ("silent", "http"):
        out = tmp_path / f"{kind}.csv"
        # the same command refused before any connection: start-up and spec reading at this moment's load
        base, start_up = run("tcp://127.0.0.1", out)
        assert base.returncode == 2 and "must be a TCP address" in base.stderr
        with _server(kind) as addr:
            r, elapsed = run(addr, out)
        lines = r.stderr.strip().splitlines()
        assert r.returncode == 2 and len(lines) == 1, r.stderr
        assert "is not a Dask scheduler" in lines[0] and addr in lines[0]
        assert elapsed < start_up + sw.CONNECT_TIMEOUT + 5, (elapsed, start_up)
        assert not out.exists() and not sw.chunk_dir(out).exists()


def test_probe_accepts_a_real_scheduler(cluster):
    with sw.connect(cluster.scheduler_address) as client:
        assert client.scheduler_info()["address"] == cluster.scheduler_address
