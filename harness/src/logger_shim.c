/*
 * The FMI 2.0 logger callback is C-variadic and printf-style:
 *   void logger(fmi2ComponentEnvironment env, fmi2String instanceName, fmi2Status status,
 *               fmi2String category, fmi2String message, ...);
 * Stable Rust cannot define such a function, so this shim formats the message with vsnprintf
 * and hands the finished text to a plain (non-variadic) Rust callback. `env` is the
 * componentEnvironment the importer registered: it points to a harness_log_env whose `sink`
 * and `context` were filled in by Rust, so the shim needs no global state and several
 * instances (of one or several FMUs) can log concurrently.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

typedef void (*harness_log_sink)(void *context, const char *instance_name, int status,
                                 const char *category, const char *message);

typedef struct {
    harness_log_sink sink;
    void *context;
} harness_log_env;

/* Messages up to this length are formatted on the stack; longer ones use one heap buffer. */
#define HARNESS_LOG_STACK_BUFFER 1024

void harness_fmi2_logger(void *env, const char *instance_name, int status, const char *category,
                         const char *message, ...) {
    harness_log_env *log_env = (harness_log_env *)env;
    char stack_buffer[HARNESS_LOG_STACK_BUFFER];
    char *text = stack_buffer;
    va_list args;
    int needed;

    if (log_env == NULL || log_env->sink == NULL) {
        return;
    }
    if (message == NULL) {
        log_env->sink(log_env->context, instance_name, status, category, "");
        return;
    }

    va_start(args, message);
    needed = vsnprintf(stack_buffer, sizeof stack_buffer, message, args);
    va_end(args);

    if (needed < 0) {
        /* An encoding error in the format: pass the raw format string rather than nothing. */
        log_env->sink(log_env->context, instance_name, status, category, message);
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

    log_env->sink(log_env->context, instance_name, status, category, text);

    if (text != stack_buffer) {
        free(text);
    }
}

/* The memory callbacks of fmi2CallbackFunctions, exported from here so the Rust side can take
 * their addresses without declaring libc itself. */
void *harness_fmi2_allocate_memory(size_t count, size_t size) {
    return calloc(count, size);
}

void harness_fmi2_free_memory(void *pointer) {
    free(pointer);
}
