/* Test fixture: an FMU that dies on purpose. y = u until t >= crash_time, then doStep
 * segfaults (mode 0: a write through a null pointer) or aborts (mode 1). */
#include <signal.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

typedef struct { double r[3]; int mode; } Inst; /* r: crash_time, u, y */

fmi2Component fmi2Instantiate(fmi2String n, fmi2Type t, fmi2String g, fmi2String res,
                              const fmi2CallbackFunctions *cb, fmi2Boolean v, fmi2Boolean l) {
    (void)n; (void)t; (void)g; (void)res; (void)cb; (void)v; (void)l;
    Inst *c = calloc(1, sizeof *c);
    if (c) c->r[0] = 1e300;
    return c;
}
void fmi2FreeInstance(fmi2Component c) { free(c); }

fmi2Status fmi2DoStep(fmi2Component comp, fmi2Real t, fmi2Real h, fmi2Boolean np) {
    (void)np;
    Inst *c = comp;
    if (t + h >= c->r[0] - 1e-12) {
        if (c->mode == 1) abort();
        volatile int *nowhere = NULL;
        *nowhere = 1;
    }
    c->r[2] = c->r[1];
    return fmi2OK;
}
fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    for (size_t k = 0; k < n; k++) { if (vr[k] > 2) return fmi2Error; v[k] = ((Inst *)c)->r[vr[k]]; }
    return fmi2OK;
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                       const fmi2Real v[]) {
    for (size_t k = 0; k < n; k++) { if (vr[k] > 2) return fmi2Error; ((Inst *)c)->r[vr[k]] = v[k]; }
    return fmi2OK;
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          fmi2Integer v[]) {
    for (size_t k = 0; k < n; k++) v[k] = ((Inst *)c)->mode;
    (void)vr; return fmi2OK;
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          const fmi2Integer v[]) {
    for (size_t k = 0; k < n; k++) ((Inst *)c)->mode = v[k];
    (void)vr; return fmi2OK;
}

/* the rest of FMI 2.0 CS: nothing to do, or not supported */
const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }
#define OK_(sig) fmi2Status sig { return fmi2OK; }
#define NO_(sig) fmi2Status sig { return fmi2Error; }
#pragma GCC diagnostic ignored "-Wunused-parameter"
OK_(fmi2SetDebugLogging(fmi2Component c, fmi2Boolean o, size_t n, const fmi2String x[]))
OK_(fmi2SetupExperiment(fmi2Component c, fmi2Boolean a, fmi2Real b, fmi2Real d, fmi2Boolean e,
                        fmi2Real f))
OK_(fmi2EnterInitializationMode(fmi2Component c))
OK_(fmi2ExitInitializationMode(fmi2Component c))
OK_(fmi2Terminate(fmi2Component c))
OK_(fmi2Reset(fmi2Component c))
NO_(fmi2GetBoolean(fmi2Component c, const fmi2ValueReference r[], size_t n, fmi2Boolean v[]))
NO_(fmi2SetBoolean(fmi2Component c, const fmi2ValueReference r[], size_t n,
                   const fmi2Boolean v[]))
NO_(fmi2GetString(fmi2Component c, const fmi2ValueReference r[], size_t n, fmi2String v[]))
NO_(fmi2SetString(fmi2Component c, const fmi2ValueReference r[], size_t n,
                  const fmi2String v[]))
NO_(fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s))
NO_(fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s))
NO_(fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s))
NO_(fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n))
NO_(fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n))
NO_(fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s))
NO_(fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                 const fmi2ValueReference z[], size_t nz, const fmi2Real du[],
                                 fmi2Real dz[]))
NO_(fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference r[], size_t n,
                                const fmi2Integer o[], const fmi2Real v[]))
NO_(fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference r[], size_t n,
                                 const fmi2Integer o[], fmi2Real v[]))
NO_(fmi2CancelStep(fmi2Component c))
NO_(fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status *v))
NO_(fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *v))
NO_(fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer *v))
NO_(fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v))
NO_(fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String *v))
