/*
 * FMI 2 logger shim of the slabtrack FMU importer.
 *
 * fmi2CallbackLogger is printf-style and variadic; stable Rust cannot define C-variadic
 * functions, so this function formats the message and hands the finished string to the sink
 * stored at the start of the component environment. No global state: every instance carries its
 * own environment, so several instances (and several FMUs) can log from different threads.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

typedef void (*slabtrack_log_sink)(void *env, const char *instance_name, int status,
                                   const char *category, const char *message);

/* Layout shared with the Rust side (`LogEnv`): the sink is the first member. */
struct slabtrack_log_env {
    slabtrack_log_sink sink;
};

void slabtrack_fmi2_logger(void *env, const char *instance_name, int status,
                           const char *category, const char *message, ...) {
    struct slabtrack_log_env *log_env = (struct slabtrack_log_env *)env;
    char small[1024];
    char *text = small;
    va_list args;
    int len;

    if (log_env == NULL || log_env->sink == NULL) {
        return;
    }
    if (message == NULL) {
        log_env->sink(env, instance_name, status, category, "");
        return;
    }

    va_start(args, message);
    len = vsnprintf(small, sizeof small, message, args);
    va_end(args);
    if (len < 0) {
        /* Not formattable: pass the format string itself rather than lose the message. */
        log_env->sink(env, instance_name, status, category, message);
        return;
    }
    if ((size_t)len >= sizeof small) {
        text = (char *)malloc((size_t)len + 1);
        if (text == NULL) {
            log_env->sink(env, instance_name, status, category, small);
            return;
        }
        va_start(args, message);
        vsnprintf(text, (size_t)len + 1, message, args);
        va_end(args);
    }
    log_env->sink(env, instance_name, status, category, text);
    if (text != small) {
        free(text);
    }
}
