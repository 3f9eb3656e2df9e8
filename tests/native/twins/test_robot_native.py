"""native/common against orthoglide_model through ctypes: the C robot model (IGM, DGM, Jacobians,
eq. 20, inverse dynamics, mass matrix, RK4, sub-step count, parameter checks) and model_repr give
the Python package's doubles and messages exactly."""

from __future__ import annotations

import ctypes
import math
import random

import pytest

from native_fmus.compiler import compile_linux64
from native_fmus.models import NATIVE_ROOT
from native_fmus.robot_constants import HEADER as ROBOT_HEADER, robot_header, robot_value_names
from orthoglide_model import ParameterError, RobotParameters, WorkspaceError
from orthoglide_model.dynamics import ForwardDynamics, InverseDynamics, mass_matrix
from orthoglide_model.geometry import dgm, igm
from orthoglide_model.integrator import rk4_step, substep_count

D3 = ctypes.c_double * 3
M3 = (ctypes.c_double * 3) * 3


@pytest.fixture(scope="module")
def lib(tmp_path_factory):
    folder = tmp_path_factory.mktemp("robot")
    for name in ("robot.c", "robot.h", "repr.c", "repr.h"):
        (folder / name).write_bytes((NATIVE_ROOT / "common" / name).read_bytes())
    (folder / ROBOT_HEADER).write_text(robot_header())  # generated, as the native build does
    lib = ctypes.CDLL(str(compile_linux64(folder, folder / "librobot.so", extra_flags=("-fvisibility=default",))))
    lib.og_robot_size.restype = ctypes.c_size_t
    lib.og_robot_from_values.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_double)]
    lib.model_repr.restype = ctypes.c_char_p
    lib.og_substep_count.restype = ctypes.c_int
    lib.og_substep_count.argtypes = [ctypes.c_double, ctypes.c_double]
    for name in ("og_forward_init", "og_inverse_init"):
        getattr(lib, name).argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_double]
    lib.og_rk4_step.argtypes = [ctypes.c_void_p, D3, D3, D3, ctypes.c_double, ctypes.c_char_p, ctypes.c_size_t]
    lib.og_mass_matrix.argtypes = [ctypes.c_void_p, D3, ctypes.c_double, M3, ctypes.c_char_p, ctypes.c_size_t]
    return lib


def c_robot(lib, fields) -> ctypes.Array:
    """The C robot (an OgRobot, through its flat constructor) of RobotParameters or of its fields
    (a mapping, which may hold values RobotParameters refuses)."""
    if isinstance(fields, RobotParameters):
        fields = dict(fields.__dict__)
    workspace = vars(fields["workspace"])
    values = [fields[n] if n in fields else workspace[n] for n in robot_value_names()]
    robot = ctypes.create_string_buffer(lib.og_robot_size())
    lib.og_robot_from_values(robot, (ctypes.c_double * len(values))(*values))
    return robot


ROBOTS = {
    "nominal": RobotParameters.nominal(),
    "perturbed": RobotParameters.nominal().with_errors({
        "platform_mass_error": 0.3, "rotor_mass_error": -0.2, "leg_mass_error": 0.1, "coulomb_friction_error": 0.5,
        "leg_length_error_1": 4e-4, "leg_length_error_2": -3e-4, "leg_length_error_3": 1e-4}),
}


def _poses(count: int, seed: int):
    rng = random.Random(seed)
    for _ in range(count):
        p = tuple(rng.uniform(-0.1, 0.06) for _ in range(3))
        pd = tuple(rng.uniform(-1.2, 1.2) for _ in range(3))
        yield p, pd, tuple(rng.uniform(-400.0, 400.0) for _ in range(3))


def _message(buffer) -> str:
    return buffer.value.decode()


@pytest.mark.parametrize("robot", ROBOTS)
def test_geometry_and_dynamics_equal_python_exactly(lib, robot):
    params = ROBOTS[robot]
    r = c_robot(lib, params)
    forward = ctypes.create_string_buffer(512)
    inverse = ctypes.create_string_buffer(512)
    lib.og_forward_init(forward, r, 1.0)
    lib.og_inverse_init(inverse, r, 1.0)
    py_forward, py_inverse = ForwardDynamics(params, 1.0), InverseDynamics(params, 1.0)
    msg = ctypes.create_string_buffer(512)
    for p, pd, force in _poses(300, seed=len(robot)):
        q, out, pdd, gamma = D3(), D3(), D3(), D3()
        assert lib.og_igm(r, D3(*p), q, msg, 512) == 1
        assert tuple(q) == igm(p, params)
        assert lib.og_dgm(r, q, out, msg, 512) == 1
        assert tuple(out) == dgm(tuple(q), params)
        assert lib.og_forward(forward, D3(*p), D3(*pd), D3(*force), pdd, msg, 512) == 1
        assert tuple(pdd) == py_forward(p, pd, force)
        qdd = tuple(0.1 * f for f in force)
        assert lib.og_inverse(inverse, q, D3(*pd), D3(*qdd), None, gamma, msg, 512) == 1
        assert tuple(gamma) == py_inverse(tuple(q), pd, qdd)
        assert lib.og_inverse(inverse, q, D3(*pd), D3(*qdd), D3(*force), gamma, msg, 512) == 1
        assert tuple(gamma) == py_inverse(tuple(q), pd, qdd, friction_velocity=force)
        A = M3()
        assert lib.og_mass_matrix(r, q, 1.0, A, msg, 512) == 1
        assert tuple(tuple(row) for row in A) == mass_matrix(tuple(q), params, 1.0)
        p4, v4 = D3(*p), D3(*pd)
        assert lib.og_rk4_step(forward, D3(*force), p4, v4, 6.25e-4, msg, 512) == 1
        assert (tuple(p4), tuple(v4)) == rk4_step(p, pd, 6.25e-4, lambda a, b: py_forward(a, b, force))


def test_the_nominal_c_robot_is_the_python_declaration(lib):
    """og_robot_nominal (the generated constants) and the flat constructor of RobotParameters.nominal()
    give the same bytes: every default and workspace bound reached C, in the struct's order."""
    nominal = ctypes.create_string_buffer(lib.og_robot_size())
    lib.og_robot_nominal(nominal)
    assert nominal.raw == c_robot(lib, RobotParameters.nominal()).raw
    assert lib.og_robot_size() == 8 * len(robot_value_names())  # no member the declaration lacks


@pytest.mark.parametrize("step, max_substep", [(2.5e-3, 1.25e-3), (2.5e-3, 1e-3), (1e-3, 1.25e-3), (0.01, 1e-6),
                                               (3 * 0.1 / 3, 0.1 / 3), (7e-4, 7e-4)])
def test_substep_count_equals_python(lib, step, max_substep):
    assert lib.og_substep_count(step, max_substep) == substep_count(step, max_substep)


def test_unreachable_pose_and_joints_give_the_python_messages(lib):
    params = ROBOTS["perturbed"]
    r = c_robot(lib, params)
    msg = ctypes.create_string_buffer(512)
    far = (0.0, 0.3, 0.2)
    with pytest.raises(WorkspaceError) as err:
        igm(far, params)
    assert lib.og_igm(r, D3(*far), D3(), msg, 512) == 0
    assert _message(msg) == str(err.value)
    refused = 0
    for q in [(0.1, 0.1, 0.1), (0.02, 0.02, 0.02), (-0.1, 0.3, 0.3), (0.9, 0.9, 0.9), (0.05, 0.6, 0.6)]:
        out = D3()
        try:
            expected = dgm(q, params)
        except WorkspaceError as err:
            refused += 1
            assert lib.og_dgm(r, D3(*q), out, msg, 512) == 0
            assert _message(msg) == str(err)
        else:
            assert lib.og_dgm(r, D3(*q), out, msg, 512) == 1
            assert tuple(out) == expected
    assert refused >= 2


@pytest.mark.parametrize("changes", [dict(leg_length_2=0.15), dict(platform_mass=0.0), dict(friction_velocity=-1.0),
                                     dict(gravity=-9.81), dict(leg_mass=math.inf), dict(carriage_mass=-0.5)])
def test_parameter_checks_give_the_python_messages(lib, changes):
    fields = dict(RobotParameters.nominal().__dict__)
    fields.update(changes)
    with pytest.raises(ParameterError) as err:
        RobotParameters(**fields)
    r = c_robot(lib, fields)
    msg = ctypes.create_string_buffer(512)
    assert lib.og_robot_check(r, msg, 512) == 0
    assert _message(msg) == str(err.value)


@pytest.mark.parametrize("value", [0.0, -0.0, 1.0, 100.0, -10000.0, 0.31058, 1e-9, 1e-5, 1.25e-3, 0.1 + 0.2, 1e16,
                                   1.5e16, 123456789.0, 2.0 ** -1074, 1.7976931348623157e308, math.pi, -math.e,
                                   1e-4, 0.0001234, math.inf, -math.inf, math.nan, 5e-324, 1e22, 9.999999999999999e15])
def test_model_repr_is_python_repr(lib, value):
    buffer = ctypes.create_string_buffer(32)
    assert lib.model_repr(ctypes.c_double(value), buffer).decode() == repr(value)


def test_model_repr_on_random_doubles(lib):
    rng = random.Random(1)
    buffer = ctypes.create_string_buffer(32)
    for _ in range(3000):
        value = rng.choice([rng.uniform(-1, 1), rng.uniform(-1e6, 1e6), math.ldexp(rng.random(), rng.randint(-80, 80))])
        assert lib.model_repr(ctypes.c_double(value), buffer).decode() == repr(value)
