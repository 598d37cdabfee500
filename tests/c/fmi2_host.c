/* A plain C FMI 2.0 co-simulation host, as most tools load an FMU: dlopen with
 * RTLD_NOW | RTLD_LOCAL, no Python in the process. Instantiates, initialises, steps and
 * frees one FMU, printing one output after each step.
 *   fmi2_host FMU_DIR MODEL_IDENTIFIER GUID OUTPUT_VR STEPS STEP_SIZE
 */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include "fmi2Functions.h"

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    va_list args;
    (void)env;
    va_start(args, message);
    fprintf(stderr, "[%s %d %s] ", name ? name : "?", (int)status, category ? category : "");
    vfprintf(stderr, message, args);
    fprintf(stderr, "\n");
    va_end(args);
}

#define GET(name) name##TYPE *name = (name##TYPE *)dlsym(lib, #name); \
    if (!name) { fprintf(stderr, "missing %s\n", #name); _exit(3); }

int main(int argc, char **argv) {
    if (argc != 7) {
        fprintf(stderr, "usage: %s FMU_DIR MODEL_IDENTIFIER GUID OUTPUT_VR STEPS STEP\n", argv[0]);
        return 2;
    }
    printf("python before loading: %s\n", dlsym(RTLD_DEFAULT, "Py_IsInitialized") ? "yes" : "no");
    char path[4096], resources[4096];
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", argv[1], argv[2]);
    snprintf(resources, sizeof resources, "file://%s/resources", argv[1]);
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "dlopen: %s\n", dlerror()); _exit(4); }
    GET(fmi2Instantiate) GET(fmi2SetupExperiment) GET(fmi2EnterInitializationMode)
    GET(fmi2ExitInitializationMode) GET(fmi2DoStep) GET(fmi2GetReal) GET(fmi2Terminate)
    GET(fmi2FreeInstance)
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    fmi2Component c = fmi2Instantiate("c_host", fmi2CoSimulation, argv[3], resources, &cb,
                                      fmi2False, fmi2False);
    if (!c) { fprintf(stderr, "instantiate failed\n"); _exit(5); }
    int steps = atoi(argv[5]);
    double h = atof(argv[6]);
    fmi2ValueReference vr = (fmi2ValueReference)atoi(argv[4]);
    if (fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) > fmi2Warning ||
        fmi2EnterInitializationMode(c) > fmi2Warning ||
        fmi2ExitInitializationMode(c) > fmi2Warning) { fprintf(stderr, "init failed\n"); _exit(6); }
    for (int i = 0; i < steps; i++) {
        fmi2Real value;
        if (fmi2DoStep(c, i * h, h, fmi2True) > fmi2Warning) { fprintf(stderr, "doStep failed\n"); _exit(7); }
        if (fmi2GetReal(c, &vr, 1, &value) > fmi2Warning) { fprintf(stderr, "getReal failed\n"); _exit(8); }
        printf("%.6f %.17g\n", (i + 1) * h, value);
    }
    fmi2Terminate(c);
    fmi2FreeInstance(c);
    printf("python after: %s\nok\n", dlsym(RTLD_DEFAULT, "Py_IsInitialized") ? "yes" : "no");
    fflush(stdout);
    fflush(stderr);
    return 0;  /* a normal exit: the FMU front keeps pythonfmu's teardown sound */
}
