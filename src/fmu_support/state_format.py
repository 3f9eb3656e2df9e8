"""The serialized FMU state of every orthoglide FMU: format, layouts and codec (docs/fmu-state.md).

One format for both flavours: the native FMUs (C, FMI 2.0 and 3.0) and the pythonfmu FMUs write
the same bytes for the same state, so that a state saved by one restores in the other. This module
declares it once: the header, the common section, and each model's own fields
(:data:`LAYOUTS`, keyed by the model's folder under ``native/``). The builder generates the C side
of the model fields from it (:func:`c_header`, ``state_layout.h``); the C header and checksum code
(native/common/fmu_state.c) follows the layout documented here.

Every number is little-endian and written byte by byte: IEEE 754 doubles (``f64``), two's
complement integers (``i32``, ``i64``), unsigned integers (``u8``, ``u32``, ``u64``); a string is a
``u32`` byte count and its UTF-8 bytes (no NUL). Blob::

    magic "OGFMUSTA" | u32 format version | u32 total size [bytes] | u32 CRC-32 of the bytes after it
    str model name | str state token | payload

The checksum is the CRC-32 of zlib and PNG (polynomial 0xEDB88320, initial and final XOR
0xFFFFFFFF), over every byte after the checksum field.
"""

from __future__ import annotations

import math
import struct
import zlib
from dataclasses import dataclass
from typing import Sequence

from orthoglide_control.rst import MAX_COEFFICIENTS
from orthoglide_control.sampling import PREVIEW_STEPS_RANGE

from .errors import StateFormatError

__all__ = ["MAGIC", "FORMAT_VERSION", "HEADER_SIZE", "MAX_STATE_SIZE", "FMI_STATES", "CAPACITIES", "Field",
           "Layout", "LAYOUTS", "Writer", "Reader", "seal", "open_blob", "c_header"]

MAGIC = b"OGFMUSTA"
FORMAT_VERSION = 1
HEADER_SIZE = 20  # magic, version, size, checksum
MAX_STATE_SIZE = 1 << 24  # [bytes] largest blob written or read: 16 MiB (a state is a few kB)
#: The FMI states in the order of their code (the native layer's names, native/common/fmi_instance.h)
FMI_STATES = ("Instantiated", "Initialization Mode", "Step Mode", "Error (a failed initialisation or step)",
              "Terminated")
KINDS = ("f64", "i32", "i64", "u64", "f64v")  # f64v: u32 count, then that many f64
#: the bounds of the f64v fields' counts, the sizes of the native arrays (native/controller/rst.h)
CAPACITIES = {"RST_MAX_COEFFS": MAX_COEFFICIENTS, "RST_MAX_REF": PREVIEW_STEPS_RANGE[1] + MAX_COEFFICIENTS}


@dataclass(frozen=True)
class Field:
    """One field of a model's own state: ``count`` values of ``kind`` (f64v: the count is in the
    blob and must equal the length the model built from its parameters has)."""

    name: str
    kind: str
    count: int = 1
    capacity: str = ""  # f64v: the C constant bounding the count (the native array's size)


@dataclass(frozen=True)
class Layout:
    """A model's state after the common section: whether its outputs follow the inputs of the same
    communication point (direct feedthrough), and its own fields in blob order."""

    feedthrough: bool
    fields: tuple[Field, ...]


def _axes() -> tuple[Field, ...]:
    fields = []
    for axis in (1, 2, 3):
        fields += [Field(f"y_hist_{axis}", "f64v", capacity="RST_MAX_COEFFS"),
                   Field(f"du_hist_{axis}", "f64v", capacity="RST_MAX_COEFFS"),
                   Field(f"r_hist_{axis}", "f64v", capacity="RST_MAX_REF"),
                   Field(f"u_{axis}", "f64")]
    return tuple(fields)


#: Each model's own state, by its folder under native/ (a pythonfmu slave names its layout in
#: ``STATE_LAYOUT``). The parameters, inputs and outputs are in the common sections; a field here
#: is what else changes after initialisation (what is derived from the parameters is rebuilt).
LAYOUTS: dict[str, Layout] = {
    # platform position p [m], velocity pd [m/s], joints q [m], qd [m/s], the noise generator
    # (xoshiro256** state, the spare Box-Muller draw [1] and whether it is pending). The load step
    # has no flag: it acts on the steps that start at or after load_time.
    "plant": Layout(False, (Field("p", "f64", 3), Field("pd", "f64", 3), Field("q", "f64", 3),
                            Field("qd", "f64", 3), Field("noise_state", "u64", 4), Field("noise_spare", "f64"),
                            Field("noise_has_spare", "i32"))),
    # k: the outputs are those of t = k Te
    "trajectory": Layout(False, (Field("index", "i64"),)),
    # whether the first sample was committed, then per axis the RST histories y(t-1).. [m],
    # Δu(t-1).. [m/s²], the reference preview FIFO r(t+P-1).. [m] and u(t-1) [m/s²]
    "controller": Layout(True, (Field("started", "i32"),) + _axes()),
    # the bench's pass-through model: no state of its own
    "passthrough": Layout(False, ()),
}


class Writer:
    """Little-endian encoder of the blob's fields."""

    def __init__(self) -> None:
        self.parts: list[bytes] = []

    def u8(self, value: int) -> None:
        self.parts.append(struct.pack("<B", value))

    def u32(self, value: int) -> None:
        self.parts.append(struct.pack("<I", value))

    def i32s(self, values: Sequence[int]) -> None:
        self.parts.append(struct.pack(f"<{len(values)}i", *values))

    def i64s(self, values: Sequence[int]) -> None:
        self.parts.append(struct.pack(f"<{len(values)}q", *values))

    def u64s(self, values: Sequence[int]) -> None:
        self.parts.append(struct.pack(f"<{len(values)}Q", *values))

    def f64s(self, values: Sequence[float]) -> None:
        self.parts.append(struct.pack(f"<{len(values)}d", *values))

    def text(self, value: str) -> None:
        data = value.encode("utf-8", "surrogateescape")
        self.u32(len(data))
        self.parts.append(data)

    def field(self, field: Field, values) -> None:
        """``values``: a sequence of ``field.count`` numbers (f64v: of any length)."""
        if field.kind == "f64v":
            self.u32(len(values))
            self.f64s(values)
        else:
            getattr(self, f"{field.kind}s")(values)

    def payload(self) -> bytes:
        return b"".join(self.parts)


class Reader:
    """Little-endian decoder; StateFormatError when the payload ends early."""

    def __init__(self, data: bytes) -> None:
        self.data, self.pos = data, 0

    def take(self, n: int, what: str) -> bytes:
        if n > len(self.data) - self.pos:
            raise StateFormatError(f"malformed payload: it ends inside {what}")
        chunk = self.data[self.pos:self.pos + n]
        self.pos += n
        return chunk

    def u8(self, what: str, limit: int = 255) -> int:
        value = self.take(1, what)[0]
        if value > limit:
            raise StateFormatError(f"malformed payload: {what} = {value}, at most {limit}")
        return value

    def u32(self, what: str) -> int:
        return struct.unpack("<I", self.take(4, what))[0]

    def numbers(self, code: str, n: int, what: str) -> tuple:
        return struct.unpack(f"<{n}{code}", self.take(n * struct.calcsize(code), what))

    def f64(self, what: str, finite: bool = False) -> float:
        value = self.numbers("d", 1, what)[0]
        if finite and not math.isfinite(value):
            raise StateFormatError(f"malformed payload: {what} = {value!r} is not finite")
        return value

    def text(self, what: str, capacity: int) -> str:
        n = self.u32(what)
        if n >= capacity:
            raise StateFormatError(f"malformed payload: {what} has {n} bytes, at most {capacity - 1}")
        data = self.take(n, what)
        if b"\0" in data:
            raise StateFormatError(f"malformed payload: {what} holds a NUL byte")
        return data.decode("utf-8", "surrogateescape")  # any bytes, as the native layer keeps them

    def field(self, field: Field):
        if field.kind == "f64v":
            n = self.u32(field.name)
            if n > CAPACITIES[field.capacity]:
                raise StateFormatError(f"malformed payload: {field.name} has {n} values, at most "
                                       f"{CAPACITIES[field.capacity]}")
            return self.numbers("d", n, field.name)
        code = {"f64": "d", "i32": "i", "i64": "q", "u64": "Q"}[field.kind]
        return self.numbers(code, field.count, field.name)

    def end(self) -> None:
        if self.pos != len(self.data):
            raise StateFormatError(f"malformed payload: {len(self.data) - self.pos} bytes after its end")


def seal(model_name: str, token: str, payload: bytes) -> bytes:
    """The blob of ``payload``: header, model name and token, payload."""
    body = Writer()
    body.text(model_name)
    body.text(token)
    rest = body.payload() + payload
    size = HEADER_SIZE + len(rest)
    return MAGIC + struct.pack("<III", FORMAT_VERSION, size, zlib.crc32(rest)) + rest


def open_blob(blob: bytes, model_name: str, token: str, size: int | None = None) -> bytes:
    """The payload of ``blob``, checked against this FMU's model name and state token;
    StateFormatError naming the first problem (the native layer checks in the same order).
    ``size``: the host's byte count when it is beyond :data:`MAX_STATE_SIZE` (the loader then
    hands over no bytes)."""
    n = len(blob) if size is None else size
    if n < HEADER_SIZE:
        raise StateFormatError(f"the serialized state has {n} bytes, fewer than its {HEADER_SIZE}-byte header")
    if n > MAX_STATE_SIZE:
        raise StateFormatError(f"the serialized state has {n} bytes, more than the {MAX_STATE_SIZE} accepted")
    if blob[:8] != MAGIC:
        raise StateFormatError("not an orthoglide FMU state (its first 8 bytes are not \"OGFMUSTA\")")
    version, size, checksum = struct.unpack("<III", blob[8:HEADER_SIZE])
    if version != FORMAT_VERSION:
        raise StateFormatError(f"state format version {version}, this FMU reads version {FORMAT_VERSION}")
    if size != n:
        raise StateFormatError(f"the header gives {size} bytes, but the serialized state has {n} "
                               "(truncated or padded)")
    computed = zlib.crc32(blob[HEADER_SIZE:])
    if computed != checksum:
        raise StateFormatError(f"checksum mismatch (CRC-32 0x{checksum:08x} in the header, 0x{computed:08x} "
                               "computed): the serialized state is corrupted")
    reader = Reader(blob[HEADER_SIZE:])
    name = reader.text("the model name", 256)
    if name != model_name:
        raise StateFormatError(f"a state of {name}, not of {model_name}")
    found = reader.text("the state token", 256)
    if found != token:
        raise StateFormatError(f"a state of another build of {model_name} (state token {found}, this FMU's "
                               f"is {token})")
    return blob[HEADER_SIZE + reader.pos:]


def c_header(folder: str) -> str:
    """``state_layout.h`` of the models in ``folder``: MODEL_FEEDTHROUGH and the functions that
    write and read the model's fields in :data:`LAYOUTS` order, through the accessors the model
    defines in its model_state.h (``STATE_FIELD_<name>(m)``, and for f64v ``STATE_COUNT_<name>(m)``)."""
    layout = LAYOUTS[folder]
    write, read = [], []
    for f in layout.fields:
        if f.kind == "f64v":
            write.append(f"    state_put_f64v(w, STATE_FIELD_{f.name}(m), STATE_COUNT_{f.name}(m));")
            read.append(f"    state_get_f64v(r, \"{f.name}\", m == NULL ? NULL : STATE_FIELD_{f.name}(m), "
                        f"m == NULL ? -1 : STATE_COUNT_{f.name}(m), {f.capacity});")
        else:
            write.append(f"    state_put_{f.kind}s(w, STATE_FIELD_{f.name}(m), {f.count});")
            read.append(f"    state_get_{f.kind}s(r, \"{f.name}\", m == NULL ? NULL : STATE_FIELD_{f.name}(m), "
                        f"{f.count});")
    return "\n".join([
        f"/* state_layout.h of the {folder} models: GENERATED by src/native_fmus from",
        " * fmu_support.state_format.LAYOUTS (docs/fmu-state.md). Do not edit. */",
        "#ifndef ORTHOGLIDE_STATE_LAYOUT_H",
        "#define ORTHOGLIDE_STATE_LAYOUT_H",
        "#include \"fmu_state.h\"",
        "",
        f"#define MODEL_FEEDTHROUGH {1 if layout.feedthrough else 0}",
        "",
        "/* the model's own fields, after the common sections */",
        "static void write_model_fields(StateWriter *w, const Model *m)",
        "{",
        *(write or ["    (void)w;", "    (void)m;"]),
        "}",
        "",
        "/* m == NULL: check only; else store (an f64v's count must equal the built model's) */",
        "static void read_model_fields(StateReader *r, Model *m)",
        "{",
        *(read or ["    (void)r;", "    (void)m;"]),
        "}",
        "#endif",
        "",
    ])
