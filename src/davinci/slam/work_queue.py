"""Particles handed to threads one at a time: a shared counter that numba kernels take from.

A particle's climb costs from a few to many scores, so fixed slices of the particles leave one
thread waiting for the other. With a counter that every thread increments atomically, a thread
that finishes early takes the next particle. Each particle's result is written to its own row,
so the outputs do not depend on which thread took which particle.
"""

from __future__ import annotations

import numpy as np
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic


@intrinsic
def take_next(typingctx, counter):
    """``counter[0]``'s value before adding 1 to it, atomically (an LLVM ``atomicrmw add``), so
    that no two threads take the same value; ``counter`` a 1-element int64 array."""
    if not (isinstance(counter, types.Array) and counter.dtype == types.int64):
        return None
    signature = types.int64(counter)

    def codegen(context, builder, signature, arguments):
        array = context.make_array(signature.args[0])(context, builder, arguments[0])
        first = cgutils.get_item_pointer(
            context, builder, signature.args[0], array, [context.get_constant(types.intp, 0)]
        )
        return builder.atomic_rmw("add", first, context.get_constant(types.int64, 1), "seq_cst")

    return signature, codegen


def shared_counter() -> np.ndarray:
    """A counter for ``take_next``, starting at 0."""
    return np.zeros(1, dtype=np.int64)
