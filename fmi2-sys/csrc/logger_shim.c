/* The FMI 2.0 logger is a C variadic function, which stable Rust can call but not define.
 * This shim formats the message with vsnprintf and hands the finished text to a Rust
 * function through the component environment. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

typedef void (*suspension_log_sink)(void *context, const char *instance_name, int status,
                                    const char *category, const char *message);

typedef struct {
    suspension_log_sink sink;
    void *context;
} suspension_log_environment;

void suspension_fmi2_logger(void *component_environment, const char *instance_name, int status,
                            const char *category, const char *message, ...) {
    suspension_log_environment *env = (suspension_log_environment *)component_environment;
    if (env == NULL || env->sink == NULL) {
        return;
    }
    if (message == NULL) {
        env->sink(env->context, instance_name, status, category, "");
        return;
    }
    char small[1024];
    va_list args;
    va_start(args, message);
    va_list again;
    va_copy(again, args);
    int needed = vsnprintf(small, sizeof small, message, args);
    va_end(args);
    if (needed < 0) {
        env->sink(env->context, instance_name, status, category, message);
    } else if ((size_t)needed < sizeof small) {
        env->sink(env->context, instance_name, status, category, small);
    } else {
        char *large = malloc((size_t)needed + 1);
        if (large != NULL) {
            vsnprintf(large, (size_t)needed + 1, message, again);
            env->sink(env->context, instance_name, status, category, large);
            free(large);
        } else {
            env->sink(env->context, instance_name, status, category, small);
        }
    }
    va_end(again);
}
