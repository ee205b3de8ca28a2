"""Arithmetic the kernels need and Numba does not expose: the fused multiply-add, the cheap
base-2 logarithm and power of the integrator's step-size factor (written here: libm's log
and exp cost more and sit on the chain from one step to the next), and the step's dense
output in fused multiply-adds. No I/O.

``fma`` is LLVM's ``llvm.fma``: one rounding, as IEEE 754 defines it, so a result does not
depend on how LLVM optimised the code, and a cached and a fresh compile agree to the bit (no
fastmath, as in every kernel module).
"""

from __future__ import annotations

import math

from llvmlite import ir
from numba import njit
from numba.core import cgutils, types
from numba.extending import intrinsic

_DBL = ir.DoubleType()


@intrinsic
def fma(typingctx, a, b, c):
    """``a * b + c`` with one rounding (a float64 FMA instruction on CPUs that have one)."""

    def codegen(context, builder, signature, args):
        fn = builder.module.declare_intrinsic("llvm.fma", [_DBL], ir.FunctionType(_DBL, [_DBL, _DBL, _DBL]))
        return builder.call(fn, args)

    return types.float64(types.float64, types.float64, types.float64), codegen


@intrinsic
def _bits(typingctx, x):
    """The IEEE 754 bits of float64 ``x`` as an int64."""

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return types.int64(types.float64), codegen


@intrinsic
def _from_bits(typingctx, b):
    """The float64 whose IEEE 754 bits are int64 ``b``."""

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], _DBL)

    return types.float64(types.int64), codegen


@intrinsic
def borrowed(typingctx, a):
    """A view of array ``a`` without its reference count (a null meminfo): passed to a compiled
    call, it costs no atomic increment and decrement of the count (locked instructions, which
    stall the pipeline). Valid while ``a`` lives: only for a call that keeps no reference."""
    if not isinstance(a, types.Array):
        return None

    def codegen(context, builder, signature, args):
        return _borrowed_value(context, builder, a, args[0])

    return a(a), codegen


def _borrowed_value(context, builder, ty, value):
    """The LLVM value of :func:`borrowed` for array type ``ty``."""
    view = context.make_array(ty)(context, builder, value=value)
    view.meminfo = ir.Constant(view.meminfo.type, None)
    view.parent = ir.Constant(view.parent.type, None)
    return view._getvalue()


def inline_call(disp, args):
    """``(signature, codegen)`` of an intrinsic that calls the compiled function ``disp`` with
    arguments of types ``args`` through an always-inline call site, its arrays as
    :func:`borrowed` views. Numba then types and lowers ``disp`` once per signature and LLVM
    inlines it at each site; Numba's own ``inline='always'`` types and lowers a copy at every
    site (the install's compile time). ``disp`` must not cache (``cache=False``): code loaded
    from the cache is machine code, which LLVM cannot inline; it keeps no reference to its
    arrays."""
    argtys = tuple(types.unliteral(a) for a in args)
    disp.compile(argtys)
    cres = disp.overloads[argtys]

    def codegen(context, builder, signature, llargs):
        context.active_code_library.add_linking_library(cres.library)
        fn = context.declare_function(builder.module, cres.fndesc)
        views = [_borrowed_value(context, builder, ty, v) if isinstance(ty, types.Array) else v
                 for ty, v in zip(argtys, llargs)]
        status, res = context.call_conv.call_function(builder, fn, cres.signature.return_type, argtys, views)
        for ins in reversed(builder.block.instructions):
            if isinstance(ins, ir.CallInstr) and ins.callee is fn:
                ins.attributes.add("alwaysinline")
                break
        with cgutils.if_unlikely(builder, status.is_error):
            context.call_conv.return_status_propagate(builder, status)
        return res

    return cres.signature.return_type(*argtys), codegen


# Least-squares Chebyshev fits (numpy.polynomial, 200,001 points on [0, 1], converted to
# the power basis), written out so that every machine uses the same bits:
# log2(1 + u) to 5.1e-6 absolute, 2^u to 2.3e-7 relative (tests/test_arith.py).
LOG2_1P = (5.065333101073044e-06, 1.4423954826704726, -0.7169868747320507, 0.45385624123122464,
           -0.272353157948725, 0.11790518317473286, -0.024825606614412236)
EXP2 = (0.999999769479846, 0.6931567788172076, 0.24013168363689466, 0.055876568506320085,
        0.00894057778361156, 0.0018943786365808598)
_MANTISSA = (1 << 52) - 1
_ONE = 1023 << 52  # the bits of 1.0


@njit(cache=True, error_model="numpy", inline="always")
def log2_approx(x):
    """``log2(x)`` to 5.1e-6 for a positive normal ``x``: the exponent from the bits, the
    mantissa's logarithm by a polynomial in Estrin's scheme (half of Horner's chain of
    dependent operations, which the step-size factor waits on). 0 and subnormals give about
    -1023."""
    b = _bits(x)
    u = _from_bits((b & _MANTISSA) | _ONE) - 1.0
    c = LOG2_1P
    u2 = u * u
    p = fma(fma(fma(c[6], u2, fma(c[5], u, c[4])), u2, fma(c[3], u, c[2])), u2, fma(c[1], u, c[0]))
    return ((b >> 52) - 1023) + p


@njit(cache=True, error_model="numpy", inline="always")
def exp2_approx(z):
    """``2^z`` to 2.3e-7 relative for ``-1000 < z < 1000``: the integer part into the exponent
    bits, the fraction's power by a polynomial (Estrin's scheme, as :func:`log2_approx`)."""
    n = math.floor(z)
    u = z - n
    c = EXP2
    u2 = u * u
    p = fma(fma(fma(c[5], u, c[4]), u2, fma(c[3], u, c[2])), u2, fma(c[1], u, c[0]))
    return _from_bits(_bits(p) + (int(n) << 52))


@njit(cache=True, error_model="numpy", inline="always")
def dense(theta, y0, r2, r3, r4, r5, out):
    """A step's state at the fraction ``theta`` of it (Shampine's dense output in Hairer's DOPRI5
    form, from the coefficients ``r2..r5``) into ``out``: the one formula of the integrator's
    grid points and of its switch locations (:mod:`.integrator`, :mod:`.modes`)."""
    th1 = 1.0 - theta
    for i in range(y0.size):
        out[i] = dense_one(theta, th1, y0[i], r2[i], r3[i], r4[i], r5[i])


@njit(cache=True, error_model="numpy", inline="always")
def dense_one(theta, th1, y0, r2, r3, r4, r5):
    """One component of :func:`dense` (``th1 = 1 - theta``), from scalars."""
    return fma(theta, fma(th1, fma(theta, fma(th1, r5, r4), r3), r2), y0)
