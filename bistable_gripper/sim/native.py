"""Raw access to ``mjModel`` and ``mjData`` from compiled code.

The hydraulic control callback is a C function MuJoCo calls with ``(const mjModel*,
mjData*)``. To read the fields it needs it must know where they sit in those structs.
`StructOffsets` finds every offset from the bindings' own views (a field's address
minus the struct's, or for a count the one word that changes between two probe models),
and `check` compares them with the live bindings, so a MuJoCo version with another
layout is refused with a clear error instead of being read wrong.

The intrinsics turn an address (an int64) into a typed pointer, so that
``numba.carray(as_f64_ptr(a), n)`` is an array over MuJoCo's memory.
"""

from __future__ import annotations

import ctypes
import os
from typing import Any, NamedTuple

import mujoco
import numpy as np

from bistable_gripper.exceptions import ModelError

__all__ = ["StructOffsets", "c_address", "offsets"]

try:
    import numba
    from llvmlite import ir as _ir
    from numba import types as _t
    from numba.extending import intrinsic as _intrinsic
except ImportError:  # pragma: no cover - exercised only without numba
    numba = None  # type: ignore[assignment]


class StructOffsets(NamedTuple):
    """Byte offsets of the fields the compiled code reads (mujoco's layout)."""

    m_nq: int  # mjtSize nq (int64)
    m_nu: int  # mjtSize nu
    m_nactuator: int  # mjtSize nactuator (rows of actuator_biasprm)
    m_nnumeric: int  # mjtSize nnumeric
    m_numeric_adr: int  # int* numeric_adr
    m_numeric_data: int  # mjtNum* numeric_data
    m_actuator_biasprm: int  # mjtNum* actuator_biasprm
    d_time: int  # mjtNum time
    d_qpos: int  # mjtNum* qpos
    d_qvel: int  # mjtNum* qvel
    d_act: int  # mjtNum* act
    d_ctrl: int  # mjtNum* ctrl
    d_userdata: int  # mjtNum* userdata
    d_ncon: int  # int ncon
    d_energy: int  # mjtNum energy[2]
    d_warning: int  # mjWarningStat warning[mjNWARNING] (int lastinfo, int number)
    # The contact array starts the arena, whose pointer is read at d_energy + 24.


# mjContact (mjdata.h): dist at 0, frame[9] after pos[3], geom[2] after dim, geom1, geom2,
# flex[2] right after geom[2].
CONTACT_SIZE = 608
CONTACT_FRAME = 32
CONTACT_GEOM = 564

_PROBE = """<mujoco><custom>{}</custom><worldbody><body><joint name="j" type="slide"/>
<geom size="0.1"/></body></worldbody><actuator><general joint="j" dyntype="integrator"/>
</actuator>
<size nuserdata="3"/></mujoco>"""


def _words(addr: int, nbytes: int) -> np.ndarray:
    return np.frombuffer(ctypes.string_at(addr, nbytes), dtype=np.uint64)


def _find_pointer(pairs: list[tuple[int, int]], nbytes: int, what: str) -> int:
    """The offset of a pointer field: where every probe struct holds its own array's address.

    ``pairs`` holds (struct address, that struct's array address) for two or more
    independently allocated probes. The scan reads past the struct's end (its size is not
    exported), where a stray copy of an address can sit by chance; requiring the same
    offset in every probe rules that out (a process once picked such a copy and refused
    every trial). Zero-size arrays point where the next array starts, so a non-empty array
    shares its address with the empty ones declared just before it: it is the last of them.
    """
    common: set[int] | None = None
    for struct, target in pairs:
        hits = set(np.flatnonzero(_words(struct, nbytes) == np.uint64(target)).tolist())
        common = hits if common is None else common & hits
    if not common:
        raise ModelError(f"cannot locate {what} in mujoco {mujoco.__version__}'s structs")
    return max(common) * 8


_PROBE_BALL = _PROBE.replace('name="j" type="slide"/>', 'name="b" type="ball"/>'
                             '<joint name="j" type="slide"/>')
_PROBE_ACT = _PROBE.replace("</actuator>", '<general joint="j"/><general joint="j"/></actuator>')


def _ints(xml: str) -> np.ndarray:
    m = mujoco.MjModel.from_xml_string(xml)
    return np.frombuffer(ctypes.string_at(m._address, 4096), dtype=np.int64).copy()


def _count_offsets(a: np.ndarray, b: np.ndarray, va: int, vb: int, what: str,
                   n: int = 1) -> list[int]:
    cand = np.flatnonzero((a == va) & (b == vb))[:n]
    if len(cand) != n:
        raise ModelError(f"cannot locate {what} in mujoco {mujoco.__version__}'s mjModel")
    return [int(c) * 8 for c in cand]


def _discover() -> StructOffsets:
    # Pairs of probe models that differ in one thing (a ball joint added: nq 1 -> 5; two
    # actuators added: nu and nactuator 1 -> 3; six numerics added: nnumeric 1 -> 7). A
    # count's offset is the int64 (mjtSize) word that changes just so; nu, then nactuator,
    # come first of the counts that change alike (`check` confirms every one).
    one = '<numeric name="a" size="2"/>'
    base = _ints(_PROBE.format(one))
    (m_nq,) = _count_offsets(base, _ints(_PROBE_BALL.format(one)), 1, 5, "nq")
    m_nu, m_nactuator = _count_offsets(base, _ints(_PROBE_ACT.format(one)), 1, 3,
                                       "nu and nactuator", 2)
    seven = one + "".join(f'<numeric name="n{i}" size="1"/>' for i in range(6))
    (m_nnumeric,) = _count_offsets(base, _ints(_PROBE.format(seven)), 1, 7, "nnumeric")
    m1 = mujoco.MjModel.from_xml_string(_PROBE.format(one))
    m2 = mujoco.MjModel.from_xml_string(_PROBE.format(one))  # a second, separate allocation
    mbytes = 12288
    d = mujoco.MjData(m1)
    d2 = mujoco.MjData(m2)
    dbytes = (d.energy.ctypes.data - d._address) + 64
    energy = d.energy.ctypes.data - d._address
    timers = d.timer.duration
    if timers.strides[0] != 16 or d.warning.number.strides[0] != 8 or energy % 8:
        raise ModelError("unexpected mjData layout (timer or warning stride, alignment)")

    def in_model(field: str) -> int:
        return _find_pointer([(m._address, getattr(m, field).ctypes.data) for m in (m1, m2)],
                             mbytes, field)

    def in_data(field: str) -> int:
        return _find_pointer([(x._address, getattr(x, field).ctypes.data) for x in (d, d2)],
                             dbytes + 4096, field)

    return StructOffsets(
        m_nq=m_nq, m_nu=m_nu, m_nactuator=m_nactuator, m_nnumeric=m_nnumeric,
        m_numeric_adr=in_model("numeric_adr"),
        m_numeric_data=in_model("numeric_data"),
        m_actuator_biasprm=in_model("actuator_biasprm"),
        d_time=energy - 8,
        d_qpos=in_data("qpos"),
        d_qvel=in_data("qvel"),
        d_act=in_data("act") if d.act.size else -1,
        d_ctrl=in_data("ctrl"),
        d_userdata=in_data("userdata"),
        d_ncon=timers.ctypes.data - d._address + 16 * timers.shape[0],
        d_energy=energy,
        d_warning=d.warning.number.ctypes.data - d._address - 4,
    )


_OFFSETS: StructOffsets | None = None


def offsets() -> StructOffsets:
    """This process's MuJoCo struct offsets (found once)."""
    global _OFFSETS
    if _OFFSETS is None:
        _OFFSETS = _discover()
    return _OFFSETS


def _read_i64(addr: int) -> int:
    return int(ctypes.c_int64.from_address(addr).value)


def _read_i32(addr: int) -> int:
    return int(ctypes.c_int32.from_address(addr).value)


def _read_u64(addr: int) -> int:
    return int(ctypes.c_uint64.from_address(addr).value)


def check(model: mujoco.MjModel, data: mujoco.MjData) -> None:
    """Raises ModelError unless every offset reads what the bindings report."""
    o = offsets()
    ma, da = model._address, data._address
    checks = {
        "nq": _read_i64(ma + o.m_nq) == model.nq,
        "nu": _read_i64(ma + o.m_nu) == model.nu,
        "nactuator": _read_i64(ma + o.m_nactuator) == model.actuator_biasprm.shape[0],
        "nnumeric": _read_i64(ma + o.m_nnumeric) == model.nnumeric,
        "numeric_data": _read_u64(ma + o.m_numeric_data) == model.numeric_data.ctypes.data,
        "numeric_adr": _read_u64(ma + o.m_numeric_adr) == model.numeric_adr.ctypes.data,
        "actuator_biasprm": (_read_u64(ma + o.m_actuator_biasprm)
                             == model.actuator_biasprm.ctypes.data),
        "time": ctypes.c_double.from_address(da + o.d_time).value == data.time,
        "qpos": _read_u64(da + o.d_qpos) == data.qpos.ctypes.data,
        "qvel": _read_u64(da + o.d_qvel) == data.qvel.ctypes.data,
        "ctrl": _read_u64(da + o.d_ctrl) == data.ctrl.ctypes.data,
        "userdata": _read_u64(da + o.d_userdata) == data.userdata.ctypes.data,
        "ncon": _read_i32(da + o.d_ncon) == data.ncon,
        "warning": all(_read_i32(da + o.d_warning + 8 * i + 4) == int(data.warning.number[i])
                       for i in range(len(data.warning.number))),
    }
    if data.act.size:
        checks["act"] = _read_u64(da + o.d_act) == data.act.ctypes.data
    if data.ncon:
        c = data.contact
        arena = _read_u64(da + o.d_energy + 24)
        checks["contact"] = (c.dist.ctypes.data == arena and c.dist.strides[0] == CONTACT_SIZE
                             and c.geom.ctypes.data - arena == CONTACT_GEOM
                             and c.flex.ctypes.data - arena == CONTACT_GEOM + 8
                             and c.frame.ctypes.data - arena == CONTACT_FRAME)
    bad = [k for k, ok in checks.items() if not ok]
    if bad:
        raise ModelError(f"the mjModel/mjData layout of mujoco {mujoco.__version__} is not "
                         f"the one the compiled callback reads ({', '.join(bad)})")


_LIB: ctypes.CDLL | None = None


def _libmujoco() -> ctypes.CDLL:
    """The MuJoCo library the bindings loaded (same file, so the same process image)."""
    global _LIB
    if _LIB is None:
        folder = os.path.dirname(mujoco.__file__)
        names = sorted(f for f in os.listdir(folder) if f.startswith("libmujoco.so")
                       or (f.startswith("libmujoco.") and f.endswith(".dylib"))
                       or f == "mujoco.dll")
        if not names:
            raise ModelError(f"no MuJoCo shared library next to {mujoco.__file__}")
        _LIB = ctypes.CDLL(os.path.join(folder, names[0]))
    return _LIB


def c_address(name: str) -> int:
    """C address of a MuJoCo library function (e.g. ``mj_contactForce``)."""
    return int(ctypes.cast(getattr(_libmujoco(), name), ctypes.c_void_p).value or 0)


if numba is not None:
    def _ptr_intrinsic(pointee: Any) -> Any:
        ptr_t = _t.CPointer(pointee)

        @_intrinsic
        def as_ptr(typingctx: Any, addr: Any) -> Any:
            sig = ptr_t(_t.int64)

            def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
                return builder.inttoptr(args[0], context.get_value_type(ptr_t))
            return sig, codegen
        return as_ptr

    as_f64_ptr = _ptr_intrinsic(_t.float64)
    as_i32_ptr = _ptr_intrinsic(_t.int32)
    as_i64_ptr = _ptr_intrinsic(_t.int64)

    def record_ptr(dtype: np.dtype) -> Any:
        """An intrinsic casting an address to a pointer to ``dtype`` records."""
        return _ptr_intrinsic(numba.from_dtype(dtype))

    @_intrinsic
    def call_contact_force(typingctx: Any, fn: Any, m: Any, d: Any, i: Any,
                           out: Any) -> Any:
        """``mj_contactForce(m, d, i, out)`` through its C address."""
        i64 = _t.int64
        sig = _t.void(i64, i64, i64, i64, i64)

        def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
            t64 = _ir.IntType(64)
            fnty = _ir.FunctionType(_ir.VoidType(), [t64, t64, _ir.IntType(32), t64])
            ptr = builder.inttoptr(args[0], fnty.as_pointer())
            builder.call(ptr, [args[1], args[2], builder.trunc(args[3], _ir.IntType(32)),
                               args[4]])
            return context.get_dummy_value()
        return sig, codegen
