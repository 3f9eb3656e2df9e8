/*
 * state_host.c -- the FMU state of one FMI 3.0 co-simulation FMU from C (docs/fmu-state.md), for
 * tests/native/conformance/test_fmu_state_host.py (x86-64, -fsanitize=address,undefined) and
 * tests/native/platforms/test_aarch64.py (zig-built for aarch64-linux, under qemu-aarch64).
 *
 *   state_host save <library> <token> <resource-path> <steps> <save_at> <blob-file> [i:vr=value ...] [o:vr ...]
 *       initialise, step `steps` times with the inputs held, write the serialized state after step
 *       `save_at` into blob-file
 *   state_host restore <library> <token> <resource-path> <steps> <save_at> <blob-file> <initialise> [i:...] [o:...]
 *       a fresh instance (initialised and stepped once first if <initialise> is 1, else right after
 *       fmi3InstantiateCoSimulation, as fmusim's --initial-fmu-state-file), deserialize blob-file,
 *       set it, free it, and step on from step save_at
 *   state_host bad <library> <token> <resource-path> <steps> <save_at> <blob-file> <other-blob-file> [i:...] [o:...]
 *       initialise, step save_at times, then feed bad blobs (printed "case <name> <status>"), then
 *       step on from save_at as if nothing happened
 *   state_host rollback <library> <token> <resource-path> <steps> <save_at> <unused> <unused> [i:...] [o:...]
 *       initialise, step save_at times, get the state (in memory, not serialized), step on; set it
 *       back into the same instance (its own state: a copy of its memory), step on again; set it
 *       into a second instance, initialised and stepped once first (another's state: the checked
 *       blob), step on there: the rows from save_at three times
 *
 * Every mode prints, for each step k >= save_at, one line: the outputs after step k ("%.17g").
 * Exit code 0 when every expected call went through, 1 when one failed, 2 for a usage error.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3FunctionTypes.h"
#include "host_util.h"

static struct {
    fmi3InstantiateCoSimulationTYPE *instantiate;
    fmi3FreeInstanceTYPE *free_instance;
    fmi3EnterInitializationModeTYPE *enter;
    fmi3ExitInitializationModeTYPE *exit_init;
    fmi3SetFloat64TYPE *set_float64;
    fmi3GetFloat64TYPE *get_float64;
    fmi3DoStepTYPE *do_step;
    fmi3GetFMUStateTYPE *get_state;
    fmi3SetFMUStateTYPE *set_state;
    fmi3FreeFMUStateTYPE *free_state;
    fmi3SerializedFMUStateSizeTYPE *state_size;
    fmi3SerializeFMUStateTYPE *serialize;
    fmi3DeserializeFMUStateTYPE *deserialize;
} F;

static HostVariables vars;
static const char *token, *resources;
static const double H = 2.5e-3; /* [s] */

static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message)
{
    (void)env;
    fprintf(stderr, "log %d %s %s\n", (int)status, category, message);
}

static int load(const char *library)
{
    HostLibrary lib = host_load(library);
    return lib != NULL && HOST_BIND(lib, library, F.instantiate, "fmi3InstantiateCoSimulation") &&
           HOST_BIND(lib, library, F.free_instance, "fmi3FreeInstance") &&
           HOST_BIND(lib, library, F.enter, "fmi3EnterInitializationMode") &&
           HOST_BIND(lib, library, F.exit_init, "fmi3ExitInitializationMode") &&
           HOST_BIND(lib, library, F.set_float64, "fmi3SetFloat64") &&
           HOST_BIND(lib, library, F.get_float64, "fmi3GetFloat64") && HOST_BIND(lib, library, F.do_step, "fmi3DoStep") &&
           HOST_BIND(lib, library, F.get_state, "fmi3GetFMUState") &&
           HOST_BIND(lib, library, F.set_state, "fmi3SetFMUState") &&
           HOST_BIND(lib, library, F.free_state, "fmi3FreeFMUState") &&
           HOST_BIND(lib, library, F.state_size, "fmi3SerializedFMUStateSize") &&
           HOST_BIND(lib, library, F.serialize, "fmi3SerializeFMUState") &&
           HOST_BIND(lib, library, F.deserialize, "fmi3DeserializeFMUState");
}

static fmi3Instance fresh(void)
{
    return F.instantiate("state", token, resources, fmi3False, fmi3True, fmi3False, fmi3False, NULL, 0, NULL, logger,
                         NULL);
}

static int initialise(fmi3Instance c)
{
    return F.enter(c, fmi3False, 0.0, 0.0, fmi3False, 0.0) == fmi3OK && F.exit_init(c) == fmi3OK;
}

/* Step k: the inputs, then [k h, (k + 1) h]; prints the outputs after it when `print`. */
static int step(fmi3Instance c, int k, int print)
{
    fmi3Boolean event, terminate, early;
    fmi3Float64 last;
    size_t i;
    if (vars.inputs > 0 && F.set_float64(c, vars.input, vars.inputs, vars.input_value, vars.inputs) != fmi3OK) {
        return 0;
    }
    if (F.do_step(c, k * H, H, fmi3True, &event, &terminate, &early, &last) != fmi3OK) {
        return 0;
    }
    for (i = 0; print && i < vars.outputs; i++) {
        fmi3Float64 value;
        if (F.get_float64(c, &vars.output[i], 1, &value, 1) != fmi3OK) {
            return 0;
        }
        printf(i + 1 < vars.outputs ? "%.17g " : "%.17g\n", value);
    }
    return 1;
}

/* The serialized state of c, malloc'ed (NULL on failure). */
static unsigned char *serialize(fmi3Instance c, size_t *size)
{
    fmi3FMUState state = NULL;
    unsigned char *bytes = NULL;
    if (F.get_state(c, &state) != fmi3OK || F.state_size(c, state, size) != fmi3OK ||
        (bytes = (unsigned char *)malloc(*size)) == NULL || F.serialize(c, state, bytes, *size) != fmi3OK) {
        free(bytes);
        bytes = NULL;
    }
    F.free_state(c, &state);
    return bytes;
}

static unsigned char *read_file(const char *path, size_t *size)
{
    FILE *f = fopen(path, "rb");
    unsigned char *bytes = NULL;
    long n;
    if (f != NULL && fseek(f, 0, SEEK_END) == 0 && (n = ftell(f)) >= 0 && fseek(f, 0, SEEK_SET) == 0 &&
        (bytes = (unsigned char *)malloc((size_t)n + 1)) != NULL && fread(bytes, 1, (size_t)n, f) == (size_t)n) {
        *size = (size_t)n;
    } else {
        free(bytes);
        bytes = NULL;
        fprintf(stderr, "cannot read %s\n", path);
    }
    if (f != NULL) fclose(f);
    return bytes;
}

/* Deserialize bytes into a state and set it; the state freed. */
static int restore(fmi3Instance c, const unsigned char *bytes, size_t size)
{
    fmi3FMUState state = NULL;
    int ok = F.deserialize(c, bytes, size, &state) == fmi3OK && F.set_state(c, state) == fmi3OK;
    F.free_state(c, &state);
    return ok && state == NULL;
}

/* A bad blob: "case <name> <status of fmi3DeserializeFMUState>"; 0 if it was not refused. */
static int refused(fmi3Instance c, const char *name, const unsigned char *bytes, size_t size)
{
    fmi3FMUState state = NULL;
    fmi3Status status = F.deserialize(c, bytes, size, &state);
    printf("case %s %d\n", name, (int)status);
    return status == fmi3Error && state == NULL;
}

static int bad_blobs(fmi3Instance c, const unsigned char *good, size_t n, const unsigned char *other, size_t m)
{
    unsigned char *copy = (unsigned char *)malloc(n);
    fmi3FMUState state = NULL;
    unsigned char small[4];
    int ok = copy != NULL;
    if (!ok) return 0;
    ok &= refused(c, "empty", NULL, 0);
    ok &= refused(c, "header_only", good, 20);
    ok &= refused(c, "truncated", good, n - 5);
    memcpy(copy, good, n);
    copy[n / 2] ^= 0x10;
    ok &= refused(c, "corrupted", copy, n);
    memcpy(copy, good, n);
    copy[8] = 2;
    ok &= refused(c, "version", copy, n);
    memcpy(copy, good, n);
    copy[0] = 'X';
    ok &= refused(c, "magic", copy, n);
    ok &= refused(c, "other_model", other, m);
    ok &= refused(c, "huge", good, (size_t)1 << 30); /* refused by its size: the bytes beyond n are never read */
    /* misuse of the other state calls */
    printf("case set_null %d\n", (int)F.set_state(c, NULL));
    printf("case size_null %d\n", (int)F.state_size(c, NULL, &n));
    if (F.get_state(c, &state) == fmi3OK) {
        printf("case serialize_short %d\n", (int)F.serialize(c, state, small, sizeof small));
        F.free_state(c, &state);
    }
    printf("case free_null %d\n", (int)F.free_state(c, &state)); /* *state is NULL: nothing to free, OK */
    free(copy);
    return ok && state == NULL;
}

/* The rollback mode (file comment): 0 if a call failed. */
static int roll_back(fmi3Instance c, int steps, int save_at)
{
    fmi3FMUState state = NULL;
    fmi3Instance d;
    int k, ok = initialise(c);
    for (k = 0; ok && k < save_at; k++) ok = step(c, k, 0);
    ok = ok && F.get_state(c, &state) == fmi3OK;
    for (k = save_at; ok && k < steps; k++) ok = step(c, k, 1);
    ok = ok && F.set_state(c, state) == fmi3OK;
    for (k = save_at; ok && k < steps; k++) ok = step(c, k, 1);
    if (ok && (d = fresh()) != NULL) {
        ok = initialise(d) && step(d, 0, 0) && F.set_state(d, state) == fmi3OK;
        for (k = save_at; ok && k < steps; k++) ok = step(d, k, 1);
        F.free_instance(d);
    } else {
        ok = 0;
    }
    F.free_state(c, &state);
    return ok;
}

int main(int argc, char **argv)
{
    const char *mode = argc > 1 ? argv[1] : "";
    int steps, save_at, first = 8, k, ok = 1;
    fmi3Instance c;
    size_t n = 0, m = 0;
    unsigned char *blob = NULL, *other = NULL;
    if (argc < 8 || (strcmp(mode, "save") && strcmp(mode, "restore") && strcmp(mode, "bad") &&
                     strcmp(mode, "rollback"))) {
        fprintf(stderr, "usage: state_host save|restore|bad|rollback <library> <token> <resource-path> <steps> <save_at> "
                        "<blob-file> [<initialise>|<other-blob-file>] [i:vr=value ...] [o:vr ...]\n");
        return 2;
    }
    token = argv[3];
    resources = argv[4];
    steps = atoi(argv[5]);
    save_at = atoi(argv[6]);
    if (strcmp(mode, "save") != 0) first = 9;
    if (argc < first || !host_read_variables(first, argc, argv, "io", &vars) || !load(argv[2])) {
        return 2;
    }
    if ((c = fresh()) == NULL) return 1;
    if (!strcmp(mode, "save")) {
        FILE *f;
        ok = initialise(c);
        if (ok && save_at == 0) {
            ok = (blob = serialize(c, &n)) != NULL && (f = fopen(argv[7], "wb")) != NULL && fwrite(blob, 1, n, f) == n &&
                 fclose(f) == 0;
        }
        for (k = 0; ok && k < steps; k++) {
            ok = step(c, k, k >= save_at);
            if (ok && k + 1 == save_at) {
                ok = (blob = serialize(c, &n)) != NULL && (f = fopen(argv[7], "wb")) != NULL &&
                     fwrite(blob, 1, n, f) == n && fclose(f) == 0;
            }
        }
    } else if (!strcmp(mode, "restore")) {
        ok = (blob = read_file(argv[7], &n)) != NULL;
        if (ok && atoi(argv[8]) == 1) ok = initialise(c) && step(c, 0, 0);
        ok = ok && restore(c, blob, n);
        for (k = save_at; ok && k < steps; k++) ok = step(c, k, 1);
    } else if (!strcmp(mode, "rollback")) {
        ok = roll_back(c, steps, save_at);
    } else {
        ok = (blob = read_file(argv[7], &n)) != NULL && (other = read_file(argv[8], &m)) != NULL && initialise(c);
        for (k = 0; ok && k < save_at; k++) ok = step(c, k, 0);
        ok = ok && bad_blobs(c, blob, n, other, m);
        for (k = save_at; ok && k < steps; k++) ok = step(c, k, 1);
    }
    F.free_instance(c);
    free(blob);
    free(other);
    return ok ? 0 : 1;
}
