"""One sensor-noise generator in both flavours: the C draws (native/common/rng.c, through ctypes on
a small shared library) equal the Python draws (orthoglide_model.rng) bit for bit."""

from __future__ import annotations

import ctypes
import math
import statistics
import struct

import pytest

from native_fmus.compiler import compile_linux64
from native_fmus.models import NATIVE_ROOT
from orthoglide_model.rng import BoxMuller, SplitMix64, Xoshiro256StarStar
from orthoglide_model.sensors import GaussianNoise

SEEDS = (0, 1, 42, 123456789, 2**31 - 1)


class _CNoise(ctypes.Structure):
    _fields_ = [("s", ctypes.c_uint64 * 4), ("spare", ctypes.c_double), ("has_spare", ctypes.c_int)]


@pytest.fixture(scope="module")
def crng(tmp_path_factory):
    folder = tmp_path_factory.mktemp("rng")
    for name in ("rng.c", "rng.h"):
        (folder / name).write_bytes((NATIVE_ROOT / "common" / name).read_bytes())
    lib = ctypes.CDLL(str(compile_linux64(folder, folder / "librng.so", extra_flags=("-fvisibility=default",))))
    lib.og_splitmix64.argtypes = [ctypes.POINTER(ctypes.c_uint64)]
    lib.og_splitmix64.restype = ctypes.c_uint64
    lib.og_noise_seed.argtypes = [ctypes.POINTER(_CNoise), ctypes.c_uint64]
    lib.og_noise_next64.argtypes = [ctypes.POINTER(_CNoise)]
    lib.og_noise_next64.restype = ctypes.c_uint64
    lib.og_noise_standard.argtypes = [ctypes.POINTER(_CNoise)]
    lib.og_noise_standard.restype = ctypes.c_double
    lib.og_noise_sample.argtypes = [ctypes.POINTER(_CNoise), ctypes.c_double]
    lib.og_noise_sample.restype = ctypes.c_double
    return lib


def _bits(x: float) -> int:
    return struct.unpack("<Q", struct.pack("<d", x))[0]


def test_splitmix64_matches_the_published_reference_values(crng):
    # first outputs for seed 1234567 of the reference implementation (Vigna, splitmix64.c)
    expected = [6457827717110365317, 3203168211198807973, 9817491932198370423]
    python = SplitMix64(1234567)
    state = ctypes.c_uint64(1234567)
    assert [python.next() for _ in expected] == expected
    assert [crng.og_splitmix64(ctypes.byref(state)) for _ in expected] == expected


@pytest.mark.parametrize("seed", SEEDS)
def test_raw_64_bit_streams_are_equal(crng, seed):
    python = Xoshiro256StarStar(seed)
    c = _CNoise()
    crng.og_noise_seed(ctypes.byref(c), seed)
    assert [python.next() for _ in range(2000)] == [crng.og_noise_next64(ctypes.byref(c)) for _ in range(2000)]


@pytest.mark.parametrize("seed", SEEDS)
def test_normal_draws_are_equal_bit_for_bit(crng, seed):
    python = GaussianNoise(seed)
    c = _CNoise()
    crng.og_noise_seed(ctypes.byref(c), seed)
    variances = [1e-9, 0.0, 2.5, 1.0]
    py = [python.sample(variances[k % 4]) for k in range(20001)]  # odd count: the spare is used too
    cc = [crng.og_noise_sample(ctypes.byref(c), variances[k % 4]) for k in range(20001)]
    assert [_bits(x) for x in py] == [_bits(x) for x in cc]


def test_box_muller_order_is_cosine_first():
    rng = Xoshiro256StarStar(3)
    u, v = rng.uniform_open0(), rng.uniform()
    r = math.sqrt(-2.0 * math.log(u))
    draws = BoxMuller(3)
    assert (draws.next(), draws.next()) == (r * math.cos(2.0 * math.pi * v), r * math.sin(2.0 * math.pi * v))


def test_draws_are_standard_normal():
    draws = BoxMuller(11)
    xs = [draws.next() for _ in range(100_000)]
    assert abs(statistics.fmean(xs)) < 0.015  # 4.7 standard errors
    assert abs(statistics.pvariance(xs) - 1.0) < 0.02
    assert sum(abs(x) < 1.0 for x in xs) / len(xs) == pytest.approx(0.6827, abs=0.006)


def test_seeds_give_different_streams():
    first = [GaussianNoise(s).standard() for s in range(50)]
    assert len(set(first)) == 50
