"""The C-callable callback: no Python at all in the per-step path.

MuJoCo accepts a C function pointer as ``mjcb_control``. A numba ``cfunc`` receives the
(mjModel*, mjData*) pointers; it finds its tables in a process-wide registry of slots, one per
simulation inside vehicle.callbacks.installed, keyed by the MjData address. The registry's
address is baked into the cfunc when it is compiled (once per process, about a second), so new
simulations only fill a slot.

What the callback needs from mjData it asks MuJoCo's own API for, through the library the
``mujoco`` package loaded: the time by ``mj_getState(m, d, &t, mjSTATE_TIME)``, and, when a
compiled run's sample is due (vehicle.contact.run), the CG velocities by
``mj_subtreeVel(m, d)``. Every array the kernel reads or writes is a view the Python side
took from the MjData's own numpy fields (TyrePipeline._data_view); nothing is found by
scanning memory.
"""
from __future__ import annotations

import ctypes
import glob
import os

import mujoco
import numpy as np

from vehicle.contact.layout import *  # noqa: F401,F403  (the table layout's names)
from vehicle.contact.kernel import step_kernel

REG_SLOTS = 64
(RG_DATA, RG_DBUF, RG_DBUF_N, RG_MBUF, RG_MBUF_N, RG_IW, RG_IW_N, RG_FW, RG_FW_N) = range(9)
NRG = 9
REGISTRY = np.zeros((REG_SLOTS, NRG), dtype=np.int64)
#: one double per slot, where mj_getState writes the slot's time
_TIME = np.zeros(REG_SLOTS)
_cfunc = None


def mujoco_library() -> ctypes.CDLL:
    """The MuJoCo shared library the ``mujoco`` package runs on (already loaded by it)."""
    here = os.path.dirname(mujoco.__file__)
    for pattern in ("libmujoco.so*", "libmujoco*.dylib", "mujoco.dll"):
        found = sorted(glob.glob(os.path.join(here, pattern)))
        if found:
            return ctypes.CDLL(found[0])
    raise RuntimeError(f"the MuJoCo library was not found beside the mujoco package in {here}")


def _api():
    """mj_getState and mj_subtreeVel as ctypes functions (numba calls them directly)."""
    lib = mujoco_library()
    get_state = lib.mj_getState
    get_state.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_int]
    get_state.restype = None
    subtree_vel = lib.mj_subtreeVel
    subtree_vel.argtypes = [ctypes.c_void_p, ctypes.c_void_p]
    subtree_vel.restype = None
    return get_state, subtree_vel


def compiled_callback():
    """The process-wide C callback (compiled on first use); None when numba is off."""
    global _cfunc
    from vehicle._jit import ENABLED

    if not ENABLED:
        return None
    if _cfunc is None:
        import numba
        from numba import carray, types
        from numba.extending import intrinsic

        def _pointer_from_int(ptype):
            """An intrinsic turning an integer address into a pointer of type ``ptype``."""

            @intrinsic
            def cast(typingctx, addr):
                sig = ptype(types.intp)

                def codegen(context, builder, signature, args):
                    return builder.inttoptr(args[0], context.get_value_type(ptype))

                return sig, codegen

            return cast

        _f64 = _pointer_from_int(types.CPointer(types.float64))
        _i64 = _pointer_from_int(types.CPointer(types.int64))
        _void = _pointer_from_int(types.voidptr)

        @intrinsic
        def _addr(typingctx, p):
            sig = types.intp(types.voidptr)

            def codegen(context, builder, signature, args):
                return builder.ptrtoint(args[0], context.get_value_type(types.intp))

            return sig, codegen

        get_state, subtree_vel = _api()
        state_time = int(mujoco.mjtState.mjSTATE_TIME)
        reg_addr = REGISTRY.ctypes.data
        time_addr = _TIME.ctypes.data
        kern = step_kernel

        @numba.cfunc(types.void(types.voidptr, types.voidptr))
        def _callback(mp, dp):
            reg = carray(_i64(reg_addr), (REG_SLOTS * NRG,))
            key = _addr(dp)
            for s in range(REG_SLOTS):
                b = s * NRG
                if reg[b + RG_DATA] == key:
                    get_state(mp, dp, _void(time_addr + 8 * s), state_time)
                    t = carray(_f64(time_addr + 8 * s), (1,))[0]
                    mb = carray(_f64(reg[b + RG_MBUF]), (reg[b + RG_MBUF_N],))
                    if mb[RB_ACTIVE] != 0.0 and t >= mb[RB_DUE]:
                        subtree_vel(mp, dp)   # a sample is due: the CG velocity it records
                    kern(t, carray(_f64(reg[b + RG_DBUF]), (reg[b + RG_DBUF_N],)), mb,
                         carray(_i64(reg[b + RG_IW]), (reg[b + RG_IW_N],)),
                         carray(_f64(reg[b + RG_FW]), (reg[b + RG_FW_N],)), MODE_FULL)
                    return

        _cfunc = _callback
    return _cfunc


def registry_row(pipeline) -> np.ndarray:
    """The registry entry of a pipeline (vehicle.contact.TyrePipeline): its MjData address and
    its tables (the MjData view, the run buffer, the int and float tables); kept on the
    pipeline while its run buffer stays the same (installing is then a copy)."""
    key = (pipeline.data._address, pipeline._dbuf.ctypes.data, pipeline._mbuf.ctypes.data,
           pipeline._mbuf.size, pipeline.iw.ctypes.data, pipeline.fw.ctypes.data)
    cached = getattr(pipeline, "_registry_row", None)
    if cached is not None and cached[0] == key:
        return cached[1]
    row = np.zeros(NRG, dtype=np.int64)
    row[RG_DATA] = pipeline.data._address
    for (a, n), arr in zip(((RG_DBUF, RG_DBUF_N), (RG_MBUF, RG_MBUF_N), (RG_IW, RG_IW_N),
                            (RG_FW, RG_FW_N)),
                           (pipeline._dbuf, pipeline._mbuf, pipeline.iw, pipeline.fw)):
        row[a] = arr.ctypes.data
        row[n] = arr.size
    pipeline._registry_row = (key, row)
    return row
