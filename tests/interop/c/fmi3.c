/* The body model (body.h) as an FMI 3.0 co-simulation FMU (FMI 3.0, chapters 2 and 4).
   The enumeration `mode` is an Int64 value (FMI 3.0, 2.4.7.7); the other Integers Int32.
   Value references are unique over all types in FMI 3.0: 100 + the FMI 2.0 one for
   Integers and the enumeration, 200 + for Booleans, 300 + for Strings. */
#include "fmi3Functions.h"
#include "body.h"

typedef struct {
    BodyState s;
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
} Instance;

static fmi3Status fail(Instance *i, int status) {
    if (status && i->log) i->log(i->env, fmi3Error, "error", i->s.message);
    return status ? fmi3Error : fmi3OK;
}

const char *fmi3GetVersion(void) { return fmi3Version; }
fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n, const fmi3String cat[]) { return fmi3OK; }

fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String resources,
        fmi3Boolean visible, fmi3Boolean logging, fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
        const fmi3ValueReference required[], size_t nRequired, fmi3InstanceEnvironment env,
        fmi3LogMessageCallback log, fmi3IntermediateUpdateCallback update) {
    Instance *i = calloc(1, sizeof *i);
    body_defaults(&i->s);
    i->env = env;
    i->log = log;
    return i;
}
void fmi3FreeInstance(fmi3Instance c) { free(c); }
fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tolDef, fmi3Float64 tol, fmi3Float64 start,
                                       fmi3Boolean stopDef, fmi3Float64 stop) {
    Instance *i = c;
    int status = body_check(&i->s);
    if (!status) body_start(&i->s);
    return fail(i, status);
}
fmi3Status fmi3ExitInitializationMode(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3EnterStepMode(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3Terminate(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3Reset(fmi3Instance c) { body_defaults(&((Instance *)c)->s); return fmi3OK; }

fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Float64 v[], size_t nv) {
    for (size_t k = 0; k < n; k++) if (body_get_real(&((Instance *)c)->s, vr[k], &v[k])) return fmi3Error;
    return fmi3OK;
}
fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Float64 v[], size_t nv) {
    for (size_t k = 0; k < n; k++) if (body_set_real(&((Instance *)c)->s, vr[k], v[k])) return fail(c, 3);
    return fmi3OK;
}
fmi3Status fmi3GetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Int32 v[], size_t nv) {
    long long x;
    for (size_t k = 0; k < n; k++) { if (vr[k] - 100 == 4 || body_get_integer(&((Instance *)c)->s, vr[k] - 100, &x)) return fmi3Error; v[k] = (fmi3Int32)x; }
    return fmi3OK;
}
fmi3Status fmi3SetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Int32 v[], size_t nv) {
    for (size_t k = 0; k < n; k++) if (vr[k] - 100 == 4 || body_set_integer(&((Instance *)c)->s, vr[k] - 100, v[k])) return fail(c, 3);
    return fmi3OK;
}
fmi3Status fmi3GetInt64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Int64 v[], size_t nv) {
    long long x;
    for (size_t k = 0; k < n; k++) { if (vr[k] - 100 != 4 || body_get_integer(&((Instance *)c)->s, vr[k] - 100, &x)) return fmi3Error; v[k] = x; }
    return fmi3OK;
}
fmi3Status fmi3SetInt64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Int64 v[], size_t nv) {
    for (size_t k = 0; k < n; k++) if (vr[k] - 100 != 4 || body_set_integer(&((Instance *)c)->s, vr[k] - 100, v[k])) return fail(c, 3);
    return fmi3OK;
}
fmi3Status fmi3GetBoolean(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Boolean v[], size_t nv) {
    int x;
    for (size_t k = 0; k < n; k++) { if (body_get_boolean(&((Instance *)c)->s, vr[k] - 200, &x)) return fmi3Error; v[k] = x != 0; }
    return fmi3OK;
}
fmi3Status fmi3SetBoolean(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Boolean v[], size_t nv) {
    for (size_t k = 0; k < n; k++) if (body_set_boolean(&((Instance *)c)->s, vr[k] - 200, v[k])) return fail(c, 3);
    return fmi3OK;
}
fmi3Status fmi3GetString(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3String v[], size_t nv) {
    for (size_t k = 0; k < n; k++) if (body_get_string(&((Instance *)c)->s, vr[k] - 300, &v[k])) return fmi3Error;
    return fmi3OK;
}
fmi3Status fmi3SetString(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3String v[], size_t nv) {
    for (size_t k = 0; k < n; k++) if (body_set_string(&((Instance *)c)->s, vr[k] - 300, v[k])) return fail(c, 3);
    return fmi3OK;
}

fmi3Status fmi3GetFMUState(fmi3Instance c, fmi3FMUState *state) {
    if (!*state) *state = malloc(sizeof(BodyState));
    memcpy(*state, &((Instance *)c)->s, sizeof(BodyState));
    return fmi3OK;
}
fmi3Status fmi3SetFMUState(fmi3Instance c, fmi3FMUState state) {
    memcpy(&((Instance *)c)->s, state, sizeof(BodyState));
    return fmi3OK;
}
fmi3Status fmi3FreeFMUState(fmi3Instance c, fmi3FMUState *state) { free(*state); *state = NULL; return fmi3OK; }
fmi3Status fmi3SerializedFMUStateSize(fmi3Instance c, fmi3FMUState state, size_t *size) { *size = sizeof(BodyState); return fmi3OK; }
fmi3Status fmi3SerializeFMUState(fmi3Instance c, fmi3FMUState state, fmi3Byte out[], size_t size) {
    if (size < sizeof(BodyState)) return fmi3Error;
    memcpy(out, state, sizeof(BodyState));
    return fmi3OK;
}
fmi3Status fmi3DeserializeFMUState(fmi3Instance c, const fmi3Byte in[], size_t size, fmi3FMUState *state) {
    if (size != sizeof(BodyState)) return fmi3Error;
    if (!*state) *state = malloc(sizeof(BodyState));
    memcpy(*state, in, sizeof(BodyState));
    return fmi3OK;
}

fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn,
                      fmi3Float64 *lastSuccessfulTime) {
    body_step(&((Instance *)c)->s, h);
    *eventHandlingNeeded = fmi3False;
    *terminateSimulation = fmi3False;
#ifdef BODY_TERMINATE_AFTER   /* a variant that asks to end the simulation after so many steps */
    if (((Instance *)c)->s.steps >= BODY_TERMINATE_AFTER) {
        Instance *i = (Instance *)c;
        if (i->log) i->log(i->env, fmi3OK, "terminate", "the body has taken its last step");
        *terminateSimulation = fmi3True;
    }
#endif
    *earlyReturn = fmi3False;
    *lastSuccessfulTime = t + h;
    return fmi3OK;
}
