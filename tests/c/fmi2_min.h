/*
 * The few FMI 2.0 types and the "not supported" part of the API shared by the C test FMUs,
 * written from the standard's function signatures (not its headers), so that the master is
 * proven on FMUs this project's Rust did not produce.
 */
#ifndef FMI2_MIN_H
#define FMI2_MIN_H

#include <stddef.h>

typedef void *Component;
typedef void *Environment;
typedef unsigned int VR;
typedef int Status;
typedef int Bool;
typedef const char *Str;

enum { OK = 0, WARNING = 1, DISCARD = 2, ERROR = 3, FATAL = 4, PENDING = 5 };

typedef void (*Logger)(Environment, Str, Status, Str, Str, ...);
typedef struct {
    Logger logger;
    void *(*allocate)(size_t, size_t);
    void (*release)(void *);
    void (*step_finished)(Environment, Status);
    Environment env;
} Callbacks;

#define EXPORT __attribute__((visibility("default")))

/* Everything a slave without FMU state, derivatives or asynchronous steps refuses; expanded
 * once in each test FMU's source. */
#define NOT_SUPPORTED(decl) EXPORT Status decl { return ERROR; }
#define FMI2_NOT_SUPPORTED_REST                                                                 \
    NOT_SUPPORTED(fmi2GetFMUstate(Component c, void **s))                                       \
    NOT_SUPPORTED(fmi2SetFMUstate(Component c, void *s))                                        \
    NOT_SUPPORTED(fmi2FreeFMUstate(Component c, void **s))                                      \
    FMI2_NOT_SUPPORTED_BEYOND_STATE

/* What FMI2_NOT_SUPPORTED_REST refuses but fmi2Get/Set/FreeFMUstate, for a slave that has them. */
#define FMI2_NOT_SUPPORTED_BEYOND_STATE                                                         \
    NOT_SUPPORTED(fmi2SerializedFMUstateSize(Component c, void *s, size_t *n))                  \
    NOT_SUPPORTED(fmi2SerializeFMUstate(Component c, void *s, char *b, size_t n))               \
    NOT_SUPPORTED(fmi2DeSerializeFMUstate(Component c, const char *b, size_t n, void **s))      \
    NOT_SUPPORTED(fmi2GetDirectionalDerivative(Component c, const VR *u, size_t nu,             \
                                               const VR *z, size_t nz, const double *du,        \
                                               double *dz))                                     \
    NOT_SUPPORTED(fmi2SetRealInputDerivatives(Component c, const VR *vr, size_t n,              \
                                              const int *o, const double *v))                   \
    NOT_SUPPORTED(fmi2GetRealOutputDerivatives(Component c, const VR *vr, size_t n,             \
                                               const int *o, double *v))                        \
    NOT_SUPPORTED(fmi2GetIntegerStatus(Component c, int kind, int *v))                          \
    NOT_SUPPORTED(fmi2GetStringStatus(Component c, int kind, Str *v))

/* Integer, Boolean and String reads and writes, for a Real-only slave. */
#define FMI2_REAL_ONLY                                                                          \
    NOT_SUPPORTED(fmi2GetString(Component c, const VR *vr, size_t n, Str *v))                   \
    NOT_SUPPORTED(fmi2SetString(Component c, const VR *vr, size_t n, const Str *v))             \
    NOT_SUPPORTED(fmi2GetInteger(Component c, const VR *vr, size_t n, int *v))                  \
    NOT_SUPPORTED(fmi2GetBoolean(Component c, const VR *vr, size_t n, Bool *v))                 \
    NOT_SUPPORTED(fmi2SetInteger(Component c, const VR *vr, size_t n, const int *v))            \
    NOT_SUPPORTED(fmi2SetBoolean(Component c, const VR *vr, size_t n, const Bool *v))

/* The two status questions a master asks after fmi2Discard, for a slave that cannot answer
 * them (one that can defines them itself). */
#define FMI2_NO_STEP_STATUS                                                                     \
    NOT_SUPPORTED(fmi2GetRealStatus(Component c, int kind, double *v))                          \
    NOT_SUPPORTED(fmi2GetBooleanStatus(Component c, int kind, Bool *v))

/* The questions about an asynchronous step, for a slave whose steps never run on. */
#define FMI2_SYNCHRONOUS                                                                        \
    NOT_SUPPORTED(fmi2CancelStep(Component c))                                                  \
    NOT_SUPPORTED(fmi2GetStatus(Component c, int kind, Status *v))
/* fmi2StatusKind */
enum { DO_STEP_STATUS = 0, LAST_SUCCESSFUL_TIME = 2, TERMINATED = 3 };

#endif
