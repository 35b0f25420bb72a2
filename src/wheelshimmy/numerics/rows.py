"""Rows of four doubles as SIMD vectors inside numba-compiled code.

A small linear system's propagation (``W' = A(t) W`` with 4 x 4 W, the
Floquet kernels) spends its time in row operations ``a x + b y + ...`` on
rows of four doubles.  Written as scalar tuples they compile to scalar
code: numba has no SIMD type, and it runs LLVM with the SLP vectorizer off
(``NUMBA_SLP_VECTORIZE`` defaults to 0, a process-wide setting this
package must not change for its users).  These intrinsics emit the row
operations as ``<4 x double>`` fused multiply-adds (``llvm.fma.v4f64``):
a row is a numba ``UniTuple(float64, 4)`` at the boundary, and LLVM folds
the element moves between consecutive calls, so the rows stay in vector
registers.  On a CPU without 4-wide FMA, LLVM splits the vectors and the
results are the same to round-off.

Measured on the nested RK4 monodromy of `wheelshimmy.floquet` (2-core AMD
EPYC, znver3): 47 ns per fine step against 110 ns for the same code with
scalar tuples and ``fastmath={"contract"}``.

Every result is rounded as a chain of fused multiply-adds, in the order
written (``a x`` first, then ``+ b y``, ...).  Tests:
``tests/test_floquet_generic.py`` (against NumPy on random rows).
"""
from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.extending import intrinsic

ROW = types.UniTuple(types.float64, 4)
"""A row: four doubles."""

_VECTOR = ir.VectorType(ir.DoubleType(), 4)
_LANE = ir.IntType(32)
_FMA = "llvm.fma.v4f64"


def _vector(builder, row):
    value = ir.Constant(_VECTOR, None)
    for i in range(4):
        value = builder.insert_element(value, builder.extract_value(row, i), ir.Constant(_LANE, i))
    return value


def _splat(builder, scalar):
    value = builder.insert_element(ir.Constant(_VECTOR, None), scalar, ir.Constant(_LANE, 0))
    return builder.shuffle_vector(value, value, ir.Constant(ir.VectorType(_LANE, 4), [0] * 4))


def _fma(builder, a, x, y):
    """a * x + y, lane by lane, with one rounding."""
    fma = builder.module.globals.get(_FMA)
    if fma is None:
        fma = ir.Function(builder.module, ir.FunctionType(_VECTOR, [_VECTOR] * 3), name=_FMA)
    return builder.call(fma, [a, x, y])


def _row(context, builder, vector):
    row = ir.Constant(context.get_value_type(ROW), None)
    for i in range(4):
        row = builder.insert_value(row, builder.extract_element(vector, ir.Constant(_LANE, i)), i)
    return row


def _combination(context, builder, args):
    """sum_k c_k x_k of (c_1, x_1, c_2, x_2, ...), scalars c_k, rows x_k."""
    total = builder.fmul(_splat(builder, args[0]), _vector(builder, args[1]))
    for k in range(2, len(args), 2):
        total = _fma(builder, _splat(builder, args[k]), _vector(builder, args[k + 1]), total)
    return _row(context, builder, total)


@intrinsic
def row_axpy(typingctx, a, x, y):
    """``y + a x`` of rows x, y and a scalar a."""
    def codegen(context, builder, signature, args):
        a, x, y = args
        return _row(context, builder, _fma(builder, _splat(builder, a), _vector(builder, x),
                                           _vector(builder, y)))
    return ROW(types.float64, ROW, ROW), codegen


@intrinsic
def row_sum3(typingctx, a, x, b, y, c, z):
    """``a x + b y + c z`` of rows x, y, z and scalars a, b, c."""
    def codegen(context, builder, signature, args):
        return _combination(context, builder, args)
    return ROW(types.float64, ROW, types.float64, ROW, types.float64, ROW), codegen


@intrinsic
def row_sum4(typingctx, a, x, b, y, c, z, e, v):
    """``a x + b y + c z + e v`` of rows x, y, z, v and scalars a, b, c, e."""
    def codegen(context, builder, signature, args):
        return _combination(context, builder, args)
    return ROW(types.float64, ROW, types.float64, ROW, types.float64, ROW, types.float64, ROW), codegen
