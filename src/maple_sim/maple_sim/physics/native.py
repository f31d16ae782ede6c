"""Chipmunk called from compiled code: a batch of spaces driven, stepped and read in one call.

Through pymunk's Python layer a control step of one space costs a `Space.step` per sub-step
and a `pymunk.batch` write and read, each a few microseconds of wrapper before Chipmunk runs
(and the batch calls visit every body, walls' and robots'), so a batch of 64 small arenas
paid about as much for the calls as Chipmunk spent stepping. Here one compiled loop makes,
for every space of a batch, the C calls pymunk's own setters, `Space.step` and getters make:
`cpBodySetVelocity` and `cpBodySetAngularVelocity` on each control body, `cpSpaceStep` for
each sub-step, `cpBodyGetPosition` and `cpBodyGetAngle` on each e-puck. The functions are
found at their addresses in pymunk's compiled module (`pymunk._chipmunk`, pymunk pinned at
7.4.0) and passed to the loop as numbers, so its machine code holds no address of one
process and is cached on disk like the other kernels.

Chipmunk takes and returns a `cpVect` (two doubles) by value; on the Linux ABIs (x86-64
System V, AArch64) that is the same as two double arguments, or a two-double aggregate
returned in two registers, which is how the calls are declared here. Writing only the
control bodies gives the bits of pymunk.batch's write of every body: it writes the other
bodies' velocities back unchanged, and the body activation it also triggers matters only
to sleeping, which the spaces do not use. `tests/maple_sim/test_simulation_golden.py` and
`tests/maple_sim/test_space.py` (against a plain pymunk program) hold the bits.
"""

from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.extending import intrinsic
import numpy as np
from numpy.typing import NDArray
from pymunk._chipmunk import ffi, lib

from maple_sim import jit

FloatArray = NDArray[np.float64]
AddressArray = NDArray[np.uint64]

_POINTER = ir.IntType(8).as_pointer()
_DOUBLE = ir.DoubleType()


def _addresses_of(*arguments: types.Type) -> bool:
    return all(isinstance(argument, types.Integer) for argument in arguments)


@intrinsic
def _call_with_double(typing_context, function, target, value):  # noqa: ANN001, ANN202
    """Call `void f(void *, double)` at address `function` (cpSpaceStep, angular velocity)."""
    if not (_addresses_of(function, target) and isinstance(value, types.Float)):
        return None

    def codegen(context, builder, signature, arguments):  # noqa: ANN001, ANN202
        address, pointer, number = arguments
        kind = ir.FunctionType(ir.VoidType(), [_POINTER, _DOUBLE])
        builder.call(builder.inttoptr(address, kind.as_pointer()),
                     [builder.inttoptr(pointer, _POINTER), number])
        return context.get_dummy_value()
    return types.void(function, target, value), codegen


@intrinsic
def _call_with_vector(typing_context, function, target, x, y):  # noqa: ANN001, ANN202
    """Call `void f(void *, cpVect)` at address `function`, the vector passed as (x, y)."""
    if not (_addresses_of(function, target) and isinstance(x, types.Float)
            and isinstance(y, types.Float)):
        return None

    def codegen(context, builder, signature, arguments):  # noqa: ANN001, ANN202
        address, pointer, first, second = arguments
        kind = ir.FunctionType(ir.VoidType(), [_POINTER, _DOUBLE, _DOUBLE])
        builder.call(builder.inttoptr(address, kind.as_pointer()),
                     [builder.inttoptr(pointer, _POINTER), first, second])
        return context.get_dummy_value()
    return types.void(function, target, x, y), codegen


@intrinsic
def _double_of(typing_context, function, target):  # noqa: ANN001, ANN202
    """Return `double f(void *)` at address `function` (cpBodyGetAngle)."""
    if not _addresses_of(function, target):
        return None

    def codegen(context, builder, signature, arguments):  # noqa: ANN001, ANN202
        address, pointer = arguments
        kind = ir.FunctionType(_DOUBLE, [_POINTER])
        return builder.call(builder.inttoptr(address, kind.as_pointer()),
                            [builder.inttoptr(pointer, _POINTER)])
    return types.float64(function, target), codegen


@intrinsic
def _vector_of(typing_context, function, target):  # noqa: ANN001, ANN202
    """Return `cpVect f(void *)` at address `function` as (x, y) (cpBodyGetPosition)."""
    if not _addresses_of(function, target):
        return None
    pair = types.UniTuple(types.float64, 2)

    def codegen(context, builder, signature, arguments):  # noqa: ANN001, ANN202
        address, pointer = arguments
        kind = ir.FunctionType(ir.LiteralStructType([_DOUBLE, _DOUBLE]), [_POINTER])
        vector = builder.call(builder.inttoptr(address, kind.as_pointer()),
                              [builder.inttoptr(pointer, _POINTER)])
        return context.make_tuple(builder, pair, [builder.extract_value(vector, 0),
                                                  builder.extract_value(vector, 1)])
    return pair(function, target), codegen


def address_of(cdata: object) -> int:
    """Return the address a cffi pointer of pymunk's holds (a `cpSpace *`, a `cpBody *`)."""
    return int(ffi.cast('uintptr_t', cdata))


_SET_VELOCITY, _SET_ANGULAR_VELOCITY, _SPACE_STEP, _GET_POSITION, _GET_ANGLE = range(5)
_FUNCTIONS = np.array([address_of(ffi.addressof(lib, name)) for name in (
    'cpBodySetVelocity', 'cpBodySetAngularVelocity', 'cpSpaceStep', 'cpBodyGetPosition',
    'cpBodyGetAngle')], dtype=np.uint64)
"""Chipmunk's functions the loop calls, by their addresses in this process."""


@jit.compiled
def _drive_spaces(functions: AddressArray, spaces: AddressArray, controls: AddressArray,
                  bodies: AddressArray, linear: FloatArray, angular: FloatArray,
                  substeps: int, dt: float, position: FloatArray, angle: FloatArray) -> None:
    """Drive, step and read every space: see `drive`; substeps < 0 reads only."""
    for k in range(spaces.size):
        if substeps >= 0:
            for i in range(controls.shape[1]):
                _call_with_vector(functions[_SET_VELOCITY], controls[k, i], linear[k, i, 0],
                                  linear[k, i, 1])
                _call_with_double(functions[_SET_ANGULAR_VELOCITY], controls[k, i],
                                  angular[k, i])
            for _ in range(substeps):
                _call_with_double(functions[_SPACE_STEP], spaces[k], dt)
        for i in range(bodies.shape[1]):
            position[k, i, 0], position[k, i, 1] = _vector_of(functions[_GET_POSITION],
                                                              bodies[k, i])
            angle[k, i] = _double_of(functions[_GET_ANGLE], bodies[k, i])


def drive(spaces: AddressArray, controls: AddressArray, bodies: AddressArray,
          linear: FloatArray, angular: FloatArray, substeps: int, dt: float
          ) -> tuple[FloatArray, FloatArray]:
    """Set K spaces' control velocities, step each `substeps` times by dt, read the e-pucks.

    Args:
        spaces: (K,) `cpSpace *` addresses.
        controls: (K, N) `cpBody *` addresses of the control bodies.
        bodies: (K, N) `cpBody *` addresses of the e-puck bodies.
        linear: (K, N, 2) float64 velocities of the control bodies, m/s.
        angular: (K, N) float64 angular velocities of the control bodies, rad/s.
        substeps: Chipmunk steps per space, >= 0.
        dt: seconds of each.

    Returns:
        (K, N, 2) float64 centres and (K, N) float64 angles (as Chipmunk keeps them, not
        wrapped), freshly allocated.
    """
    position, angle = np.empty((*bodies.shape, 2)), np.empty(bodies.shape)
    _drive_spaces(_FUNCTIONS, spaces, controls, bodies,
                  np.ascontiguousarray(linear, dtype=np.float64),
                  np.ascontiguousarray(angular, dtype=np.float64), substeps, dt, position,
                  angle)
    return position, angle


def read(spaces: AddressArray, bodies: AddressArray) -> tuple[FloatArray, FloatArray]:
    """Return the e-pucks' centres and angles as `drive` returns them, without a step."""
    position, angle = np.empty((*bodies.shape, 2)), np.empty(bodies.shape)
    _drive_spaces(_FUNCTIONS, spaces, bodies, bodies, position, angle, -1, 0.0, position,
                  angle)
    return position, angle
