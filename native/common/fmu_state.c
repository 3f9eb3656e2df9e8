/*
 * fmu_state.c -- serialization of an instance's state (see fmu_state.h and docs/fmu-state.md).
 *
 * Blob: header (magic, format version, total size, CRC-32 of what follows it), the model name and
 * the state token (MODEL_STATE_TOKEN: the instantiation token of the model's pythonfmu FMU, shared
 * by its three FMUs), then the payload:
 *   common   u8 FMI state, u8 model built, f64 start time [s], f64 time [s], str failure
 *   values   u32 count, every parameter and input in value-reference order (Real f64, Integer i32,
 *            Boolean u8, String str)
 *   model    only when built: u8 outputs pending (feedthrough models: the next read evaluates the
 *            law), every output in value-reference order (f64; 0 while pending), then the model's
 *            own fields (generated state_layout.h)
 */
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmu_state.h"
#include "state_layout.h" /* GENERATED: MODEL_FEEDTHROUGH, write_model_fields, read_model_fields */

#define STATE_TAG 0x4F474653u /* "OGFS" */
#define N_STATES 5

/* ---- encoding ------------------------------------------------------------------------------- */

static void put_bytes(StateWriter *w, const void *bytes, size_t n)
{
    if (w->data != NULL && n > 0) {
        memcpy(w->data + w->n, bytes, n);
    }
    w->n += n;
}

static void put_le(StateWriter *w, uint64_t value, int n)
{
    unsigned char b[8];
    int i;
    for (i = 0; i < n; i++) {
        b[i] = (unsigned char)(value >> (8 * i));
    }
    put_bytes(w, b, (size_t)n);
}

static uint64_t bits_of(double value)
{
    uint64_t bits;
    memcpy(&bits, &value, sizeof bits); /* IEEE 754 binary64 on every target of this project */
    return bits;
}

void state_put_u8(StateWriter *w, unsigned value) { put_le(w, value, 1); }
void state_put_u32(StateWriter *w, uint32_t value) { put_le(w, value, 4); }

void state_put_f64s(StateWriter *w, const double *values, int n)
{
    int i;
    for (i = 0; i < n; i++) put_le(w, bits_of(values[i]), 8);
}

void state_put_i32s(StateWriter *w, const int *values, int n)
{
    int i;
    for (i = 0; i < n; i++) put_le(w, (uint32_t)values[i], 4);
}

void state_put_i64s(StateWriter *w, const long *values, int n)
{
    int i;
    for (i = 0; i < n; i++) put_le(w, (uint64_t)(int64_t)values[i], 8);
}

void state_put_u64s(StateWriter *w, const uint64_t *values, int n)
{
    int i;
    for (i = 0; i < n; i++) put_le(w, values[i], 8);
}

void state_put_f64v(StateWriter *w, const double *values, int n)
{
    state_put_u32(w, (uint32_t)n);
    state_put_f64s(w, values, n);
}

void state_put_text(StateWriter *w, const char *text)
{
    size_t n = strlen(text);
    state_put_u32(w, (uint32_t)n);
    put_bytes(w, text, n);
}

/* ---- decoding ------------------------------------------------------------------------------- */

static void fail(StateReader *r, const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* Keep the first problem only. */
static void fail(StateReader *r, const char *format, ...)
{
    va_list args;
    if (r->error[0] != '\0') {
        return;
    }
    va_start(args, format);
    vsnprintf(r->error, sizeof r->error, format, args);
    va_end(args);
}

/* The next n bytes, or NULL (the error set) */
static const unsigned char *take(StateReader *r, size_t n, const char *what)
{
    const unsigned char *p;
    if (r->error[0] != '\0') {
        return NULL;
    }
    if (n > r->size - r->pos) {
        fail(r, "malformed payload: it ends inside %s", what);
        return NULL;
    }
    p = r->data + r->pos;
    r->pos += n;
    return p;
}

static uint64_t le(const unsigned char *p, int n)
{
    uint64_t value = 0;
    int i;
    for (i = n - 1; i >= 0; i--) {
        value = value << 8 | p[i];
    }
    return value;
}

static int get_u8(StateReader *r, const char *what, unsigned limit)
{
    const unsigned char *p = take(r, 1, what);
    if (p == NULL) return 0;
    if (*p > limit) {
        fail(r, "malformed payload: %s = %u, at most %u", what, (unsigned)*p, limit);
        return 0;
    }
    return *p;
}

static uint32_t get_u32(StateReader *r, const char *what)
{
    const unsigned char *p = take(r, 4, what);
    return p == NULL ? 0 : (uint32_t)le(p, 4);
}

static double get_f64(StateReader *r, const char *what)
{
    const unsigned char *p = take(r, 8, what);
    uint64_t bits = p == NULL ? 0 : le(p, 8);
    double value;
    memcpy(&value, &bits, sizeof value);
    return value;
}

void state_get_f64s(StateReader *r, const char *what, double *values, int n)
{
    int i;
    for (i = 0; i < n; i++) {
        double v = get_f64(r, what);
        if (values != NULL && r->error[0] == '\0') values[i] = v;
    }
}

void state_get_i32s(StateReader *r, const char *what, int *values, int n)
{
    int i;
    for (i = 0; i < n; i++) {
        const unsigned char *p = take(r, 4, what);
        if (p != NULL && values != NULL) values[i] = (int)(int32_t)(uint32_t)le(p, 4);
    }
}

void state_get_i64s(StateReader *r, const char *what, long *values, int n)
{
    int i;
    for (i = 0; i < n; i++) {
        const unsigned char *p = take(r, 8, what);
        int64_t v = p == NULL ? 0 : (int64_t)le(p, 8);
        if (p != NULL && (v < LONG_MIN || v > LONG_MAX)) {
            fail(r, "malformed payload: %s = %lld does not fit a long", what, (long long)v);
        } else if (p != NULL && values != NULL) {
            values[i] = (long)v;
        }
    }
}

void state_get_u64s(StateReader *r, const char *what, uint64_t *values, int n)
{
    int i;
    for (i = 0; i < n; i++) {
        const unsigned char *p = take(r, 8, what);
        if (p != NULL && values != NULL) values[i] = le(p, 8);
    }
}

void state_get_f64v(StateReader *r, const char *what, double *values, int count, int capacity)
{
    uint32_t n = get_u32(r, what);
    if (r->error[0] != '\0') return;
    if (n > (uint32_t)capacity) {
        fail(r, "malformed payload: %s has %lu values, at most %d", what, (unsigned long)n, capacity);
        return;
    }
    if (count >= 0 && n != (uint32_t)count) {
        fail(r, "malformed payload: %s has %lu values, the model built from the state's parameters has %d",
             what, (unsigned long)n, count);
        return;
    }
    state_get_f64s(r, what, values, (int)n);
}

/* A string of at most capacity - 1 bytes without NUL into out (NULL: check only). */
static void get_text(StateReader *r, const char *what, char *out, size_t capacity)
{
    uint32_t n = get_u32(r, what);
    const unsigned char *p;
    if (r->error[0] != '\0') return;
    if (n >= capacity) {
        fail(r, "malformed payload: %s has %lu bytes, at most %lu", what, (unsigned long)n, (unsigned long)capacity - 1);
        return;
    }
    p = take(r, n, what);
    if (p == NULL) return;
    if (memchr(p, '\0', n) != NULL) {
        fail(r, "malformed payload: %s holds a NUL byte", what);
        return;
    }
    if (out != NULL) {
        memcpy(out, p, n);
        out[n] = '\0';
    }
}

uint32_t state_crc32(const unsigned char *data, size_t n)
{
    uint32_t crc = 0xFFFFFFFFu;
    size_t i;
    int k;
    for (i = 0; i < n; i++) {
        crc ^= data[i];
        for (k = 0; k < 8; k++) {
            crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
        }
    }
    return crc ^ 0xFFFFFFFFu;
}

/* ---- the payload ---------------------------------------------------------------------------- */

static int model_built(const Instance *inst)
{
    return inst->built && !inst->parameters_changed && inst->state != STATE_INSTANTIATED &&
           inst->state != STATE_FAILED;
}

static void write_payload(StateWriter *w, Instance *inst)
{
    const int built = model_built(inst);
    const int pending = built && MODEL_FEEDTHROUGH && inst->outputs_stale &&
                        (inst->state == STATE_INITIALIZATION || inst->state == STATE_STEP_MODE);
    size_t i, n = 0;
    state_put_u8(w, (unsigned)inst->state);
    state_put_u8(w, (unsigned)built);
    state_put_f64s(w, &inst->start_time, 1);
    state_put_f64s(w, &inst->time, 1);
    state_put_text(w, inst->state == STATE_FAILED ? inst->failure : "");
    for (i = 0; i < MODEL_N_VARIABLES; i++) n += VARIABLES[i].causality != MODEL_OUTPUT;
    state_put_u32(w, (uint32_t)n);
    for (i = 0; i < MODEL_N_VARIABLES; i++) {
        const VarInfo *info = &VARIABLES[i];
        const char *slot = slot_of(inst, info);
        int value;
        if (info->causality == MODEL_OUTPUT) continue;
        switch (info->type) {
        case TYPE_REAL: state_put_f64s(w, (const double *)(const void *)slot, 1); break;
        case TYPE_INTEGER: memcpy(&value, slot, sizeof value); state_put_i32s(w, &value, 1); break;
        case TYPE_BOOLEAN: memcpy(&value, slot, sizeof value); state_put_u8(w, value != 0); break;
        default: state_put_text(w, slot); break;
        }
    }
    if (!built) return;
    state_put_u8(w, (unsigned)pending);
    for (i = 0; i < MODEL_N_VARIABLES; i++) {
        double value = pending ? 0.0 : real_of(inst, &VARIABLES[i]);
        if (VARIABLES[i].causality == MODEL_OUTPUT) state_put_f64s(w, &value, 1);
    }
    write_model_fields(w, &inst->model);
}

/* Read the payload: inst == NULL checks only; else into a reset instance (the build is the caller's,
 * between the two halves: `built_hook` runs after the values, before the model section). Returns
 * the model-built flag, or -1 (r->error set). */
static int read_payload(StateReader *r, Instance *inst, int (*built_hook)(Instance *, StateReader *))
{
    const int code = get_u8(r, "the FMI state", N_STATES - 1);
    const int built = get_u8(r, "the model-built flag", 1);
    double times[2];
    uint32_t n, expected = 0;
    size_t i;
    state_get_f64s(r, "the start time", times, 2);
    if (r->error[0] == '\0' && !(isfinite(times[0]) && isfinite(times[1]))) {
        fail(r, "malformed payload: the start time or the time is not finite");
    }
    get_text(r, "the failure message", inst != NULL ? inst->failure : NULL, LOG_CAPACITY);
    if (r->error[0] == '\0' && built && (code == STATE_INSTANTIATED || code == STATE_FAILED)) {
        fail(r, "malformed payload: a built model in state %s", state_name((State)code));
    }
    for (i = 0; i < MODEL_N_VARIABLES; i++) expected += VARIABLES[i].causality != MODEL_OUTPUT;
    n = get_u32(r, "the number of values");
    if (r->error[0] == '\0' && n != expected) {
        fail(r, "malformed payload: %lu values, this model has %lu parameters and inputs", (unsigned long)n,
             (unsigned long)expected);
    }
    for (i = 0; i < MODEL_N_VARIABLES && r->error[0] == '\0'; i++) {
        const VarInfo *info = &VARIABLES[i];
        char *slot = inst != NULL ? slot_of(inst, info) : NULL;
        int value = 0;
        if (info->causality == MODEL_OUTPUT) continue;
        switch (info->type) {
        case TYPE_REAL: state_get_f64s(r, info->name, (double *)(void *)slot, 1); break;
        case TYPE_INTEGER:
            state_get_i32s(r, info->name, &value, 1);
            if (slot != NULL) memcpy(slot, &value, sizeof value);
            break;
        case TYPE_BOOLEAN:
            value = get_u8(r, info->name, 1);
            if (slot != NULL) memcpy(slot, &value, sizeof value);
            break;
        default: get_text(r, info->name, slot, MODEL_STRING_CAPACITY); break;
        }
    }
    if (r->error[0] == '\0' && !built && (code == STATE_STEP_MODE || code == STATE_TERMINATED)) {
        fail(r, "malformed payload: state %s without a built model", state_name((State)code));
    }
    if (r->error[0] != '\0') return -1;
    if (inst != NULL) {
        inst->state = (State)code;
        inst->start_time = times[0];
        inst->time = times[1];
    }
    if (built) {
        int pending;
        if (inst != NULL && !built_hook(inst, r)) return -1;
        pending = get_u8(r, "the outputs-pending flag", 1);
        for (i = 0; i < MODEL_N_VARIABLES; i++) {
            if (VARIABLES[i].causality == MODEL_OUTPUT) {
                state_get_f64s(r, VARIABLES[i].name, inst != NULL ? (double *)(void *)slot_of(inst, &VARIABLES[i]) : NULL, 1);
            }
        }
        read_model_fields(r, inst != NULL ? &inst->model : NULL);
        if (inst != NULL) inst->outputs_stale = pending;
    }
    if (r->error[0] == '\0' && r->pos != r->size) {
        fail(r, "malformed payload: %lu bytes after its end", (unsigned long)(r->size - r->pos));
    }
    return r->error[0] != '\0' ? -1 : built;
}

/* ---- blobs ---------------------------------------------------------------------------------- */

static void write_blob(StateWriter *w, Instance *inst)
{
    size_t start = w->n;
    uint32_t crc;
    put_bytes(w, STATE_MAGIC, 8);
    state_put_u32(w, STATE_FORMAT_VERSION);
    state_put_u32(w, 0); /* size and checksum: filled in below */
    state_put_u32(w, 0);
    state_put_text(w, MODEL_NAME);
    state_put_text(w, MODEL_STATE_TOKEN);
    write_payload(w, inst);
    if (w->data != NULL) {
        unsigned char *blob = w->data + start;
        size_t n = w->n - start;
        StateWriter head = {NULL, 0};
        head.data = blob + 12;
        state_put_u32(&head, (uint32_t)n);
        crc = state_crc32(blob + STATE_HEADER_SIZE, n - STATE_HEADER_SIZE);
        state_put_u32(&head, crc);
    }
}

static FmuState *new_state(Instance *inst, const char *function, size_t size)
{
    FmuState *state = (FmuState *)malloc(sizeof *state + size);
    if (state == NULL) {
        log_formatted(inst, MODEL_ERROR, "%s '%s': %s: out of memory for a state of %u bytes", MODEL_NAME,
                      inst->name, function, (unsigned)size);
        return NULL;
    }
    state->tag = STATE_TAG;
    state->owner = NULL;
    state->library = VARIABLES;
    state->size = size;
    return state;
}

static void take_snapshot(InstanceSnapshot *snap, const Instance *inst)
{
    snap->model = inst->model;
    snap->state = inst->state;
    snap->built = inst->built;
    snap->parameters_changed = inst->parameters_changed;
    snap->outputs_stale = inst->outputs_stale;
    snap->start_time = inst->start_time;
    snap->time = inst->time;
    memcpy(snap->failure, inst->failure, sizeof snap->failure);
}

static void put_snapshot(Instance *inst, const InstanceSnapshot *snap)
{
    inst->model = snap->model; /* its pointers are into this very instance, as when it was got */
    inst->state = snap->state;
    inst->built = snap->built;
    inst->parameters_changed = snap->parameters_changed;
    inst->outputs_stale = snap->outputs_stale;
    inst->start_time = snap->start_time;
    inst->time = snap->time;
    memcpy(inst->failure, snap->failure, sizeof inst->failure);
}

FmuState *state_capture(Instance *inst, const char *function)
{
    StateWriter w = {NULL, 0};
    FmuState *state;
    write_blob(&w, inst);
    if (w.n > STATE_MAX_SIZE) {
        log_formatted(inst, MODEL_ERROR, "%s '%s': %s: the state would have %u bytes, more than the %u accepted",
                      MODEL_NAME, inst->name, function, (unsigned)w.n, (unsigned)STATE_MAX_SIZE);
        return NULL;
    }
    state = new_state(inst, function, w.n);
    if (state != NULL) {
        w.data = state->bytes;
        w.n = 0;
        write_blob(&w, inst);
        state->owner = inst;
        take_snapshot(&state->snapshot, inst);
    }
    return state;
}

int state_is_ours(Instance *inst, const char *function, const void *state)
{
    uint32_t tag;
    if (state == NULL) {
        log_formatted(inst, MODEL_ERROR, "%s '%s': %s called with a NULL FMU state", MODEL_NAME, inst->name,
                      function);
        return 0;
    }
    memcpy(&tag, state, sizeof tag);
    if (tag != STATE_TAG) {
        log_formatted(inst, MODEL_ERROR, "%s '%s': %s: not an FMU state of this FMU", MODEL_NAME, inst->name,
                      function);
        return 0;
    }
    return 1;
}

/* "" if the blob passes every check that needs no build, else why not (into why). */
static void check_blob(const unsigned char *b, size_t n, char *why, size_t cap)
{
    StateReader r;
    uint32_t version, size, crc, computed;
    char name[256];
    why[0] = '\0';
    if (n < STATE_HEADER_SIZE) {
        snprintf(why, cap, "the serialized state has %u bytes, fewer than its %u-byte header", (unsigned)n,
                 STATE_HEADER_SIZE);
        return;
    }
    if (n > STATE_MAX_SIZE) {
        snprintf(why, cap, "the serialized state has %.0f bytes, more than the %u accepted", (double)n,
                 (unsigned)STATE_MAX_SIZE);
        return;
    }
    if (memcmp(b, STATE_MAGIC, 8) != 0) {
        snprintf(why, cap, "not an orthoglide FMU state (its first 8 bytes are not \"%s\")", STATE_MAGIC);
        return;
    }
    version = (uint32_t)le(b + 8, 4);
    size = (uint32_t)le(b + 12, 4);
    crc = (uint32_t)le(b + 16, 4);
    if (version != STATE_FORMAT_VERSION) {
        snprintf(why, cap, "state format version %u, this FMU reads version %u", (unsigned)version,
                 STATE_FORMAT_VERSION);
        return;
    }
    if (size != n) {
        snprintf(why, cap, "the header gives %u bytes, but the serialized state has %u (truncated or padded)",
                 (unsigned)size, (unsigned)n);
        return;
    }
    computed = state_crc32(b + STATE_HEADER_SIZE, n - STATE_HEADER_SIZE);
    if (computed != crc) {
        snprintf(why, cap, "checksum mismatch (CRC-32 0x%08x in the header, 0x%08x computed): the serialized state "
                 "is corrupted", (unsigned)crc, (unsigned)computed);
        return;
    }
    memset(&r, 0, sizeof r);
    r.data = b + STATE_HEADER_SIZE;
    r.size = n - STATE_HEADER_SIZE;
    get_text(&r, "the model name", name, sizeof name);
    if (r.error[0] == '\0' && strcmp(name, MODEL_NAME) != 0) {
        snprintf(why, cap, "a state of %s, not of %s", name, MODEL_NAME);
        return;
    }
    get_text(&r, "the state token", name, sizeof name);
    if (r.error[0] == '\0' && strcmp(name, MODEL_STATE_TOKEN) != 0) {
        snprintf(why, cap, "a state of another build of %s (state token %s, this FMU's is %s)", MODEL_NAME, name,
                 MODEL_STATE_TOKEN);
        return;
    }
    if (r.error[0] == '\0') {
        read_payload(&r, NULL, NULL);
    }
    if (r.error[0] != '\0') {
        snprintf(why, cap, "%s", r.error);
    }
}

FmuState *state_from_bytes(Instance *inst, const char *function, const unsigned char *bytes, size_t size)
{
    char why[LOG_CAPACITY + 256];
    FmuState *state;
    if (bytes == NULL && size > 0) {
        log_formatted(inst, MODEL_ERROR, "%s '%s': %s called with a NULL byte array", MODEL_NAME, inst->name,
                      function);
        return NULL;
    }
    check_blob(bytes, size, why, sizeof why);
    if (why[0] != '\0') {
        log_formatted(inst, MODEL_ERROR, "%s '%s': %s: %s", MODEL_NAME, inst->name, function, why);
        return NULL;
    }
    state = new_state(inst, function, size);
    if (state != NULL) {
        memcpy(state->bytes, bytes, size);
    }
    return state;
}

/* Between the values and the model section: build the model from the restored parameters. */
static int rebuild(Instance *inst, StateReader *r)
{
    if (!instance_build(inst)) {
        snprintf(r->error, sizeof r->error, "the model cannot be built from the state's parameters: %s", inst->failure);
        return 0;
    }
    return 1;
}

/* Apply a checked blob to the instance; 0 with the reason in why. */
static int apply(Instance *inst, const FmuState *state, char *why, size_t cap)
{
    StateReader r;
    const unsigned char *b = state->bytes;
    int built;
    memset(&r, 0, sizeof r);
    r.data = b + STATE_HEADER_SIZE;
    r.size = state->size - STATE_HEADER_SIZE;
    get_text(&r, "the model name", NULL, 256);
    get_text(&r, "the state token", NULL, 256);
    instance_reset(inst);
    built = read_payload(&r, inst, rebuild);
    if (built < 0) {
        snprintf(why, cap, "%s", r.error);
        return 0;
    }
    inst->built = built;
    inst->parameters_changed = !built;
    if (inst->state != STATE_FAILED) inst->failure[0] = '\0';
    return 1;
}

int state_restore(Instance *inst, const char *function, const FmuState *state)
{
    char why[LOG_CAPACITY + 256];
    FmuState *backup;
    if (state->owner == inst && state->library == VARIABLES) { /* its own state: a copy of its memory */
        put_snapshot(inst, &state->snapshot);
        return 1;
    }
    check_blob(state->bytes, state->size, why, sizeof why);
    if (why[0] != '\0') {
        log_formatted(inst, MODEL_ERROR, "%s '%s': %s: %s", MODEL_NAME, inst->name, function, why);
        return 0;
    }
    backup = state_capture(inst, function);
    if (backup == NULL) {
        return 0;
    }
    if (!apply(inst, state, why, sizeof why)) {
        char ignored[LOG_CAPACITY + 256];
        apply(inst, backup, ignored, sizeof ignored); /* as before the call: its model was built before */
        log_formatted(inst, MODEL_ERROR, "%s '%s': %s: %s", MODEL_NAME, inst->name, function, why);
        state_free(backup);
        return 0;
    }
    state_free(backup);
    return 1;
}

void state_free(FmuState *state)
{
    free(state);
}
