/*
 * The FMI 2.0 logger callback is C-variadic and printf-style:
 *   void logger(fmi2ComponentEnvironment env, fmi2String instanceName, fmi2Status status,
 *               fmi2String category, fmi2String message, ...);
 * Stable Rust cannot define such a function, so this shim formats the message with vsnprintf
 * and hands the finished text, with `env` untouched, to the dispatcher the Rust side
 * installed once (fmi_import_set_log_dispatch). The shim never reads through `env`: an FMU may
 * pass back a pointer that is not the one it was given, and only the Rust side can tell
 * (it keeps the environments it handed out in a registry).
 */
#include <stdarg.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>

typedef void (*fmi_import_log_dispatch_fn)(void *env, const char *instance_name, int status,
                                        const char *category, const char *message);

/* Set once, before the first FMU is instantiated; read on every message. */
static _Atomic(fmi_import_log_dispatch_fn) fmi_import_dispatch = NULL;

void fmi_import_set_log_dispatch(fmi_import_log_dispatch_fn dispatch) {
    atomic_store(&fmi_import_dispatch, dispatch);
}

/* Messages up to this length are formatted on the stack; longer ones use one heap buffer. */
#define FMI_IMPORT_LOG_STACK_BUFFER 1024

void fmi_import_fmi2_logger(void *env, const char *instance_name, int status, const char *category,
                         const char *message, ...) {
    fmi_import_log_dispatch_fn dispatch = atomic_load(&fmi_import_dispatch);
    char stack_buffer[FMI_IMPORT_LOG_STACK_BUFFER];
    char *text = stack_buffer;
    va_list args;
    int needed;

    if (dispatch == NULL) {
        return;
    }
    if (message == NULL) {
        dispatch(env, instance_name, status, category, "");
        return;
    }

    va_start(args, message);
    needed = vsnprintf(stack_buffer, sizeof stack_buffer, message, args);
    va_end(args);

    if (needed < 0) {
        /* An encoding error in the format: pass the raw format string rather than nothing. */
        dispatch(env, instance_name, status, category, message);
        return;
    }
    if ((size_t)needed >= sizeof stack_buffer) {
        char *heap_buffer = (char *)malloc((size_t)needed + 1);
        if (heap_buffer != NULL) {
            va_start(args, message);
            vsnprintf(heap_buffer, (size_t)needed + 1, message, args);
            va_end(args);
            text = heap_buffer;
        }
        /* On allocation failure the truncated stack text is still delivered. */
    }

    dispatch(env, instance_name, status, category, text);

    if (text != stack_buffer) {
        free(text);
    }
}

/* A logger that drops every message, for callers that must pass one and want no log. */
void fmi_import_fmi2_silent_logger(void *env, const char *instance_name, int status,
                                const char *category, const char *message, ...) {
    (void)env;
    (void)instance_name;
    (void)status;
    (void)category;
    (void)message;
}

/* The memory callbacks of fmi2CallbackFunctions, exported from here so the Rust side can take
 * their addresses without declaring libc itself. */
void *fmi_import_fmi2_allocate_memory(size_t count, size_t size) {
    return calloc(count, size);
}

void fmi_import_fmi2_free_memory(void *pointer) {
    free(pointer);
}
