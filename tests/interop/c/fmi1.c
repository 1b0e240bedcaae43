/* The body model (body.h) as an FMI 1.0 co-simulation FMU (FMI for Co-Simulation 1.0,
   chapter 3): functions are named <modelIdentifier>_fmi..., booleans are chars, start
   values are set before fmiInitializeSlave, and there are no FMU states. */
#include <stddef.h>
#include "body.h"

#define F(name) Body_fmi##name
typedef void *fmiComponent;
typedef unsigned int fmiValueReference;
typedef char fmiBoolean;
typedef const char *fmiString;
typedef enum { fmiOK, fmiWarning, fmiDiscard, fmiError, fmiFatal, fmiPending } fmiStatus;
typedef enum { fmiDoStepStatus, fmiPendingStatus, fmiLastSuccessfulTime } fmiStatusKind;
typedef struct {
    void (*logger)(fmiComponent, fmiString, fmiStatus, fmiString, fmiString, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(fmiComponent, fmiStatus);
} fmiCallbackFunctions;

typedef struct {
    BodyState s;
    fmiCallbackFunctions cb;
    char name[BODY_TEXT];
} Instance;

static fmiStatus fail(Instance *i, int status) {
    if (status && i->cb.logger) i->cb.logger(i, i->name, fmiError, "error", i->s.message);
    return status ? fmiError : fmiOK;
}

const char *F(GetTypesPlatform)(void) { return "standard32"; }
const char *F(GetVersion)(void) { return "1.0"; }
fmiStatus F(SetDebugLogging)(fmiComponent c, fmiBoolean on) { return fmiOK; }

fmiComponent F(InstantiateSlave)(fmiString name, fmiString guid, fmiString location, fmiString mime,
                                 double timeout, fmiBoolean visible, fmiBoolean interactive,
                                 fmiCallbackFunctions cb, fmiBoolean logging) {
    Instance *i = calloc(1, sizeof *i);
    body_defaults(&i->s);
    i->cb = cb;
    strncpy(i->name, name, BODY_TEXT - 1);
    return i;
}
fmiStatus F(InitializeSlave)(fmiComponent c, double start, fmiBoolean stopDefined, double stop) {
    Instance *i = c;
    int status = body_check(&i->s);
    if (!status) body_start(&i->s);
    return fail(i, status);
}
fmiStatus F(TerminateSlave)(fmiComponent c) { return fmiOK; }
fmiStatus F(ResetSlave)(fmiComponent c) { body_defaults(&((Instance *)c)->s); return fmiOK; }
void F(FreeSlaveInstance)(fmiComponent c) { free(c); }

fmiStatus F(GetReal)(fmiComponent c, const fmiValueReference vr[], size_t n, double v[]) {
    for (size_t k = 0; k < n; k++) if (body_get_real(&((Instance *)c)->s, vr[k], &v[k])) return fmiError;
    return fmiOK;
}
fmiStatus F(GetInteger)(fmiComponent c, const fmiValueReference vr[], size_t n, int v[]) {
    long long x;
    for (size_t k = 0; k < n; k++) { if (body_get_integer(&((Instance *)c)->s, vr[k], &x)) return fmiError; v[k] = (int)x; }
    return fmiOK;
}
fmiStatus F(GetBoolean)(fmiComponent c, const fmiValueReference vr[], size_t n, fmiBoolean v[]) {
    int x;
    for (size_t k = 0; k < n; k++) { if (body_get_boolean(&((Instance *)c)->s, vr[k], &x)) return fmiError; v[k] = (fmiBoolean)x; }
    return fmiOK;
}
fmiStatus F(GetString)(fmiComponent c, const fmiValueReference vr[], size_t n, fmiString v[]) {
    for (size_t k = 0; k < n; k++) if (body_get_string(&((Instance *)c)->s, vr[k], &v[k])) return fmiError;
    return fmiOK;
}
fmiStatus F(SetReal)(fmiComponent c, const fmiValueReference vr[], size_t n, const double v[]) {
    for (size_t k = 0; k < n; k++) if (body_set_real(&((Instance *)c)->s, vr[k], v[k])) return fail(c, 3);
    return fmiOK;
}
fmiStatus F(SetInteger)(fmiComponent c, const fmiValueReference vr[], size_t n, const int v[]) {
    for (size_t k = 0; k < n; k++) if (body_set_integer(&((Instance *)c)->s, vr[k], v[k])) return fail(c, 3);
    return fmiOK;
}
fmiStatus F(SetBoolean)(fmiComponent c, const fmiValueReference vr[], size_t n, const fmiBoolean v[]) {
    for (size_t k = 0; k < n; k++) if (body_set_boolean(&((Instance *)c)->s, vr[k], v[k])) return fail(c, 3);
    return fmiOK;
}
fmiStatus F(SetString)(fmiComponent c, const fmiValueReference vr[], size_t n, const fmiString v[]) {
    for (size_t k = 0; k < n; k++) if (body_set_string(&((Instance *)c)->s, vr[k], v[k])) return fail(c, 3);
    return fmiOK;
}
fmiStatus F(DoStep)(fmiComponent c, double t, double h, fmiBoolean newStep) {
    body_step(&((Instance *)c)->s, h);
    return fmiOK;
}
