"""Installing the tyre-force callback, process-wide, without leaking it.

MuJoCo's ``mjcb_control`` is one global slot. :func:`installed` is a context manager that
holds a route for one MjData for the duration of a block, and restores, in ``finally``, what
was installed before once the last route leaves. Calls are routed by the address of the
MjData being stepped, so two simulations in one process (nested, interleaved, in threads or
in ``mujoco.rollout``'s threads) never see each other's tyres: each MjData has its own
pipeline (vehicle.contact.TyrePipeline.for_data), and the kernel writes only that MjData.

Two ways to be called, chosen for the set of active routes:

* the compiled C callback (vehicle.contact.compiled_callback) when every active pipeline is
  fully compiled and nothing else was installed before: no Python runs per step;
* otherwise a Python dispatcher: it calls the pipeline of the MjData at hand (a pipeline
  with a user's Python tyre, say), and hands unknown MjData to the previous callback.
"""
from __future__ import annotations

import contextlib
import ctypes
import threading

import mujoco

from vehicle import contact

_lock = threading.RLock()
_routes: dict[int, object] = {}
_slots: dict[int, int] = {}
_previous = None
_cfunc_keepalive = None


def _dispatch(m, d):
    fn = _routes.get(d._address)
    if fn is not None:
        fn(m, d)
    elif _previous is not None:
        _previous(m, d)


def _compiled_ok() -> bool:
    return (_previous is None and all(not p.python_tyres for p in _routes.values())
            and len(_routes) <= contact.REG_SLOTS)


def _install_locked():
    global _cfunc_keepalive
    cf = contact.compiled_callback() if _compiled_ok() else None
    if cf is not None:
        _cfunc_keepalive = cf
        mujoco.set_mjcb_control(cf.ctypes)
    else:
        mujoco.set_mjcb_control(_dispatch)


def _free_slot() -> int:
    used = set(_slots.values())
    for s in range(contact.REG_SLOTS):
        if s not in used:
            return s
    return -1


@contextlib.contextmanager
def installed(data: mujoco.MjData, pipeline):
    """Route ``mjcb_control`` calls for ``data`` to ``pipeline`` inside the block."""
    global _previous
    key = data._address
    with _lock:
        if key in _routes:
            raise RuntimeError("a tyre callback is already installed for this MjData")
        if not _routes:
            _previous = mujoco.get_mjcb_control()
        _routes[key] = pipeline
        slot = _free_slot()
        if slot >= 0 and not pipeline.python_tyres:
            # the key (the MjData address) last: a thread stepping another MjData may scan
            # the registry meanwhile and must never match a half-written slot
            row = contact.registry_row(pipeline)
            contact.REGISTRY[slot, 1:] = row[1:]
            contact.REGISTRY[slot, contact.RG_DATA] = row[contact.RG_DATA]
            _slots[key] = slot
        try:
            _install_locked()
        except BaseException:
            _release_locked(key)
            raise
    try:
        yield pipeline
    finally:
        with _lock:
            _release_locked(key)


def _release_locked(key: int) -> None:
    global _previous
    _routes.pop(key, None)
    slot = _slots.pop(key, None)
    if slot is not None:
        contact.REGISTRY[slot, contact.RG_DATA] = 0      # the key first (see installed)
        contact.REGISTRY[slot] = 0
    if _routes:
        _install_locked()
    else:
        mujoco.set_mjcb_control(_previous)
        _previous = None


@contextlib.contextmanager
def installed_all(pairs):
    """:func:`installed` for several ``(data, pipeline)`` pairs at once (threads stepping
    their own MjData of one model, ``mujoco.rollout`` over a list of MjData)."""
    with contextlib.ExitStack() as stack:
        for data, pipeline in pairs:
            stack.enter_context(installed(data, pipeline))
        yield


def active_routes() -> int:
    """Number of simulations currently inside :func:`installed` (for tests)."""
    return len(_routes)


def compiled_active() -> bool:
    """True when the C callback is the one installed (for tests and benchmarks)."""
    return isinstance(mujoco.get_mjcb_control(), ctypes._CFuncPtr)
