/* ACME MC-200 elevator motion controller: an FMI 2.0 co-simulation FMU in plain C.
 *
 * It stands for a controller made by another toolchain (the thesis imports one from
 * Simulink): its own names, its own units (millimetres, rpm, torque demand in percent of
 * the nominal torque), its own modelDescription.xml. Written independently of our
 * Python controller; what it does is what an elevator drive does:
 * floor call -> jerk-limited S-curve (bisection on the speed for short trips), speed PI
 * with static and inertial feed-forward, a position loop for levelling, and the brake
 * sequence (lift, run, level, drop, release the torque).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#define GUID "{8a6f1e52-3c0b-4d7e-9a61-acme0mc200f1}"
#define MAX_LANDINGS 64

enum { R_CALL, R_VNOM, R_ANOM, R_JNOM, R_SHEAVE_D, R_ROPING, R_JEQ, R_TRQNOM, R_TSTAT0,
       R_TSTATGRAD, R_BW, R_POSGAIN, R_LIFT, R_DROP, R_LEVELTOL, R_SETTLE, R_POS, R_SPD,
       R_TRQDEM, R_SPDREF, R_POSREF, R_SPDACT, R_FINALJERK, N_REAL };
enum { I_START, I_TARGET, I_STATE, N_INT };
enum { IDLE, LIFT, MOVE, LEVEL, DROP, DONE };

typedef struct { double dur, jerk; } Phase;

typedef struct {
    double r[N_REAL];
    int i[N_INT];
    int brake_open;
    char landings[1024];
    /* planned at initialisation */
    double floors[MAX_LANDINGS];
    int n_floors;
    Phase ph[7];
    int n_ph;
    double x0, x1, G, kp, ki, profile_time;
    /* running */
    double integral, t_state, settled, hold;
} State;

typedef struct {
    State s;
    fmi2CallbackFunctions cb;
    char name[256];
} Instance;

/* -- the S-curve ---------------------------------------------------------------------- */
static void plan_phases(double v, double a, double j, double jf, Phase ph[7]) {
    double am = fmin(a, fmin(sqrt(v * j), sqrt(2.0 * v / (1.0 / j + 1.0 / jf))));
    double ta = fmax(v / am - am / j, 0.0);
    double td = fmax((v - am * am / (2 * j) - am * am / (2 * jf)) / am, 0.0);
    Phase p[7] = {{am / j, j}, {ta, 0}, {am / j, -j}, {0, 0}, {am / j, -j}, {td, 0},
                  {am / jf, jf}};
    memcpy(ph, p, sizeof p);
}

static void sample(const Phase *ph, int n, double t, double *x, double *v, double *a) {
    double X = 0, V = 0, A = 0;
    for (int k = 0; k < n; k++) {
        double h = fmin(fmax(t, 0.0), ph[k].dur), jk = ph[k].jerk;
        X += V * h + A * h * h / 2 + jk * h * h * h / 6;
        V += A * h + jk * h * h / 2;
        A += jk * h;
        t -= ph[k].dur;
        if (t <= 0) break;
    }
    *x = X; *v = V; *a = A;
}

static double total(const Phase *ph, int n) {
    double T = 0;
    for (int k = 0; k < n; k++) T += ph[k].dur;
    return T;
}

static double covered(const Phase *ph) {
    double x, v, a;
    sample(ph, 7, total(ph, 7), &x, &v, &a);
    return x;
}

static void plan_trip(State *s, double dist, double v, double a, double j, double fjd) {
    double d = fabs(dist), x, vm, am;
    s->n_ph = 0;
    if (d <= 0) return;
    double jf = fjd > 0 ? sqrt(a * a * a / (6 * fjd)) : j;
    plan_phases(v, a, j, jf, s->ph);
    if (covered(s->ph) > d) { /* too short for the speed: the highest speed that fits */
        double lo = 0, hi = v;
        for (int k = 0; k < 60; k++) {
            double mid = 0.5 * (lo + hi);
            plan_phases(mid, a, j, jf, s->ph);
            if (covered(s->ph) <= d) lo = mid; else hi = mid;
        }
        plan_phases(lo, a, j, jf, s->ph);
    }
    sample(s->ph, 3, total(s->ph, 3), &x, &vm, &am);
    s->ph[3].dur = (d - covered(s->ph)) / vm;
    for (int k = 0; k < 7; k++) s->ph[k].jerk *= dist > 0 ? 1.0 : -1.0;
    s->n_ph = 7;
}

/* -- FMI ------------------------------------------------------------------------------ */
static void logf_(Instance *c, fmi2Status st, const char *msg) {
    if (c->cb.logger) c->cb.logger(c->cb.componentEnvironment, c->name, st, "logAll", "%s", msg);
}

static void defaults(State *s) {
    memset(s, 0, sizeof *s);
    double r[N_REAL] = {0.5, 1000, 500, 640, 340, 2, 30, 900, 0, 0, 3, 2, 0.6, 0.4, 1, 0.3,
                        0, 0, 0, 0, 0, 0, 0};
    memcpy(s->r, r, sizeof r);
    s->i[I_START] = 7; s->i[I_TARGET] = 1; s->i[I_STATE] = IDLE;
    strcpy(s->landings, "0 3000 6000 9000 12000 15000 18000");
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid,
                              fmi2String resources, const fmi2CallbackFunctions *cb,
                              fmi2Boolean visible, fmi2Boolean logging) {
    (void)resources; (void)visible; (void)logging;
    if (type != fmi2CoSimulation || !guid || strcmp(guid, GUID) != 0) return NULL;
    Instance *c = calloc(1, sizeof *c);
    if (!c) return NULL;
    if (cb) c->cb = *cb;
    snprintf(c->name, sizeof c->name, "%s", name ? name : "acme");
    defaults(&c->s);
    return c;
}

void fmi2FreeInstance(fmi2Component c) { free(c); }
const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String x[]) {
    (void)c; (void)on; (void)n; (void)x; return fmi2OK;
}
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean td, fmi2Real tol, fmi2Real t0,
                               fmi2Boolean sd, fmi2Real t1) {
    (void)c; (void)td; (void)tol; (void)t0; (void)sd; (void)t1; return fmi2OK;
}
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2ExitInitializationMode(fmi2Component comp) {
    Instance *c = comp;
    State *s = &c->s;
    char buf[1024], *tok, *save = NULL;
    snprintf(buf, sizeof buf, "%s", s->landings);
    s->n_floors = 0;
    for (tok = strtok_r(buf, " ,", &save); tok && s->n_floors < MAX_LANDINGS;
         tok = strtok_r(NULL, " ,", &save))
        s->floors[s->n_floors++] = atof(tok) / 1000.0;
    if (s->i[I_START] < 1 || s->i[I_START] > s->n_floors || s->i[I_TARGET] < 1 ||
        s->i[I_TARGET] > s->n_floors) {
        logf_(c, fmi2Error, "FloorStart / FloorTarget outside LandingsMm");
        return fmi2Error;
    }
    s->x0 = s->floors[s->i[I_START] - 1];
    s->x1 = s->floors[s->i[I_TARGET] - 1];
    s->G = s->r[R_SHEAVE_D] / 2000.0 / s->r[R_ROPING];
    plan_trip(s, s->x1 - s->x0, s->r[R_VNOM] / 1000, s->r[R_ANOM] / 1000, s->r[R_JNOM] / 1000,
              s->r[R_FINALJERK] / 1000);
    s->profile_time = total(s->ph, s->n_ph);
    double wb = 2 * M_PI * s->r[R_BW];
    s->kp = wb * s->r[R_JEQ] / s->G;
    s->ki = s->kp * wb / 4;
    s->r[R_POSREF] = s->x0 * 1000;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2Reset(fmi2Component c) { defaults(&((Instance *)c)->s); return fmi2OK; }

fmi2Status fmi2DoStep(fmi2Component comp, fmi2Real t, fmi2Real dt, fmi2Boolean noprior) {
    (void)noprior;
    State *s = &((Instance *)comp)->s;
    double *r = s->r, t1 = t + dt;
    double v = r[R_SPD] * 2 * M_PI / 60 * s->G, x = r[R_POS] / 1000;
    double xr = r[R_POSREF] / 1000, vr = r[R_SPDREF] / 1000, ar = 0, torque;
    int st = s->i[I_STATE];
    r[R_SPDACT] = v * 1000;
    if (st == IDLE && t1 >= r[R_CALL]) {
        st = s->n_ph ? LIFT : DONE; s->t_state = t1;
    } else if (st == LIFT && t1 - s->t_state >= r[R_LIFT]) {
        st = MOVE; s->t_state = t1;
    } else if (st == MOVE && t1 - s->t_state >= s->profile_time) {
        st = LEVEL; s->t_state = t1;
    } else if (st == LEVEL) {
        int ok = fabs(x - s->x1) < r[R_LEVELTOL] / 1000 && fabs(v) < 0.005;
        s->settled = ok ? s->settled + dt : 0;
        if (s->settled >= r[R_SETTLE] || t1 - s->t_state > 3.0) { st = DROP; s->t_state = t1; }
    } else if (st == DROP && t1 - s->t_state >= r[R_DROP]) {
        st = DONE; s->t_state = t1;
        s->hold = r[R_TRQDEM] * r[R_TRQNOM] / 100;
    }
    if (st == MOVE) {
        double dx;
        sample(s->ph, s->n_ph, t1 - s->t_state, &dx, &vr, &ar);
        xr = s->x0 + dx;
    } else if (st == LEVEL || st == DROP) {
        xr = s->x1; vr = 0;
    }
    s->brake_open = st == LIFT || st == MOVE || st == LEVEL;
    if (st >= LIFT && st <= DROP) {
        double e = vr + r[R_POSGAIN] * (xr - x) - v;
        s->integral += e * dt;
        double stat = r[R_TRQNOM] / 100 * (r[R_TSTAT0] + r[R_TSTATGRAD] * x);
        torque = stat + r[R_JEQ] * ar / s->G + s->kp * e + s->ki * s->integral;
    } else if (st == DONE) {
        torque = s->hold * fmax(0.0, 1.0 - (t1 - s->t_state) / 0.2);
    } else {
        torque = 0;
    }
    r[R_TRQDEM] = fmin(fmax(100 * torque / r[R_TRQNOM], -100.0), 100.0);
    r[R_SPDREF] = vr * 1000;
    r[R_POSREF] = xr * 1000;
    s->i[I_STATE] = st;
    return fmi2OK;
}

#define CHECK_VR(vr, n) if ((vr) >= (n)) return fmi2Error
fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    for (size_t k = 0; k < n; k++) { CHECK_VR(vr[k], N_REAL); v[k] = ((Instance *)c)->s.r[vr[k]]; }
    return fmi2OK;
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                       const fmi2Real v[]) {
    for (size_t k = 0; k < n; k++) { CHECK_VR(vr[k], N_REAL); ((Instance *)c)->s.r[vr[k]] = v[k]; }
    return fmi2OK;
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          fmi2Integer v[]) {
    for (size_t k = 0; k < n; k++) { CHECK_VR(vr[k], N_INT); v[k] = ((Instance *)c)->s.i[vr[k]]; }
    return fmi2OK;
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          const fmi2Integer v[]) {
    for (size_t k = 0; k < n; k++) { CHECK_VR(vr[k], N_INT); ((Instance *)c)->s.i[vr[k]] = v[k]; }
    return fmi2OK;
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          fmi2Boolean v[]) {
    for (size_t k = 0; k < n; k++) { CHECK_VR(vr[k], 1); v[k] = ((Instance *)c)->s.brake_open; }
    return fmi2OK;
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          const fmi2Boolean v[]) {
    (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; /* BrkOpen is an output */
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                         fmi2String v[]) {
    for (size_t k = 0; k < n; k++) { CHECK_VR(vr[k], 1); v[k] = ((Instance *)c)->s.landings; }
    return fmi2OK;
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                         const fmi2String v[]) {
    State *s = &((Instance *)c)->s;
    for (size_t k = 0; k < n; k++) {
        CHECK_VR(vr[k], 1);
        snprintf(s->landings, sizeof s->landings, "%s", v[k] ? v[k] : "");
    }
    return fmi2OK;
}

/* the state is plain data: copied whole */
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    State *copy = *state ? (State *)*state : malloc(sizeof(State));
    if (!copy) return fmi2Error;
    *copy = ((Instance *)c)->s;
    *state = copy;
    return fmi2OK;
}
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    if (!state) return fmi2Error;
    ((Instance *)c)->s = *(State *)state;
    return fmi2OK;
}
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    (void)c; free(*state); *state = NULL; return fmi2OK;
}
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *size) {
    (void)c; (void)s; *size = sizeof(State); return fmi2OK;
}
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) {
    (void)c; if (n < sizeof(State)) return fmi2Error; memcpy(b, s, sizeof(State)); return fmi2OK;
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n,
                                   fmi2FMUstate *s) {
    (void)c; if (n < sizeof(State)) return fmi2Error;
    State *copy = malloc(sizeof(State));
    if (!copy) return fmi2Error;
    memcpy(copy, b, sizeof(State)); *s = copy; return fmi2OK;
}
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz,
                                        const fmi2Real du[], fmi2Real dz[]) {
    (void)c; (void)u; (void)nu; (void)z; (void)nz; (void)du; (void)dz; return fmi2Error;
}
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                       const fmi2Integer o[], const fmi2Real v[]) {
    (void)c; (void)vr; (void)n; (void)o; (void)v; return fmi2Error;
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                        const fmi2Integer o[], fmi2Real v[]) {
    (void)c; (void)vr; (void)n; (void)o; (void)v; return fmi2Error;
}
fmi2Status fmi2CancelStep(fmi2Component c) { (void)c; return fmi2Error; }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status *v) {
    (void)c; (void)k; (void)v; return fmi2Discard;
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *v) {
    (void)c; (void)k; (void)v; return fmi2Discard;
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer *v) {
    (void)c; (void)k; (void)v; return fmi2Discard;
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v) {
    (void)c; (void)k; (void)v; return fmi2Discard;
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String *v) {
    (void)c; (void)k; (void)v; return fmi2Discard;
}
