/*
 * An FMI 2.0 Co-Simulation slave that logs printf-style messages with arguments (FMI 2.0
 * section 2.1.5: the logger's `message` is a format for the arguments after it) and reads its
 * resources folder at every step, so that a test can see the master format the messages (and
 * read the section's variable reference #r0# as the name `gain`, and ## as #) and keep the
 * unpacked FMU alive while an instance uses it.
 *
 * Variables (value references): gain output (0), the number in resources/gain.txt as read at
 * the last step (fmi2Error if the file cannot be read then); pad parameter (1): when positive,
 * fmi2ExitInitializationMode logs a warning with a field of that many characters, ended by a
 * terminal's erase-line sequence, which the master must show, not send.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2_min.h"

enum { GAIN, PAD, N_VARS };

typedef struct {
    double v[N_VARS];
    const Callbacks *cb;
    char name[64];
    char gain_file[4096];
} Chatty;

#define GUID "chatty-1"

EXPORT Str fmi2GetTypesPlatform(void) { return "default"; }
EXPORT Str fmi2GetVersion(void) { return "2.0"; }
EXPORT Status fmi2SetDebugLogging(Component c, Bool on, size_t n, const Str *cat) { return OK; }

EXPORT Component fmi2Instantiate(Str name, int type, Str guid, Str resources,
                                 const Callbacks *cb, Bool visible, Bool logging) {
    static const char scheme[] = "file://";
    if (!cb || !cb->logger || !cb->allocate) return NULL;
    if (type != 1 || !guid || strcmp(guid, GUID) != 0 || !resources ||
        strncmp(resources, scheme, strlen(scheme)) != 0) {
        cb->logger(cb->env, name, ERROR, "logStatusError", "wrong fmuType, GUID or resources");
        return NULL;
    }
    Chatty *m = cb->allocate(1, sizeof(Chatty));
    if (!m) return NULL;
    m->cb = cb;
    strncpy(m->name, name ? name : "", sizeof m->name - 1);
    /* The test paths need no percent-decoding. */
    snprintf(m->gain_file, sizeof m->gain_file, "%s/gain.txt", resources + strlen(scheme));
    return m;
}

EXPORT void fmi2FreeInstance(Component c) {
    if (c) ((Chatty *)c)->cb->release(c);
}

EXPORT Status fmi2SetupExperiment(Component c, Bool td, double tol, double t0, Bool sd,
                                  double t1) { return OK; }
EXPORT Status fmi2EnterInitializationMode(Component c) { return OK; }
EXPORT Status fmi2ExitInitializationMode(Component c) {
    Chatty *m = c;
    if (m->v[PAD] > 0.0)
        m->cb->logger(m->cb->env, m->name, WARNING, "logAll", "pad [%0*d]\033[2K", (int)m->v[PAD], 7);
    return OK;
}
EXPORT Status fmi2Terminate(Component c) { return OK; }
EXPORT Status fmi2Reset(Component c) { return ERROR; }

EXPORT Status fmi2GetReal(Component c, const VR *vr, size_t n, double *v) {
    Chatty *m = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= N_VARS) return ERROR;
        v[i] = m->v[vr[i]];
    }
    return OK;
}
EXPORT Status fmi2SetReal(Component c, const VR *vr, size_t n, const double *v) {
    Chatty *m = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != PAD) return ERROR;
        m->v[PAD] = v[i];
    }
    return OK;
}

FMI2_NOT_SUPPORTED_REST
FMI2_SYNCHRONOUS
FMI2_REAL_ONLY
FMI2_NO_STEP_STATUS

EXPORT Status fmi2DoStep(Component c, double t, double h, Bool no_prior) {
    Chatty *m = c;
    FILE *f = fopen(m->gain_file, "r");
    if (!f) {
        m->cb->logger(m->cb->env, m->name, ERROR, "logStatusError", "cannot open %s",
                      m->gain_file);
        return ERROR;
    }
    int read = fscanf(f, "%lf", &m->v[GAIN]);
    fclose(f);
    if (read != 1) return ERROR;
    m->cb->logger(m->cb->env, m->name, OK, "logAll", "step %d from t = %g s: #r0# %.3f (%s) 100%% ##1",
                  (int)(t / h + 0.5) + 1, t, m->v[GAIN], "resources/gain.txt");
    return OK;
}
