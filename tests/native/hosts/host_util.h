/*
 * host_util.h -- what the C test hosts share: opening an FMU's shared library, taking its FMI
 * functions, and reading the hosts' variable arguments. Header only (static inline functions), so
 * that every host stays one source file on the tests' compile lines (gcc, sanitizers, mingw-w64,
 * zig for aarch64).
 */
#ifndef HOST_UTIL_H
#define HOST_UTIL_H

#include <stdio.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
typedef HMODULE HostLibrary;
typedef FARPROC HostSymbol;
static inline HostLibrary host_open(const char *path) { return LoadLibraryA(path); }
static inline HostSymbol host_symbol(HostLibrary lib, const char *name) { return GetProcAddress(lib, name); }
static inline const char *host_load_error(void) { return "LoadLibrary failed"; }
#else
#include <dlfcn.h>
typedef void *HostLibrary;
typedef void *HostSymbol;
static inline HostLibrary host_open(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static inline HostSymbol host_symbol(HostLibrary lib, const char *name) { return dlsym(lib, name); }
static inline const char *host_load_error(void) { return dlerror(); }
#endif

/* The shared library at `path`, or NULL with a message on stderr. */
static inline HostLibrary host_load(const char *path)
{
    HostLibrary lib = host_open(path);
    if (lib == NULL) {
        fprintf(stderr, "cannot load %s: %s\n", path, host_load_error());
    }
    return lib;
}

/* Store the function `name` of `lib` (loaded from `path`) into the function pointer at `function`,
 * `size` bytes, through memcpy: ISO C has no cast between dlsym's void * and a function pointer.
 * 0 with a message on stderr when the library does not export it. */
static inline int host_bind(HostLibrary lib, const char *path, const char *name, void *function, size_t size)
{
    HostSymbol address = host_symbol(lib, name);
    if (address == NULL || size != sizeof address) {
        fprintf(stderr, "%s does not export %s\n", path, name);
        return 0;
    }
    memcpy(function, &address, size);
    return 1;
}

/* host_bind into the function pointer lvalue `pointer` */
#define HOST_BIND(lib, path, pointer, name) host_bind((lib), (path), (name), &(pointer), sizeof(pointer))

#define HOST_MAX_VARIABLES 64

/* The variables of a host's command line: Real parameters and inputs with their values, outputs. */
typedef struct {
    unsigned int parameter[HOST_MAX_VARIABLES], input[HOST_MAX_VARIABLES], output[HOST_MAX_VARIABLES];
    double parameter_value[HOST_MAX_VARIABLES], input_value[HOST_MAX_VARIABLES];
    size_t parameters, inputs, outputs;
} HostVariables;

/* Add "p:vr=value" (a Real parameter), "i:vr=value" (a Real input) or "o:vr" (an output) to `v`,
 * each kind only if its letter is in `kinds`; 0 for another text or a full list. */
static inline int host_add_variable(const char *text, const char *kinds, HostVariables *v)
{
    unsigned int vr;
    double value;
    if (strchr(kinds, 'p') != NULL && v->parameters < HOST_MAX_VARIABLES && sscanf(text, "p:%u=%lf", &vr, &value) == 2) {
        v->parameter[v->parameters] = vr;
        v->parameter_value[v->parameters++] = value;
    } else if (strchr(kinds, 'i') != NULL && v->inputs < HOST_MAX_VARIABLES && sscanf(text, "i:%u=%lf", &vr, &value) == 2) {
        v->input[v->inputs] = vr;
        v->input_value[v->inputs++] = value;
    } else if (strchr(kinds, 'o') != NULL && v->outputs < HOST_MAX_VARIABLES && sscanf(text, "o:%u", &vr) == 1) {
        v->output[v->outputs++] = vr;
    } else {
        return 0;
    }
    return 1;
}

/* Read argv[first] .. argv[argc - 1] into `v` (emptied first) with host_add_variable; 0 with a
 * message on stderr at the first argument it refuses. */
static inline int host_read_variables(int first, int argc, char **argv, const char *kinds, HostVariables *v)
{
    int a;
    v->parameters = v->inputs = v->outputs = 0;
    for (a = first; a < argc; a++) {
        if (!host_add_variable(argv[a], kinds, v)) {
            fprintf(stderr, "bad argument %s (or more than %d of its kind)\n", argv[a], HOST_MAX_VARIABLES);
            return 0;
        }
    }
    return 1;
}

#endif
