/*
 * fmu_state.h -- the FMU state of an instance as bytes: get/set and (de)serialization of both FMI
 * layers (docs/fmu-state.md; the format is declared in src/fmu_support/state_format.py, and the
 * pythonfmu flavour writes the same bytes).
 *
 * An FMU state of the layers is its serialized blob: fmiXGetFMUState serializes, fmiXSetFMUState
 * deserializes, so a serialized state and an in-memory one are restored by the same checked code.
 * One exception: a state set back into the very instance that got it (a host's roll-back, or a
 * campaign that restores the state after initialisation instead of initialising again) is a copy
 * of that instance's memory taken when it was got (InstanceSnapshot), copied back as it is: no
 * check, no model rebuild. Every number of a blob is written byte by byte in little-endian order:
 * the bytes do not depend on the host's endianness, struct padding or type sizes.
 *
 * None of this is on the step path: fmiXDoStep does no extra work for it.
 */
#ifndef FMU_STATE_H
#define FMU_STATE_H

#include <stddef.h>
#include <stdint.h>

#include "fmi_instance.h"

#define STATE_MAGIC "OGFMUSTA"
#define STATE_FORMAT_VERSION 1u
#define STATE_HEADER_SIZE 20u
#define STATE_MAX_SIZE ((size_t)1 << 24) /* [bytes]: 16 MiB (state_format.MAX_STATE_SIZE) */

/* Encoder: with data == NULL it only counts the bytes (n). */
typedef struct {
    unsigned char *data;
    size_t n;
} StateWriter;

/* Decoder: the first problem is kept in error ("" while none). */
typedef struct {
    const unsigned char *data;
    size_t size, pos;
    char error[LOG_CAPACITY + 256];
} StateReader;

void state_put_u8(StateWriter *w, unsigned value);
void state_put_u32(StateWriter *w, uint32_t value);
void state_put_f64s(StateWriter *w, const double *values, int n);
void state_put_i32s(StateWriter *w, const int *values, int n);
void state_put_i64s(StateWriter *w, const long *values, int n);
void state_put_u64s(StateWriter *w, const uint64_t *values, int n);
void state_put_f64v(StateWriter *w, const double *values, int n);
void state_put_text(StateWriter *w, const char *text);

/* values == NULL: check only. f64v: count -1 accepts any count up to capacity, else the blob's
 * count must equal it. */
void state_get_f64s(StateReader *r, const char *what, double *values, int n);
void state_get_i32s(StateReader *r, const char *what, int *values, int n);
void state_get_i64s(StateReader *r, const char *what, long *values, int n);
void state_get_u64s(StateReader *r, const char *what, uint64_t *values, int n);
void state_get_f64v(StateReader *r, const char *what, double *values, int count, int capacity);

/* CRC-32 (zlib's, polynomial 0xEDB88320) of n bytes. */
uint32_t state_crc32(const unsigned char *data, size_t n);

/* What of an Instance its FMU state holds (all of it but the host's name, resources, logger and
 * logging flag, which the instance keeps). */
typedef struct {
    Model model;
    State state;
    int built, parameters_changed, outputs_stale;
    double start_time, time;
    char failure[LOG_CAPACITY];
} InstanceSnapshot;

/* An FMU state of the layers: its blob, and for a state got from an instance that instance's memory. */
typedef struct {
    uint32_t tag;          /* STATE_TAG: an FMU state of this layer */
    const Instance *owner; /* the instance it was got from (NULL: deserialized) */
    const void *library;   /* VARIABLES of the library that got it: a state of another FMU is not a copy */
    InstanceSnapshot snapshot; /* the owner's memory when it was got (unused if owner is NULL) */
    size_t size;
    unsigned char bytes[];
} FmuState;

/* The instance's state as a new FmuState (malloc; NULL with a logged message), with its snapshot. */
FmuState *state_capture(Instance *inst, const char *function);

/* Whether `state` is an FmuState of this library (logged if not). */
int state_is_ours(Instance *inst, const char *function, const void *state);

/* A new FmuState of the bytes, after every check that needs no model build (header, checksum,
 * model name, state token, payload structure); NULL with a logged message. */
FmuState *state_from_bytes(Instance *inst, const char *function, const unsigned char *bytes, size_t size);

/* Restore the instance: a state it got itself from its snapshot, any other from its blob after
 * every check; 0 (logged) if the model cannot be built from the blob's parameters: the instance is
 * then as it was before the call. */
int state_restore(Instance *inst, const char *function, const FmuState *state);

void state_free(FmuState *state);

#endif
