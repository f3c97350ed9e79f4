/* A co-simulation FMU (FMI 2.0) written by hand as a test fixture, independent of fjr's own
 * exporter (fmi/): the paper's single-link flexible-joint robot with viscous friction on the
 * link and a dead zone in the motor,
 *   x1' = x2
 *   x2' = (-k x1 + Mgl sin x1 + k x3 - b x2) / I
 *   x3' = x4
 *   x4' = (k (x1 - x3) + dz(u)) / Jm,    dz(u) = 0 for |u| <= D, else u - D sign(u),
 * integrated inside each doStep by classic RK4 with substeps no longer than 2.5e-4 s, landing on
 * the two Gauss-Legendre nodes of the step (t + (1/2 -+ sqrt(3)/6) h), whose states are the
 * outputs node<j>.x<i> that fjr's cost needs. b and D are read from resources/params.txt
 * ("b VALUE" and "D VALUE" lines; the FMU's description gives the same as start values), so one
 * library serves the friction FMU and a frictionless twin. Only what fjr's importer calls does
 * more than return an error. Declarations written from the FMI 2.0 standard's text. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void* fmi2Component;
typedef void* fmi2ComponentEnvironment;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef const char* fmi2String;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef struct {
  void (*logger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
  void* (*allocateMemory)(size_t, size_t);
  void (*freeMemory)(void*);
  void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
  fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

#define EXPORT __attribute__((visibility("default")))
#define GUID "{5f0c2a8e-1d7b-4c39-9a61-friction-fixture}"

/* Value references (the modelDescription.xml of tests/fmi/friction_fmu): 0 u; 1..4 x1..x4;
 * 5..12 node1.x1..node2.x4; 13 k, 14 Mgl, 15 Jm, 16 I, 17 b, 18 D. */
enum { VR_U = 0, VR_X = 1, VR_NODE = 5, VR_K = 13, VR_MGL, VR_JM, VR_I, VR_B, VR_D, N_VR };

typedef struct {
  double v[N_VR];
  fmi2CallbackFunctions cb;
  char name[64];
} Robot;

static void rhs(const Robot* r, const double x[4], double out[4]) {
  const double k = r->v[VR_K], u = r->v[VR_U], D = r->v[VR_D];
  const double dz = fabs(u) <= D ? 0.0 : (u > 0 ? u - D : u + D);
  out[0] = x[1];
  out[1] = (-k * x[0] + r->v[VR_MGL] * sin(x[0]) + k * x[2] - r->v[VR_B] * x[1]) / r->v[VR_I];
  out[2] = x[3];
  out[3] = (k * (x[0] - x[2]) + dz) / r->v[VR_JM];
}

/* RK4 from the current state over dt, in n equal substeps. */
static void advance(Robot* r, double dt) {
  int n = (int)ceil(dt / 2.5e-4 - 1e-9), s, i;
  double* x = &r->v[VR_X];
  if (n < 1) n = 1;
  const double d = dt / n;
  for (s = 0; s < n; ++s) {
    double k1[4], k2[4], k3[4], k4[4], y[4];
    rhs(r, x, k1);
    for (i = 0; i < 4; ++i) y[i] = x[i] + 0.5 * d * k1[i];
    rhs(r, y, k2);
    for (i = 0; i < 4; ++i) y[i] = x[i] + 0.5 * d * k2[i];
    rhs(r, y, k3);
    for (i = 0; i < 4; ++i) y[i] = x[i] + d * k3[i];
    rhs(r, y, k4);
    for (i = 0; i < 4; ++i) x[i] += d / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  }
}

static void read_params(Robot* r, fmi2String location) {
  char path[1024];
  const char* dir = location;
  if (dir == NULL) return;
  if (strncmp(dir, "file://", 7) == 0) dir += 7;
  snprintf(path, sizeof path, "%s/params.txt", dir);
  FILE* f = fopen(path, "r");
  if (f == NULL) return;
  char key[16];
  double value;
  while (fscanf(f, "%15s %lf", key, &value) == 2) {
    if (strcmp(key, "b") == 0) r->v[VR_B] = value;
    if (strcmp(key, "D") == 0) r->v[VR_D] = value;
  }
  fclose(f);
}

EXPORT const char* fmi2GetTypesPlatform(void) { return "default"; }
EXPORT const char* fmi2GetVersion(void) { return "2.0"; }

EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid,
                                     fmi2String location, const fmi2CallbackFunctions* cb,
                                     fmi2Boolean visible, fmi2Boolean logging) {
  (void)visible;
  (void)logging;
  if (type != fmi2CoSimulation || guid == NULL || strcmp(guid, GUID) != 0) return NULL;
  Robot* r = (Robot*)calloc(1, sizeof(Robot));
  if (r == NULL) return NULL;
  if (cb != NULL) r->cb = *cb;
  snprintf(r->name, sizeof r->name, "%s", name != NULL ? name : "friction");
  r->v[VR_K] = 31.0;
  r->v[VR_MGL] = 0.8;
  r->v[VR_JM] = 0.004;
  r->v[VR_I] = 0.031;
  r->v[VR_B] = 0.05;
  r->v[VR_D] = 0.02;
  read_params(r, location);
  return r;
}

EXPORT void fmi2FreeInstance(fmi2Component c) { free(c); }
EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n,
                                      const fmi2String cats[]) {
  (void)c, (void)on, (void)n, (void)cats;
  return fmi2OK;
}
EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_defined, fmi2Real tol,
                                      fmi2Real start, fmi2Boolean stop_defined, fmi2Real stop) {
  (void)c, (void)tol_defined, (void)tol, (void)start, (void)stop_defined, (void)stop;
  return fmi2OK;
}
EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return c ? fmi2OK : fmi2Error; }
EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) { return c ? fmi2OK : fmi2Error; }
EXPORT fmi2Status fmi2Terminate(fmi2Component c) { return c ? fmi2OK : fmi2Error; }
EXPORT fmi2Status fmi2Reset(fmi2Component c) { (void)c; return fmi2Error; }

EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                              fmi2Real value[]) {
  Robot* r = (Robot*)c;
  size_t i;
  for (i = 0; i < n; ++i) {
    if (vr[i] >= N_VR) return fmi2Error;
    value[i] = r->v[vr[i]];
  }
  return fmi2OK;
}
EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                              const fmi2Real value[]) {
  Robot* r = (Robot*)c;
  size_t i;
  for (i = 0; i < n; ++i) {
    if (vr[i] != VR_U && (vr[i] < VR_K || vr[i] >= N_VR)) return fmi2Error; /* outputs */
    r->v[vr[i]] = value[i];
  }
  return fmi2OK;
}
EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                 fmi2Integer v[]) {
  (void)c, (void)vr, (void)n, (void)v;
  return fmi2Error;
}
EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                 const fmi2Integer v[]) {
  (void)c, (void)vr, (void)n, (void)v;
  return fmi2Error;
}
EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                 fmi2Boolean v[]) {
  (void)c, (void)vr, (void)n, (void)v;
  return fmi2Error;
}
EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                 const fmi2Boolean v[]) {
  (void)c, (void)vr, (void)n, (void)v;
  return fmi2Error;
}
EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                fmi2String v[]) {
  (void)c, (void)vr, (void)n, (void)v;
  return fmi2Error;
}
EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                const fmi2String v[]) {
  (void)c, (void)vr, (void)n, (void)v;
  return fmi2Error;
}

/* One communication step [t, t + h]: to node 1, node 2 and the end, recording the nodes. */
EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior) {
  Robot* r = (Robot*)c;
  const double c1 = 0.5 - sqrt(3.0) / 6.0, c2 = 0.5 + sqrt(3.0) / 6.0;
  int i;
  (void)t, (void)no_prior;
  if (!(h > 0)) return fmi2Error;
  advance(r, c1 * h);
  for (i = 0; i < 4; ++i) r->v[VR_NODE + i] = r->v[VR_X + i];
  advance(r, (c2 - c1) * h);
  for (i = 0; i < 4; ++i) r->v[VR_NODE + 4 + i] = r->v[VR_X + i];
  advance(r, (1.0 - c2) * h);
  for (i = 0; i < 4; ++i)
    if (!isfinite(r->v[VR_X + i]) || fabs(r->v[VR_X + i]) > 1e6) return fmi2Error;
  return fmi2OK;
}
EXPORT fmi2Status fmi2CancelStep(fmi2Component c) { (void)c; return fmi2Error; }
