/*
 * A first-order lag y' = (u - y) / tau as an FMI 2.0 Co-Simulation slave, written against the
 * minimal type definitions of fmi2_min.h (not the standard's headers), so that the ghv master
 * is proven on an FMU that this project's Rust did not produce.
 *
 * Variables (value references): u input (0), y output (1), tau parameter (2), y0 parameter (3),
 * fail_at parameter (4): fmi2DoStep returns fmi2Error once the step starts at t >= fail_at
 * (never while fail_at < 0); end_at parameter (5): the slave ends the simulation at
 * t = end_at (never while end_at < 0): the step that reaches it stops there and returns
 * fmi2Discard, with fmi2Terminated true and fmi2LastSuccessfulTime = end_at.
 *
 * fmi2SetupExperiment logs the relative tolerance when the master defines one (category
 * logAll, status OK), so that a test can see it passed on.
 *
 * Each step is the exact solution for an input held over the step, so the master's
 * zero-order-hold result has a closed form.
 *
 * Build variants: -DLAG_OMIT_DO_STEP leaves fmi2DoStep out (a broken binary);
 * -DLAG_WRONG_END_TIME answers fmi2LastSuccessfulTime a second after the time reached.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2_min.h"

typedef struct {
    double u, y, tau, y0, fail_at, end_at;
    double start, time;
    Bool ended;
    const Callbacks *cb;
    char name[64];
} Lag;

#define GUID "{8c4e810f-3df3-4a00-8276-176fa3c9f000}"

static void say(Lag *m, Status s, Str category, Str text) {
    m->cb->logger(m->cb->env, m->name, s, category, text);
}

static double *slot(Lag *m, VR vr) {
    switch (vr) {
    case 0: return &m->u;
    case 1: return &m->y;
    case 2: return &m->tau;
    case 3: return &m->y0;
    case 4: return &m->fail_at;
    case 5: return &m->end_at;
    default: return NULL;
    }
}

EXPORT Str fmi2GetTypesPlatform(void) { return "default"; }
EXPORT Str fmi2GetVersion(void) { return "2.0"; }
EXPORT Status fmi2SetDebugLogging(Component c, Bool on, size_t n, const Str *cat) {
    (void)c; (void)on; (void)n; (void)cat;
    return OK;
}

EXPORT Component fmi2Instantiate(Str name, int type, Str guid, Str resources,
                                 const Callbacks *cb, Bool visible, Bool logging) {
    (void)resources; (void)visible; (void)logging;
    if (!cb || !cb->logger || !cb->allocate) return NULL;
    if (type != 1 || !guid || strcmp(guid, GUID) != 0) {
        cb->logger(cb->env, name, ERROR, "logStatusError", "wrong fmuType or GUID");
        return NULL;
    }
    Lag *m = cb->allocate(1, sizeof(Lag));
    if (!m) return NULL;
    m->cb = cb;
    m->tau = 1.0;
    m->fail_at = -1.0;
    m->end_at = -1.0;
    strncpy(m->name, name ? name : "", sizeof m->name - 1);
    return m;
}

EXPORT void fmi2FreeInstance(Component c) {
    Lag *m = c;
    if (m) m->cb->release(m);
}

EXPORT Status fmi2SetupExperiment(Component c, Bool tol_defined, double tol, double start,
                                  Bool stop_defined, double stop) {
    Lag *m = c;
    (void)stop_defined; (void)stop;
    if (tol_defined) {
        char text[64];
        snprintf(text, sizeof text, "relative tolerance %g", tol);
        say(m, OK, "logAll", text);
    }
    m->start = start;
    return OK;
}
EXPORT Status fmi2EnterInitializationMode(Component c) { (void)c; return OK; }
EXPORT Status fmi2ExitInitializationMode(Component c) {
    Lag *m = c;
    if (!(m->tau > 0.0)) {
        say(m, ERROR, "logStatusError", "tau must be positive");
        return ERROR;
    }
    m->y = m->y0;
    m->time = m->start;
    m->ended = 0;
    return OK;
}
EXPORT Status fmi2Terminate(Component c) { (void)c; return OK; }
EXPORT Status fmi2Reset(Component c) { (void)c; return ERROR; }

EXPORT Status fmi2GetReal(Component c, const VR *vr, size_t n, double *v) {
    for (size_t i = 0; i < n; i++) {
        double *p = slot(c, vr[i]);
        if (!p) return ERROR;
        v[i] = *p;
    }
    return OK;
}
EXPORT Status fmi2SetReal(Component c, const VR *vr, size_t n, const double *v) {
    for (size_t i = 0; i < n; i++) {
        double *p = slot(c, vr[i]);
        if (!p || vr[i] == 1) return ERROR;
        *p = v[i];
    }
    return OK;
}

FMI2_NOT_SUPPORTED_REST
FMI2_SYNCHRONOUS
FMI2_REAL_ONLY

#ifndef LAG_OMIT_DO_STEP
EXPORT Status fmi2DoStep(Component c, double t, double h, Bool no_prior) {
    Lag *m = c;
    (void)no_prior;
    if (m->fail_at >= 0.0 && t >= m->fail_at) {
        say(m, ERROR, "logStatusError", "fail_at reached");
        return ERROR;
    }
    if (m->ended) {
        say(m, ERROR, "logStatusError", "the simulation has ended");
        return ERROR;
    }
    int ending = m->end_at >= 0.0 && t + h >= m->end_at;
    if (ending) h = m->end_at - t;
    m->y = m->u + (m->y - m->u) * exp(-h / m->tau);
    m->time = t + h;
    m->ended = ending;
    if (ending) say(m, DISCARD, "logStatusDiscard", "end_at reached");
    return ending ? DISCARD : OK;
}
#endif

EXPORT Status fmi2GetRealStatus(Component c, int kind, double *v) {
    Lag *m = c;
    if (kind != LAST_SUCCESSFUL_TIME) return DISCARD;
    *v = m->time;
#ifdef LAG_WRONG_END_TIME
    *v += 1.0;
#endif
    return OK;
}
EXPORT Status fmi2GetBooleanStatus(Component c, int kind, Bool *v) {
    Lag *m = c;
    if (kind != TERMINATED) return DISCARD;
    *v = m->ended;
    return OK;
}
