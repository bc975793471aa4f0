/*
 * A stand-in FMI 2.0 Co-Simulation slave whose variables simply hold their values: every
 * variable is one double at index = value reference, started from HOLD_START (a brace list the
 * test passes with -D, generated from the same table as its modelDescription.xml). Value
 * references 0 and 1 are the parameters fail_at and discard_at: a step starting at
 * t >= fail_at returns fmi2Error, one at t >= discard_at returns fmi2Discard (never while < 0).
 * It lets the tests drive the master's loss-of-control paths, which a real plant reaches only
 * by diverging. Integer and Boolean variables are held as doubles too (Boolean as 0/1), and
 * HOLD_COPY, a brace list of value-reference pairs {from, to, ...}, copies v[from] to v[to]
 * after each step (an output following an input). A String variable holds the text last set,
 * copied with it; never set, it reads as its held number in a text with a comma and quotes
 * ("v = 1.5, \"held\""), which a CSV must quote.
 *
 * HOLD_FAIL_STATUS is what a step at t >= fail_at returns: ERROR (the default); FATAL, after
 * which any further call of any instance aborts the process (FMI 2.0 §2.1.3 allows none); or
 * PENDING: the step is done but said to run on, fmi2GetStatus(fmi2DoStepStatus) delivers
 * fmi2Pending twice and then fmi2OK, and any other call meanwhile aborts (§4.2.3); or STUCK:
 * the step is said to run on, fmi2GetStatus cannot say (fmi2Discard), and once fmi2CancelStep
 * has cancelled it any call but fmi2FreeInstance aborts; or BLOCK: the step does not return
 * for 30 s (an FMU stuck in a call, which no master's flag can reach), then fails; WAITING:
 * the step is said to run on, and fmi2GetStatus says it still does until it is cancelled; or
 * WARNING: the step is done but answered fmi2Warning without the message FMI 2.0 §2.1.3 asks; or
 * UNCANCELLABLE: the step is said to run on, fmi2GetStatus cannot say (fmi2Discard), and
 * fmi2CancelStep cannot cancel it (fmi2Error): any call after that aborts, fmi2FreeInstance
 * included, as the step may still be running; or REFUSE_INPUTS: every step is done (but those
 * from discard_at, discarded as always), and once the slave's time has reached fail_at a set
 * of an input is refused (fmi2Error, logged), as a slave refuses an input outside its range;
 * or FATAL_FREE_STATE: steps fail as by default, and fmi2FreeFMUstate answers fmi2Fatal; or
 * FIXED_ADDRESSES: steps fail as by default, and the instance (one at a time) and its snapshot
 * (one at a time) always take the same static memory, as an allocator reusing it would.
 * fmi2GetFMUstate and fmi2SetFMUstate copy the held numbers and the time (not the texts); like
 * every other call, fmi2FreeFMUstate aborts after fmi2Fatal and after a cancelled step.
 * With HOLD_MARK set in its environment, the step from fail_at (other than in REFUSE_INPUTS)
 * first writes a line to the file it names, for a test to know that step has begun.
 */
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fmi2_min.h"

#ifndef HOLD_START
#error "HOLD_START must list the start value of every value reference"
#endif
#ifndef HOLD_GUID
#error "HOLD_GUID must be the model description's guid"
#endif

#ifndef HOLD_COPY
#define HOLD_COPY {0, 0}
#endif

#define STUCK 6
#define BLOCK 7
#define WAITING 8
#define UNCANCELLABLE 9
#define REFUSE_INPUTS 10
#define FATAL_FREE_STATE 11
#define FIXED_ADDRESSES 12
#define FIXED ((int)(HOLD_FAIL_STATUS) == FIXED_ADDRESSES)
#ifndef HOLD_FAIL_STATUS
#define HOLD_FAIL_STATUS ERROR
#endif

/* The value references of the inputs (a brace list), which FMI 2.0 §4.2.4 lets a master set
 * only from fmi2EnterInitializationMode on: a set before is refused, as a strict slave may. */
#ifndef HOLD_INPUTS
#define HOLD_INPUTS {~0u}
#endif
static const unsigned INPUTS[] = HOLD_INPUTS;

static const double START[] = HOLD_START;
#define N (sizeof START / sizeof START[0])
static const unsigned COPY[] = HOLD_COPY;

typedef struct {
    double v[N];
    char text[N][64];
    int has_text[N];
    const Callbacks *cb;
    char name[64];
    /* Answers of fmi2GetStatus(fmi2DoStepStatus) left before a pending step is done. */
    int polls;
    int entered;
    int cancelled;
    /* fmi2CancelStep could not cancel the pending step: nothing may be called any more. */
    int runaway;
    /* The end of the last step done (s). */
    double time;
} Hold;

static int fatal_returned;

/* The memory of FIXED_ADDRESSES, and whether the instance there is live. */
static Hold fixed_instance;
static int fixed_in_use;

/* Aborts on a call the standard forbids: any after fmi2Fatal, any during a pending step,
 * any but fmi2FreeInstance after a cancelled one. */
static void alive(const Hold *m) {
    if (fatal_returned || (m && (m->polls != 0 || m->cancelled || m->runaway))) abort();
}


EXPORT Str fmi2GetTypesPlatform(void) { return "default"; }
EXPORT Str fmi2GetVersion(void) { return "2.0"; }
EXPORT Status fmi2SetDebugLogging(Component c, Bool on, size_t n, const Str *cat) { return OK; }

EXPORT Component fmi2Instantiate(Str name, int type, Str guid, Str resources,
                                 const Callbacks *cb, Bool visible, Bool logging) {
    if (!cb || !cb->allocate || type != 1 || !guid || strcmp(guid, HOLD_GUID) != 0) return NULL;
    if (FIXED && fixed_in_use) return NULL;
    Hold *m = FIXED ? &fixed_instance : cb->allocate(1, sizeof(Hold));
    if (!m) return NULL;
    if (FIXED) {
        memset(m, 0, sizeof *m);
        fixed_in_use = 1;
    }
    m->cb = cb;
    memcpy(m->v, START, sizeof START);
    strncpy(m->name, name ? name : "", sizeof m->name - 1);
    return m;
}
EXPORT void fmi2FreeInstance(Component c) {
    Hold *m = c;
    if (fatal_returned || (m && (m->polls != 0 || m->runaway))) abort();
    if (FIXED && m) fixed_in_use = 0;
    else if (m) m->cb->release(m);
}
EXPORT Status fmi2SetupExperiment(Component c, Bool td, double tol, double t0, Bool sd, double t1) {
    alive(c);
    return OK;
}
EXPORT Status fmi2EnterInitializationMode(Component c) {
    Hold *m = c;
    alive(m);
    m->entered = 1;
    return OK;
}

/* Whether `vr` may be set now: an input only from Initialization Mode on, and in
 * REFUSE_INPUTS only before fail_at. */
static int settable(Hold *m, VR vr) {
    for (size_t i = 0; i < sizeof INPUTS / sizeof INPUTS[0]; i++) {
        if (INPUTS[i] != vr) continue;
        if (!m->entered) {
            m->cb->logger(m->cb->env, m->name, ERROR, "logStatusError",
                          "input set before fmi2EnterInitializationMode");
            return 0;
        }
        if ((int)(HOLD_FAIL_STATUS) == REFUSE_INPUTS && m->v[0] >= 0.0 && m->time >= m->v[0]) {
            m->cb->logger(m->cb->env, m->name, ERROR, "logStatusError",
                          "input refused: fail_at reached");
            return 0;
        }
    }
    return 1;
}
EXPORT Status fmi2ExitInitializationMode(Component c) {
    alive(c);
    return OK;
}
EXPORT Status fmi2Terminate(Component c) {
    alive(c);
    return OK;
}
EXPORT Status fmi2Reset(Component c) { return ERROR; }

static void copy_outputs(Hold *m) {
    for (size_t i = 0; i + 1 < sizeof COPY / sizeof COPY[0]; i += 2) {
        unsigned from = COPY[i], to = COPY[i + 1];
        if (from >= N || to >= N) continue;
        m->v[to] = m->v[from];
        m->has_text[to] = m->has_text[from];
        memcpy(m->text[to], m->text[from], sizeof m->text[0]);
    }
}

EXPORT Status fmi2DoStep(Component c, double t, double h, Bool no_prior) {
    Hold *m = c;
    alive(m);
    if ((int)(HOLD_FAIL_STATUS) != REFUSE_INPUTS && m->v[0] >= 0.0 && t >= m->v[0]) {
        /* A file the tests wait for: the step from fail_at has begun. */
        const char *mark = getenv("HOLD_MARK");
        FILE *f = mark ? fopen(mark, "w") : NULL;
        if (f) {
            fputs("held\n", f);
            fclose(f);
        }
        switch ((int)(HOLD_FAIL_STATUS)) {
        case PENDING:
            copy_outputs(m);
            m->polls = 3;
            return PENDING;
        case STUCK:
        case UNCANCELLABLE:
            m->polls = -1;
            return PENDING;
        case WAITING:
            m->polls = INT_MAX;
            return PENDING;
        case BLOCK: {
            /* A signal handler ends sleep() early; a stuck call sleeps on. */
            unsigned left = 30;
            while ((left = sleep(left)) > 0) {}
            return ERROR;
        }
        case WARNING:
            copy_outputs(m);
            return WARNING;
        case FATAL:
            fatal_returned = 1;
            m->cb->logger(m->cb->env, m->name, FATAL, "logStatusFatal", "fail_at reached");
            return FATAL;
        default:
            m->cb->logger(m->cb->env, m->name, ERROR, "logStatusError", "fail_at reached");
            return ERROR;
        }
    }
    if (m->v[1] >= 0.0 && t >= m->v[1]) {
        m->cb->logger(m->cb->env, m->name, DISCARD, "logStatusDiscard", "discard_at reached");
        return DISCARD;
    }
    copy_outputs(m);
    m->time = t + h;
    return OK;
}

EXPORT Status fmi2GetStatus(Component c, int kind, Status *v) {
    Hold *m = c;
    if (fatal_returned || m->runaway) abort();
    if (kind != DO_STEP_STATUS || m->polls <= 0) return DISCARD;
    *v = --m->polls > 0 ? PENDING : OK;
    return OK;
}
EXPORT Status fmi2CancelStep(Component c) {
    Hold *m = c;
    if (fatal_returned || m->runaway) abort();
    if (m->polls == 0) return ERROR;
    m->polls = 0;
    if ((int)(HOLD_FAIL_STATUS) == UNCANCELLABLE) {
        m->runaway = 1;
        return ERROR;
    }
    m->cancelled = 1;
    return OK;
}

/* fmi2Get<type> and fmi2Set<type> over the doubles: `get` converts a held value to the type,
 * `ok` accepts a value to set. */
#define AS_IS(x) (x)
#define AS_INT(x) ((int)(x))
#define AS_BOOL(x) ((x) != 0.0)
#define ANY(x) 1
#define ZERO_ONE(x) ((x) == 0 || (x) == 1)
#define ACCESSORS(T, type, get, ok)                                                             \
    EXPORT Status fmi2Get##type(Component c, const VR *vr, size_t n, T *v) {                   \
        Hold *m = c;                                                                           \
        alive(m);                                                                              \
        for (size_t i = 0; i < n; i++) {                                                       \
            if (vr[i] >= N) return ERROR;                                                      \
            v[i] = get(m->v[vr[i]]);                                                           \
        }                                                                                      \
        return OK;                                                                             \
    }                                                                                          \
    EXPORT Status fmi2Set##type(Component c, const VR *vr, size_t n, const T *v) {             \
        Hold *m = c;                                                                           \
        alive(m);                                                                              \
        for (size_t i = 0; i < n; i++) {                                                       \
            if (vr[i] >= N || !ok(v[i]) || !settable(m, vr[i])) return ERROR;                  \
            m->v[vr[i]] = v[i];                                                                \
        }                                                                                      \
        return OK;                                                                             \
    }
ACCESSORS(double, Real, AS_IS, ANY)
ACCESSORS(int, Integer, AS_INT, ANY)
ACCESSORS(Bool, Boolean, AS_BOOL, ZERO_ONE)

EXPORT Status fmi2GetString(Component c, const VR *vr, size_t n, Str *v) {
    Hold *m = c;
    alive(m);
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= N) return ERROR;
        if (!m->has_text[vr[i]])
            snprintf(m->text[vr[i]], sizeof m->text[0], "v = %g, \"held\"", m->v[vr[i]]);
        v[i] = m->text[vr[i]];
    }
    return OK;
}
EXPORT Status fmi2SetString(Component c, const VR *vr, size_t n, const Str *v) {
    Hold *m = c;
    alive(m);
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= N || !v[i] || strlen(v[i]) >= sizeof m->text[0] || !settable(m, vr[i]))
            return ERROR;
        strcpy(m->text[vr[i]], v[i]);
        m->has_text[vr[i]] = 1;
    }
    return OK;
}

typedef struct {
    double v[N];
    double time;
} Snapshot;

static Snapshot fixed_snapshot;

EXPORT Status fmi2GetFMUstate(Component c, void **s) {
    Hold *m = c;
    alive(m);
    if (!s) return ERROR;
    Snapshot *p = *s ? *s : FIXED ? &fixed_snapshot : m->cb->allocate(1, sizeof(Snapshot));
    if (!p) return ERROR;
    memcpy(p->v, m->v, sizeof p->v);
    p->time = m->time;
    *s = p;
    return OK;
}
EXPORT Status fmi2SetFMUstate(Component c, void *s) {
    Hold *m = c;
    alive(m);
    const Snapshot *p = s;
    if (!p) return ERROR;
    memcpy(m->v, p->v, sizeof m->v);
    m->time = p->time;
    return OK;
}
EXPORT Status fmi2FreeFMUstate(Component c, void **s) {
    Hold *m = c;
    alive(m);
    if (!s) return ERROR;
    if ((int)(HOLD_FAIL_STATUS) == FATAL_FREE_STATE) {
        fatal_returned = 1;
        m->cb->logger(m->cb->env, m->name, FATAL, "logStatusFatal", "snapshot store corrupted");
        return FATAL;
    }
    if (!FIXED) m->cb->release(*s);
    *s = NULL;
    return OK;
}

FMI2_NOT_SUPPORTED_BEYOND_STATE
FMI2_NO_STEP_STATUS
