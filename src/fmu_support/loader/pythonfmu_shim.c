/* pythonfmu_shim.c -- the binaries/linux64/<modelIdentifier>.so of our pythonfmu FMUs.
 *
 * pythonfmu's loader (libpythonfmu-export.so, beside this library in the FMU) calls the CPython
 * API but does not link libpython: in a Python process (FMPy, libcosimpy) the symbols are there,
 * in any other host (a C importer, ecos, libcosim's C tools, a compliance checker) dlopen fails
 * with "undefined symbol: _Py_NoneStruct". That failure happens at load time, not at the first
 * call: the loader reads Python's data objects (Py_None, the type objects) through relocations that
 * the dynamic linker resolves when it maps the library, lazy binding or not. So the library the
 * host opens cannot be the loader itself; it is this shim, which needs only the C runtime, exports
 * the loader's FMI 2.0 functions and, at the first fmi2Instantiate:
 *
 *   1. finds the Python C API: already in the process (Py_IsInitialized in the global scope: a
 *      Python executable, statically linked as Debian's /usr/bin/python3 or with its libpython),
 *      else it loads the libpython the FMU was built against, RTLD_GLOBAL so that the loader's
 *      references resolve against it. libpython is not a DT_NEEDED of anything: in a Python
 *      process whose interpreter is linked statically, a needed libpython would be a second
 *      interpreter in the same process.
 *   2. starts the interpreter if nobody has (a C host), with Py_InitializeFromConfig, which
 *      returns an error (the standard library not found, a bad PYTHONHOME) where Py_Initialize,
 *      the loader's call, would abort the host. The program name is the Python executable that
 *      built the FMU (its virtual environment, found by its pyvenv.cfg, gives the packages of the
 *      build); PYTHONHOME and PYTHONPATH still apply. Two FMUs started at once take turns (an
 *      flock on libpython's file). The interpreter is left running: it cannot be restarted in a
 *      process (numpy does not support a second initialisation), so no FMU's unload may finalise
 *      it, as in a Python host, where it outlives every FMU too.
 *   3. loads the loader (RTLD_LOCAL) from this library's folder and takes its functions.
 *
 * Every failure makes fmi2Instantiate return NULL after logging what is missing (through the
 * host's logger, whatever loggingOn says); nothing aborts the host. After that the calls go
 * straight to the loader's functions, and the component is the loader's own.
 */
#define _GNU_SOURCE /* dladdr, RTLD_DEFAULT, RTLD_NODELETE, O_CLOEXEC, flock */
#include <Python.h>

#include <dlfcn.h>
#include <fcntl.h>
#include <limits.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <unistd.h>

#include "fmi2Functions.h"

/* set by the build (fmu_support/loader/shim.py): what the FMU was built with */
#ifndef SHIM_LIBPYTHON
#error "define SHIM_LIBPYTHON: the path of the libpython the loader was built against"
#endif
#ifndef SHIM_LIBPYTHON_SONAME
#error "define SHIM_LIBPYTHON_SONAME: its soname, searched where the path does not exist"
#endif
#ifndef SHIM_PYTHON_EXECUTABLE
#error "define SHIM_PYTHON_EXECUTABLE: the Python executable of the build (the interpreter's program name)"
#endif
#define LOADER_FILE "libpythonfmu-export.so"
#define MESSAGE_SIZE 2048

/* the loader's functions that take a component: name, parameters, arguments */
#define COMPONENT_FUNCTIONS(X)                                                                              \
    X(fmi2SetDebugLogging, (fmi2Component c, fmi2Boolean on, size_t n, const fmi2String categories[]),      \
      (c, on, n, categories))                                                                               \
    X(fmi2SetupExperiment,                                                                                  \
      (fmi2Component c, fmi2Boolean tolerance_defined, fmi2Real tolerance, fmi2Real start,                  \
       fmi2Boolean stop_defined, fmi2Real stop),                                                            \
      (c, tolerance_defined, tolerance, start, stop_defined, stop))                                         \
    X(fmi2EnterInitializationMode, (fmi2Component c), (c))                                                  \
    X(fmi2ExitInitializationMode, (fmi2Component c), (c))                                                   \
    X(fmi2Terminate, (fmi2Component c), (c))                                                                \
    X(fmi2Reset, (fmi2Component c), (c))                                                                    \
    X(fmi2GetReal, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]), (c, vr, n, v)) \
    X(fmi2GetInteger, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]),          \
      (c, vr, n, v))                                                                                        \
    X(fmi2GetBoolean, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]),          \
      (c, vr, n, v))                                                                                        \
    X(fmi2GetString, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]),            \
      (c, vr, n, v))                                                                                        \
    X(fmi2SetReal, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]),          \
      (c, vr, n, v))                                                                                        \
    X(fmi2SetInteger, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]),    \
      (c, vr, n, v))                                                                                        \
    X(fmi2SetBoolean, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]),    \
      (c, vr, n, v))                                                                                        \
    X(fmi2SetString, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]),      \
      (c, vr, n, v))                                                                                        \
    X(fmi2GetFMUstate, (fmi2Component c, fmi2FMUstate * state), (c, state))                                 \
    X(fmi2SetFMUstate, (fmi2Component c, fmi2FMUstate state), (c, state))                                   \
    X(fmi2FreeFMUstate, (fmi2Component c, fmi2FMUstate * state), (c, state))                                \
    X(fmi2SerializedFMUstateSize, (fmi2Component c, fmi2FMUstate state, size_t * size), (c, state, size))   \
    X(fmi2SerializeFMUstate, (fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size),          \
      (c, state, bytes, size))                                                                              \
    X(fmi2DeSerializeFMUstate, (fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate * state), \
      (c, bytes, size, state))                                                                              \
    X(fmi2GetDirectionalDerivative,                                                                         \
      (fmi2Component c, const fmi2ValueReference unknown[], size_t n_unknown,                               \
       const fmi2ValueReference known[], size_t n_known, const fmi2Real dv_known[], fmi2Real dv_unknown[]), \
      (c, unknown, n_unknown, known, n_known, dv_known, dv_unknown))                                        \
    X(fmi2SetRealInputDerivatives,                                                                          \
      (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer order[],                 \
       const fmi2Real v[]),                                                                                 \
      (c, vr, n, order, v))                                                                                 \
    X(fmi2GetRealOutputDerivatives,                                                                         \
      (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer order[], fmi2Real v[]),  \
      (c, vr, n, order, v))                                                                                 \
    X(fmi2DoStep, (fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior), (c, t, h, no_prior))     \
    X(fmi2CancelStep, (fmi2Component c), (c))                                                               \
    X(fmi2GetStatus, (fmi2Component c, const fmi2StatusKind kind, fmi2Status * v), (c, kind, v))            \
    X(fmi2GetRealStatus, (fmi2Component c, const fmi2StatusKind kind, fmi2Real * v), (c, kind, v))          \
    X(fmi2GetIntegerStatus, (fmi2Component c, const fmi2StatusKind kind, fmi2Integer * v), (c, kind, v))    \
    X(fmi2GetBooleanStatus, (fmi2Component c, const fmi2StatusKind kind, fmi2Boolean * v), (c, kind, v))    \
    X(fmi2GetStringStatus, (fmi2Component c, const fmi2StatusKind kind, fmi2String * v), (c, kind, v))

#define POINTER_FIELD(name, parameters, arguments) name##TYPE *name;

static struct {
    fmi2InstantiateTYPE *fmi2Instantiate;
    fmi2FreeInstanceTYPE *fmi2FreeInstance;
    COMPONENT_FUNCTIONS(POINTER_FIELD)
} loader;

static void *loader_handle;
static char folder[PATH_MAX];   /* this library's folder, found when it is loaded */
static char error[MESSAGE_SIZE]; /* why the loader is not ready ("" once it is) */
static pthread_once_t ready_once = PTHREAD_ONCE_INIT;

/* the CPython functions the shim calls itself, looked up at run time (no undefined symbol here) */
typedef int is_initialized_fn(void);
typedef const char *get_version_fn(void);
typedef void config_init_fn(PyConfig *);
typedef PyStatus config_set_string_fn(PyConfig *, wchar_t **, const char *);
typedef PyStatus initialize_fn(const PyConfig *);
typedef void config_clear_fn(PyConfig *);
typedef int status_exception_fn(PyStatus);
typedef PyThreadState *save_thread_fn(void);

__attribute__((format(printf, 1, 2))) static void set_error(const char *format, ...)
{
    va_list arguments;
    va_start(arguments, format);
    vsnprintf(error, sizeof error, format, arguments);
    va_end(arguments);
}

/* dlsym of a function into *target (POSIX: a function's address comes back as a void *) */
static int find(void *handle, const char *name, void *target)
{
    void *address = dlsym(handle, name);
    if (address == NULL)
        return 0;
    memcpy(target, &address, sizeof address);
    return 1;
}

static void *open_libpython(void)
{
    char first[MESSAGE_SIZE / 2];
    /* RTLD_NODELETE: the interpreter's code must stay mapped as long as the process runs */
    void *handle = dlopen(SHIM_LIBPYTHON, RTLD_NOW | RTLD_GLOBAL | RTLD_NODELETE);
    if (handle != NULL)
        return handle;
    snprintf(first, sizeof first, "%s", dlerror());
    handle = dlopen(SHIM_LIBPYTHON_SONAME, RTLD_NOW | RTLD_GLOBAL | RTLD_NODELETE);
    if (handle == NULL)
        set_error("the Python C API is not in this process and the libpython this FMU was built against "
                  "cannot be loaded (%s; by its soname: %s): install that Python's shared library "
                  "(" SHIM_LIBPYTHON_SONAME ") or run the FMU in a Python " PY_VERSION " process",
                  first, dlerror());
    return handle;
}

/* the interpreter's version is the one whose PyConfig layout this file was compiled with */
static int same_version(void *python)
{
    get_version_fn *get_version;
    const char *version;
    char wanted[16];
    snprintf(wanted, sizeof wanted, "%d.%d.", PY_MAJOR_VERSION, PY_MINOR_VERSION);
    if (!find(python, "Py_GetVersion", &get_version)) {
        set_error("the Python in this process has no Py_GetVersion (%s)", dlerror());
        return 0;
    }
    version = get_version();
    if (strncmp(version, wanted, strlen(wanted)) != 0) {
        set_error("the libpython in this process is Python %.20s, not started: this FMU's loader was built "
                  "for Python " PY_VERSION, version);
        return 0;
    }
    return 1;
}

static int start_python(void *python)
{
    config_init_fn *config_init;
    config_set_string_fn *config_set_string;
    initialize_fn *initialize;
    config_clear_fn *config_clear;
    status_exception_fn *status_exception;
    save_thread_fn *save_thread;
    PyConfig config;
    PyStatus status;
    int named;
    if (!same_version(python))
        return 0;
    if (!find(python, "PyConfig_InitPythonConfig", &config_init) ||
        !find(python, "PyConfig_SetBytesString", &config_set_string) ||
        !find(python, "Py_InitializeFromConfig", &initialize) || !find(python, "PyConfig_Clear", &config_clear) ||
        !find(python, "PyStatus_Exception", &status_exception) || !find(python, "PyEval_SaveThread", &save_thread)) {
        set_error("the libpython in this process lacks a function of Python's initialisation API (%s)",
                  dlerror());
        return 0;
    }
    config_init(&config);
    config.install_signal_handlers = 0; /* SIGINT and SIGPIPE stay the host's */
    config.configure_c_stdio = 0;       /* and so do the C streams' modes and buffers */
    config.buffered_stdio = 0;          /* nothing the FMUs print waits for a finalisation that never comes */
    named = access(SHIM_PYTHON_EXECUTABLE, X_OK) == 0; /* else Python's own search (PATH, its prefix) */
    if (named)
        status = config_set_string(&config, &config.program_name, SHIM_PYTHON_EXECUTABLE);
    if (!named || !status_exception(status))
        status = initialize(&config);
    config_clear(&config);
    if (status_exception(status)) {
        const char *home = getenv("PYTHONHOME");
        snprintf(error, sizeof error,
                 "Python " PY_VERSION " could not start: %s%s%s (PYTHONHOME=%s, PYTHONPATH=%s, program name "
                 SHIM_PYTHON_EXECUTABLE "): point PYTHONHOME at a Python " PY_VERSION " installation (the "
                 "folder with lib/python%d.%d) or unset it",
                 status.func != NULL ? status.func : "", status.func != NULL ? ": " : "",
                 status.err_msg != NULL ? status.err_msg : "exit requested", home != NULL ? home : "(unset)",
                 getenv("PYTHONPATH") != NULL ? getenv("PYTHONPATH") : "(unset)", PY_MAJOR_VERSION,
                 PY_MINOR_VERSION);
        return 0;
    }
    save_thread(); /* the loader takes the GIL with PyGILState_Ensure on whatever thread calls it */
    return 1;
}

/* A lock on the file of the libpython that defines `function`, or -1. Every FMU carries its own
 * copy of this shim (its own statics), so two FMUs instantiated at once on two threads of a host
 * would both see no interpreter and both start one; an flock is taken per open file description,
 * so it excludes them within a process too (and makes processes start their Python in turn). */
static int lock_python_start(void *function)
{
    Dl_info info;
    int fd;
    if (dladdr(function, &info) == 0 || info.dli_fname == NULL)
        return -1;
    fd = open(info.dli_fname, O_RDONLY | O_CLOEXEC);
    if (fd >= 0 && flock(fd, LOCK_EX) != 0) {
        close(fd);
        fd = -1;
    }
    return fd;
}

/* steps 1 and 2: the Python C API in the global scope, its interpreter running */
static int ensure_python(void)
{
    is_initialized_fn *is_initialized;
    void *python = RTLD_DEFAULT, *address;
    int lock, running;
    address = dlsym(RTLD_DEFAULT, "Py_IsInitialized");
    if (address == NULL) {
        python = open_libpython();
        if (python == NULL)
            return 0;
        address = dlsym(python, "Py_IsInitialized");
        if (address == NULL) {
            set_error("%s has no Py_IsInitialized (%s)", SHIM_LIBPYTHON, dlerror());
            return 0;
        }
    }
    memcpy(&is_initialized, &address, sizeof address);
    if (is_initialized())
        return 1;
    lock = lock_python_start(address);
    running = is_initialized() || start_python(python);
    if (lock >= 0)
        close(lock); /* releases the flock */
    return running;
}

#define RESOLVE(name, parameters, arguments) &&find(loader_handle, #name, &loader.name)

static void get_ready(void)
{
    char path[PATH_MAX + sizeof LOADER_FILE + 1];
    set_error("the loader did not get ready"); /* replaced by the reason, or cleared at the end */
    if (folder[0] == '\0') {
        set_error("the folder of this FMU's binary is unknown (dladdr or realpath failed when it was loaded)");
        return;
    }
    if (!ensure_python())
        return;
    snprintf(path, sizeof path, "%s/%s", folder, LOADER_FILE);
    loader_handle = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (loader_handle == NULL) {
        set_error("cannot load pythonfmu's loader %s: %s", path, dlerror());
        return;
    }
    if (!(find(loader_handle, "fmi2Instantiate", &loader.fmi2Instantiate) &&
          find(loader_handle, "fmi2FreeInstance", &loader.fmi2FreeInstance) COMPONENT_FUNCTIONS(RESOLVE))) {
        set_error("%s lacks an FMI 2.0 function (%s)", path, dlerror());
        memset(&loader, 0, sizeof loader);
        return;
    }
    error[0] = '\0';
}

__attribute__((constructor)) static void find_folder(void)
{
    Dl_info info;
    char *slash;
    /* the loader is looked for beside this library; its path is resolved now, in the working
     * directory that a relative dlopen path was relative to */
    if (dladdr(&loader, &info) == 0 || info.dli_fname == NULL || realpath(info.dli_fname, folder) == NULL) {
        folder[0] = '\0';
        return;
    }
    slash = strrchr(folder, '/');
    if (slash != NULL)
        *slash = '\0';
}

/* the host unloads the FMU: the loader goes too (its own destructor runs as it did when it was the
 * FMU's binary); libpython stays (RTLD_NODELETE) */
__attribute__((destructor)) static void unload_loader(void)
{
    if (loader_handle != NULL)
        dlclose(loader_handle);
    loader_handle = NULL;
}

static void log_fatal(const fmi2CallbackFunctions *functions, fmi2String name, const char *message)
{
    if (functions->logger != NULL)
        functions->logger(functions->componentEnvironment, name, fmi2Fatal, "logStatusFatal",
                          "pythonfmu FMU: %s", message);
}

const char *fmi2GetTypesPlatform(void)
{
    return fmi2TypesPlatform;
}

const char *fmi2GetVersion(void)
{
    return fmi2Version;
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible, fmi2Boolean logging_on)
{
    if (functions == NULL)
        return NULL; /* nowhere to say why */
    if (name == NULL || guid == NULL || resources == NULL) {
        log_fatal(functions, name != NULL ? name : "?",
                  "fmi2Instantiate: instanceName, fmuGUID and fmuResourceLocation must not be NULL");
        return NULL;
    }
    pthread_once(&ready_once, get_ready);
    if (error[0] != '\0') {
        log_fatal(functions, name, error);
        return NULL;
    }
    return loader.fmi2Instantiate(name, type, guid, resources, functions, visible, logging_on);
}

void fmi2FreeInstance(fmi2Component c)
{
    if (c != NULL && loader.fmi2FreeInstance != NULL)
        loader.fmi2FreeInstance(c);
}

/* a component exists only once the loader is ready; NULL is refused, not passed on */
#define FORWARD(name, parameters, arguments)                                   \
    fmi2Status name parameters                                                 \
    {                                                                          \
        return c != NULL && loader.name != NULL ? loader.name arguments : fmi2Error; \
    }

COMPONENT_FUNCTIONS(FORWARD)
