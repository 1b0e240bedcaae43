/* A minimal native FMI 2.0 co-simulation importer, for testing that aerofmu's FMUs run
 * outside Python:
 *
 *   fmu_host UNZIP_DIR MODEL_IDENTIFIER GUID STEPS STEP_SIZE VR [keep]
 *     prints "time value" of the Real variable VR after every step, and "done" at the end;
 *     with "keep" it exits without terminating, freeing or unloading the FMU;
 *   fmu_host UNZIP_DIR MODEL_IDENTIFIER GUID conformance STEP_SIZE INPUT_VR OUTPUT_VR FIXED_VR
 *     makes calls the FMI 2.0 standard forbids or allows and prints "check status" for each
 *     (status -1: fmi2Instantiate returned NULL); FIXED_VR is a fixed Real parameter or -1;
 *   fmu_host UNZIP_DIR MODEL_IDENTIFIER GUID second STEP_SIZE VR LOCATION
 *     instantiates and initialises the FMU, then instantiates it a second time with the
 *     resourceLocation LOCATION ("NULL": a NULL pointer), prints "second 0" (an instance)
 *     or "second -1" (NULL), steps the first instance and prints "first-steps STATUS".
 */
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

static char last_message[4096];

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...)
{
    va_list args;
    (void)env;
    (void)category;
    va_start(args, message);
    vsnprintf(last_message, sizeof last_message, message, args);
    va_end(args);
    fprintf(stderr, "[%s status %d] %s\n", name, status, last_message);
}

#define LOAD(NAME) NAME##TYPE *NAME##_ = (NAME##TYPE *)dlsym(library, #NAME); \
    if (!NAME##_) { fprintf(stderr, "missing %s\n", #NAME); return 2; }

int main(int argc, char **argv)
{
    if (argc != 7 && argc != 8 && argc != 9) {
        fprintf(stderr, "usage: %s UNZIP_DIR MODEL_IDENTIFIER GUID STEPS STEP_SIZE VR\n", argv[0]);
        return 2;
    }
    char path[4096], resources[4096];
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", argv[1], argv[2]);
    snprintf(resources, sizeof resources, "file://%s/resources", argv[1]);
    void *library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!library) {
        fprintf(stderr, "dlopen: %s\n", dlerror());
        return 2;
    }
    LOAD(fmi2Instantiate) LOAD(fmi2SetupExperiment) LOAD(fmi2EnterInitializationMode)
    LOAD(fmi2ExitInitializationMode) LOAD(fmi2DoStep) LOAD(fmi2GetReal) LOAD(fmi2Terminate)
    LOAD(fmi2FreeInstance)
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    if (strcmp(argv[4], "second") == 0) {
        if (argc != 8) return 2;
        fmi2Component first = fmi2Instantiate_("first", fmi2CoSimulation, argv[3], resources, &callbacks,
                                               fmi2False, fmi2True);
        if (!first || fmi2SetupExperiment_(first, fmi2False, 0.0, 0.0, fmi2False, 0.0) > fmi2Warning ||
            fmi2EnterInitializationMode_(first) > fmi2Warning || fmi2ExitInitializationMode_(first) > fmi2Warning)
            return 4;
        const char *location = strcmp(argv[7], "NULL") == 0 ? NULL : argv[7];
        fmi2Component second = fmi2Instantiate_("second", fmi2CoSimulation, argv[3], location, &callbacks,
                                                fmi2False, fmi2True);
        printf("second %d\n", second ? 0 : -1);
        if (second) fmi2FreeInstance_(second);
        printf("first-steps %d\n", (int)fmi2DoStep_(first, 0.0, atof(argv[5]), fmi2True));
        fmi2Terminate_(first);
        fmi2FreeInstance_(first);
        printf("done\n");
        return 0;
    }
    if (strcmp(argv[4], "conformance") == 0) {
        if (argc != 9) return 2;
        LOAD(fmi2SetReal) LOAD(fmi2GetInteger) LOAD(fmi2GetFMUstate) LOAD(fmi2SetFMUstate)
        LOAD(fmi2FreeFMUstate) LOAD(fmi2SerializedFMUstateSize) LOAD(fmi2SerializeFMUstate)
        LOAD(fmi2DeSerializeFMUstate) LOAD(fmi2Reset)
        double h = atof(argv[5]), nan_ = nan(""), inf = INFINITY, good = 0.0;
        fmi2ValueReference input = (fmi2ValueReference)atoi(argv[6]), output = (fmi2ValueReference)atoi(argv[7]);
        fmi2ValueReference unknown = 1000000;
        int fixed = atoi(argv[8]);
        fmi2Real value;
        fmi2Integer integer;
#define CHECK(LABEL, CALL) printf("%s %d\n", LABEL, (int)(CALL))
#define MENTIONS(LABEL, TEXT) printf("%s %d\n", LABEL, strstr(last_message, TEXT) != NULL)
        printf("instantiate-wrong-guid %d\n", fmi2Instantiate_("x", fmi2CoSimulation, "{wrong}", resources,
               &callbacks, fmi2False, fmi2True) ? 0 : -1);
        printf("instantiate-model-exchange %d\n", fmi2Instantiate_("x", fmi2ModelExchange, argv[3], resources,
               &callbacks, fmi2False, fmi2True) ? 0 : -1);
        fmi2Component c = fmi2Instantiate_("native", fmi2CoSimulation, argv[3], resources, &callbacks,
                                           fmi2False, fmi2True);
        if (!c) return 3;
        CHECK("dostep-instantiated", fmi2DoStep_(c, 0.0, h, fmi2True));
        MENTIONS("dostep-instantiated-message", "not allowed in state 'instantiated'");
        CHECK("getreal-instantiated", fmi2GetReal_(c, &output, 1, &value));
        CHECK("exit-without-enter", fmi2ExitInitializationMode_(c));
        CHECK("terminate-instantiated", fmi2Terminate_(c));
        CHECK("setup", fmi2SetupExperiment_(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
        CHECK("setup-again", fmi2SetupExperiment_(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
        CHECK("setreal-nan", fmi2SetReal_(c, &input, 1, &nan_));
        MENTIONS("setreal-nan-message", "refused value nan");
        CHECK("setreal-unknown", fmi2SetReal_(c, &unknown, 1, &good));
        CHECK("enter", fmi2EnterInitializationMode_(c));
        CHECK("enter-again", fmi2EnterInitializationMode_(c));
        CHECK("exit", fmi2ExitInitializationMode_(c));
        CHECK("setreal-inf", fmi2SetReal_(c, &input, 1, &inf));
        CHECK("setreal-output", fmi2SetReal_(c, &output, 1, &good));
        if (fixed >= 0) {
            fmi2ValueReference parameter = (fmi2ValueReference)fixed;
            CHECK("setreal-fixed-parameter", fmi2SetReal_(c, &parameter, 1, &good));
            MENTIONS("setreal-fixed-parameter-message", "cannot be set in state 'step complete'");
        }
        CHECK("getreal-unknown", fmi2GetReal_(c, &unknown, 1, &value));
        CHECK("getinteger-of-real", fmi2GetInteger_(c, &output, 1, &integer));
        CHECK("dostep-zero", fmi2DoStep_(c, 0.0, 0.0, fmi2True));
        CHECK("dostep-negative", fmi2DoStep_(c, 0.0, -h, fmi2True));
        CHECK("dostep-nan-time", fmi2DoStep_(c, nan_, h, fmi2True));
        CHECK("dostep-inf-step", fmi2DoStep_(c, 0.0, inf, fmi2True));
        CHECK("dostep-wrong-time", fmi2DoStep_(c, 5 * h, h, fmi2True));
        MENTIONS("dostep-wrong-time-message", "differs from the FMU's time");
        CHECK("dostep", fmi2DoStep_(c, 0.0, h, fmi2True));
        CHECK("getreal", fmi2GetReal_(c, &output, 1, &value));
        printf("output-finite %d\n", isfinite(value) != 0);
        fmi2FMUstate state = NULL, restored = NULL;
        size_t size = 0;
        CHECK("get-state", fmi2GetFMUstate_(c, &state));
        CHECK("state-size", fmi2SerializedFMUstateSize_(c, state, &size));
        unsigned char *bytes = malloc(size + 1);
        CHECK("serialize", fmi2SerializeFMUstate_(c, state, (fmi2Byte *)bytes, size));
        CHECK("serialize-wrong-size", fmi2SerializeFMUstate_(c, state, (fmi2Byte *)bytes, size - 1));
        CHECK("deserialize-truncated", fmi2DeSerializeFMUstate_(c, (fmi2Byte *)bytes, size - 1, &restored));
        bytes[size / 2] ^= 1;
        CHECK("deserialize-bit-flipped", fmi2DeSerializeFMUstate_(c, (fmi2Byte *)bytes, size, &restored));
        MENTIONS("deserialize-bit-flipped-message", "checksum differs");
        bytes[size / 2] ^= 1;
        CHECK("deserialize", fmi2DeSerializeFMUstate_(c, (fmi2Byte *)bytes, size, &restored));
        for (size_t i = 0; i < size; i++) bytes[i] = (unsigned char)(i * 197 + 11);
        CHECK("deserialize-random", fmi2DeSerializeFMUstate_(c, (fmi2Byte *)bytes, size, &state));
        free(bytes);
        CHECK("dostep-next", fmi2DoStep_(c, h, h, fmi2True));
        CHECK("set-restored-state", fmi2SetFMUstate_(c, restored));
        CHECK("dostep-after-restore", fmi2DoStep_(c, h, h, fmi2True));  /* the state was at t = h */
        CHECK("free-state", fmi2FreeFMUstate_(c, &restored));
        CHECK("free-state-2", fmi2FreeFMUstate_(c, &state));
        CHECK("terminate", fmi2Terminate_(c));
        CHECK("dostep-terminated", fmi2DoStep_(c, 2 * h, h, fmi2True));
        CHECK("terminate-again", fmi2Terminate_(c));
        CHECK("getreal-terminated", fmi2GetReal_(c, &output, 1, &value));
        CHECK("reset", fmi2Reset_(c));
        CHECK("setup-after-reset", fmi2SetupExperiment_(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
        CHECK("enter-after-reset", fmi2EnterInitializationMode_(c));
        CHECK("exit-after-reset", fmi2ExitInitializationMode_(c));
        CHECK("dostep-after-reset", fmi2DoStep_(c, 0.0, h, fmi2True));
        fmi2FreeInstance_(c);
        printf("done\n");
        return 0;
    }
    /* FMU_HOST_LOGGING_OFF: instantiate with logging off, as hosts such as fmusim do */
    fmi2Boolean logging = getenv("FMU_HOST_LOGGING_OFF") ? fmi2False : fmi2True;
    fmi2Component c = fmi2Instantiate_("native", fmi2CoSimulation, argv[3], resources, &callbacks,
                                       fmi2False, logging);
    if (!c) {
        fprintf(stderr, "fmi2Instantiate failed\n");
        return 3;
    }
    int steps = atoi(argv[4]);
    double h = atof(argv[5]);
    fmi2ValueReference vr = (fmi2ValueReference)atoi(argv[6]);
    if (fmi2SetupExperiment_(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) > fmi2Warning ||
        fmi2EnterInitializationMode_(c) > fmi2Warning || fmi2ExitInitializationMode_(c) > fmi2Warning)
        return 4;
    for (int k = 0; k < steps; k++) {
        fmi2Real value;
        if (fmi2DoStep_(c, k * h, h, fmi2True) > fmi2Warning || fmi2GetReal_(c, &vr, 1, &value) > fmi2Warning)
            return 5;
        printf("%.17g %.17g\n", (k + 1) * h, value);
    }
    printf("done\n");
    if (argc == 8) return 0;  /* "keep": leave everything loaded at exit */
    fmi2Terminate_(c);
    fmi2FreeInstance_(c);
    dlclose(library);
    return 0;
}
