/*
 * The fmi2CallbackLogger (and the memory callbacks) handed to FMUs by the importer (controller/src/fmu/instance.rs).
 *
 * The FMI 2.0 logger is variadic (printf-style message plus arguments), and stable Rust
 * cannot define a C-variadic function, so this trampoline formats the message with
 * vsnprintf and forwards the finished string to a Rust sink. The componentEnvironment
 * the importer passes to fmi2Instantiate points to a struct whose first member is that
 * sink; a NULL environment (a misbehaving FMU) falls back to stderr.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

typedef void (*agv_log_sink)(void *env, const char *instance, int status, const char *category,
                             const char *message);

/* Prefix of the Rust-side environment struct (#[repr(C)] LogEnv). */
typedef struct {
    agv_log_sink sink;
} agv_log_env;

void agv_fmi2_logger(void *env, const char *instance, int status, const char *category,
                     const char *message, ...) {
    char stack_buf[1024];
    char *heap_buf = NULL;
    const char *text = stack_buf;
    va_list ap;
    int n;

    if (message == NULL) {
        text = "";
    } else {
        va_start(ap, message);
        n = vsnprintf(stack_buf, sizeof stack_buf, message, ap);
        va_end(ap);
        if (n < 0) {
            text = message; /* unformattable: pass the raw format string */
        } else if ((size_t)n >= sizeof stack_buf) {
            heap_buf = (char *)malloc((size_t)n + 1);
            if (heap_buf != NULL) {
                va_start(ap, message);
                vsnprintf(heap_buf, (size_t)n + 1, message, ap);
                va_end(ap);
                text = heap_buf;
            } /* else: keep the truncated stack copy */
        }
    }

    if (env != NULL && ((agv_log_env *)env)->sink != NULL) {
        ((agv_log_env *)env)->sink(env, instance, status, category, text);
    } else {
        fprintf(stderr, "[FMU %s] status %d, %s: %s\n", instance ? instance : "?", status,
                category ? category : "", text);
    }
    free(heap_buf);
}

/* Memory callbacks of fmi2CallbackFunctions: plain calloc/free. */
void *agv_fmi2_allocate(size_t nobj, size_t size) { return calloc(nobj, size); }
void agv_fmi2_free(void *obj) { free(obj); }
