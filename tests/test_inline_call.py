"""kernels.arith.inline_call and borrowed: a compiled function called through an always-inline
call site computes what a direct call computes, LLVM inlines it, and borrowed views share
their array's memory."""

import numpy as np
from numba import njit
from numba.extending import intrinsic

from quartercar.kernels.arith import borrowed, inline_call


@njit(cache=False)
def _callee(a, x, out):
    # large enough that LLVM's own cost model does not inline a plain call of it
    s = 0.0
    for i in range(a.size):
        s += a[i] * x
        out[i] = a[i] + x
    for k in range(1, 9):
        for i in range(a.size):
            if a[i] > k * x:
                s += np.sin(a[i] / k) * np.cos(x * k) + np.exp(-abs(a[i] - k))
            elif a[i] < -k * x:
                s -= np.log1p(abs(a[i]) * k) * np.tanh(x)
            else:
                s += np.sqrt(abs(a[i] * x + k)) ** 1.5
    return s, a.size


@intrinsic
def _callee_inlined(typingctx, a, x, out):
    return inline_call(_callee, (a, x, out))


@njit(cache=False)
def _through_intrinsic(a, x, out):
    return _callee_inlined(a, x, out)


@njit(cache=False)
def _direct(a, x, out):
    return _callee(a, x, out)


@njit(cache=False)
def _write_through_borrowed(a):
    b = borrowed(a)
    b[1] = -7.0
    return b[0] + b.size, a[1]


def test_inline_call_computes_what_the_direct_call_computes():
    a = np.linspace(-1.0, 2.0, 7)
    out1 = np.zeros(7)
    out2 = np.zeros(7)
    r1 = _through_intrinsic(a, 0.3, out1)
    r2 = _direct(a, 0.3, out2)
    assert r1 == r2  # the same operations in the same order: the same bits
    assert r1[1] == 7 and np.isfinite(r1[0]) and r1[0] != 0.0
    assert np.array_equal(out1, out2) and np.array_equal(out1, a + 0.3)


def test_inline_call_is_inlined_by_llvm():
    a, out = np.ones(3), np.zeros(3)
    _through_intrinsic(a, 1.0, out)
    _direct(a, 1.0, out)
    callee = _callee.overloads[_callee.signatures[0]].fndesc.mangled_name
    (sig,) = _through_intrinsic.signatures
    calls = [ln for ln in _through_intrinsic.inspect_llvm(sig).splitlines() if " call " in ln and callee in ln]
    assert calls == []
    # the plain call is not inlined (else this test would not tell the two apart)
    (sig,) = _direct.signatures
    assert any(" call " in ln and callee in ln for ln in _direct.inspect_llvm(sig).splitlines())


def test_borrowed_view_shares_the_memory():
    a = np.array([2.0, 3.0, 4.0])
    first, second = _write_through_borrowed(a)
    assert first == 2.0 + 3
    assert second == -7.0 and a[1] == -7.0
