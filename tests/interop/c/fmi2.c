/* The body model (body.h) as an FMI 2.0 co-simulation FMU (FMI 2.0, chapters 2 and 4). */
#include "fmi2Functions.h"
#include "body.h"

typedef struct {
    BodyState s;
    fmi2CallbackFunctions cb;
    char name[BODY_TEXT];
} Instance;

static fmi2Status fail(Instance *i, int status) {
    if (status && i->cb.logger) i->cb.logger(i->cb.componentEnvironment, i->name, fmi2Error, "error", i->s.message);
    return status ? fmi2Error : fmi2OK;
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cat[]) { return fmi2OK; }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String location,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    if (type != fmi2CoSimulation) return NULL;
    Instance *i = calloc(1, sizeof *i);
    body_defaults(&i->s);
    i->cb = *cb;
    strncpy(i->name, name, BODY_TEXT - 1);
    return i;
}
void fmi2FreeInstance(fmi2Component c) { free(c); }
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDef, fmi2Real tol, fmi2Real start,
                               fmi2Boolean stopDef, fmi2Real stop) { return fmi2OK; }
fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    Instance *i = c;
    int status = body_check(&i->s);
    if (!status) body_start(&i->s);
    return fail(i, status);
}
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2Terminate(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2Reset(fmi2Component c) { body_defaults(&((Instance *)c)->s); return fmi2OK; }

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    for (size_t k = 0; k < n; k++) if (body_get_real(&((Instance *)c)->s, vr[k], &v[k])) return fmi2Error;
    return fmi2OK;
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    long long x;
    for (size_t k = 0; k < n; k++) { if (body_get_integer(&((Instance *)c)->s, vr[k], &x)) return fmi2Error; v[k] = (fmi2Integer)x; }
    return fmi2OK;
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
    int x;
    for (size_t k = 0; k < n; k++) { if (body_get_boolean(&((Instance *)c)->s, vr[k], &x)) return fmi2Error; v[k] = x; }
    return fmi2OK;
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
    for (size_t k = 0; k < n; k++) if (body_get_string(&((Instance *)c)->s, vr[k], &v[k])) return fmi2Error;
    return fmi2OK;
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    for (size_t k = 0; k < n; k++) if (body_set_real(&((Instance *)c)->s, vr[k], v[k])) return fail(c, 3);
    return fmi2OK;
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    for (size_t k = 0; k < n; k++) if (body_set_integer(&((Instance *)c)->s, vr[k], v[k])) return fail(c, 3);
    return fmi2OK;
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
    for (size_t k = 0; k < n; k++) if (body_set_boolean(&((Instance *)c)->s, vr[k], v[k])) return fail(c, 3);
    return fmi2OK;
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {
    for (size_t k = 0; k < n; k++) if (body_set_string(&((Instance *)c)->s, vr[k], v[k])) return fail(c, 3);
    return fmi2OK;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    if (!*state) *state = malloc(sizeof(BodyState));
    memcpy(*state, &((Instance *)c)->s, sizeof(BodyState));
    return fmi2OK;
}
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    memcpy(&((Instance *)c)->s, state, sizeof(BodyState));
    return fmi2OK;
}
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) { free(*state); *state = NULL; return fmi2OK; }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) { *size = sizeof(BodyState); return fmi2OK; }
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte out[], size_t size) {
    if (size < sizeof(BodyState)) return fmi2Error;
    memcpy(out, state, sizeof(BodyState));
    return fmi2OK;
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte in[], size_t size, fmi2FMUstate *state) {
    if (size != sizeof(BodyState)) return fmi2Error;
    if (!*state) *state = malloc(sizeof(BodyState));
    memcpy(*state, in, sizeof(BodyState));
    return fmi2OK;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean newStep) {
    body_step(&((Instance *)c)->s, h);
    return fmi2OK;
}
