/*
 * The fmi2CallbackLogger this master hands to every FMU. FMI 2.0 (section 2.1.5) declares it
 * variadic, with `message` a printf format for the arguments after it; stable Rust cannot
 * define a variadic function, so this shim formats the message and forwards the text to the
 * Rust logger registered by ghv_logger_forward_to.
 */
#include <stdarg.h>
#include <stdatomic.h>
#include <stdio.h>
#include <string.h>

typedef void (*ghv_forward)(void *env, const char *instance, int status, const char *category,
                            const char *message);

/* Atomic so that instances created on different threads may register it concurrently. */
static _Atomic(ghv_forward) forward;

void ghv_logger_forward_to(ghv_forward f) { atomic_store(&forward, f); }

/* Longest formatted message kept, terminator included; a longer one is cut and marked. */
#define GHV_LOG_CAPACITY 4096
static const char TRUNCATED[] = " [... truncated]";

void ghv_fmi2_logger(void *env, const char *instance, int status, const char *category,
                     const char *message, ...) {
    ghv_forward f = atomic_load(&forward);
    if (!f) return;
    if (!message) {
        f(env, instance, status, category, NULL);
        return;
    }
    char text[GHV_LOG_CAPACITY];
    va_list args;
    va_start(args, message);
    int n = vsnprintf(text, sizeof text, message, args);
    va_end(args);
    if (n < 0) {
        /* The format itself is broken: the raw text says more than nothing. */
        f(env, instance, status, category, message);
        return;
    }
    if ((size_t)n >= sizeof text)
        memcpy(text + sizeof text - sizeof TRUNCATED, TRUNCATED, sizeof TRUNCATED);
    f(env, instance, status, category, text);
}
