/* Memcheck driver: N cycles of instantiate -> setup -> init -> steps -> get/serialise/
 * deserialise/set FMU state -> free, on one unpacked FMU, through the FMI 2.0 C API.
 * Usage: driver <unpacked-fmu-dir> <modelIdentifier> <guid> <cycles>. Exit 0 when every
 * call answered fmi2OK and the restored outputs equal the saved ones. */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *C;
typedef struct {
    void (*logger)(void *, const char *, int, const char *, const char *, ...);
    void *(*alloc)(size_t, size_t);
    void (*free)(void *);
    void (*step_finished)(void *, int);
    void *env;
} Callbacks;

static void logger(void *env, const char *name, int status, const char *cat, const char *fmt, ...) {
    (void)env; (void)name; (void)status; (void)cat; (void)fmt;
}

#define SYM(R, n, ...) R (*n)(__VA_ARGS__) = (R (*)(__VA_ARGS__))dlsym(lib, #n); if (!n) { fprintf(stderr, "missing %s\n", #n); return 2; }
#define OK(x) do { int s_ = (x); if (s_ != 0) { fprintf(stderr, "cycle %d: %s -> %d\n", k, #x, s_); return 1; } } while (0)

int main(int argc, char **argv) {
    if (argc != 5) { fprintf(stderr, "usage: driver DIR ID GUID CYCLES\n"); return 2; }
    char so[4096], res[4096];
    snprintf(so, sizeof so, "%s/binaries/linux64/%s.so", argv[1], argv[2]);
    snprintf(res, sizeof res, "file://%s/resources", argv[1]);
    int cycles = atoi(argv[4]);
    void *lib = dlopen(so, RTLD_NOW);
    if (!lib) { fprintf(stderr, "%s\n", dlerror()); return 2; }
    SYM(C, fmi2Instantiate, const char *, int, const char *, const char *, const Callbacks *, int, int)
    SYM(void, fmi2FreeInstance, C)
    SYM(int, fmi2SetupExperiment, C, int, double, double, int, double)
    SYM(int, fmi2EnterInitializationMode, C)
    SYM(int, fmi2ExitInitializationMode, C)
    SYM(int, fmi2Terminate, C)
    SYM(int, fmi2DoStep, C, double, double, int)
    SYM(int, fmi2GetReal, C, const unsigned *, size_t, double *)
    SYM(int, fmi2SetReal, C, const unsigned *, size_t, const double *)
    SYM(int, fmi2GetFMUstate, C, void **)
    SYM(int, fmi2SetFMUstate, C, void *)
    SYM(int, fmi2FreeFMUstate, C, void **)
    SYM(int, fmi2SerializedFMUstateSize, C, void *, size_t *)
    SYM(int, fmi2SerializeFMUstate, C, void *, char *, size_t)
    SYM(int, fmi2DeSerializeFMUstate, C, const char *, size_t, void **)
    Callbacks cb = {logger, calloc, free, NULL, NULL};
    /* value references 0..2 are V, u, w in both FMUs; 9..11 are Fy, Fz, Ftheta (Section)
     * and 12..14 (Forces): read the first 12 Reals, present in both */
    unsigned w = 2, all[12];
    for (unsigned i = 0; i < 12; i++) all[i] = i;
    for (int k = 0; k < cycles; k++) {
        C c = fmi2Instantiate("memcheck", 1, argv[3], res, &cb, 0, 0);
        if (!c) { fprintf(stderr, "cycle %d: instantiate failed\n", k); return 1; }
        OK(fmi2SetupExperiment(c, 0, 0.0, 0.0, 1, 1.0));
        OK(fmi2EnterInitializationMode(c));
        OK(fmi2ExitInitializationMode(c));
        double t = 0.0, h = 0.01, gust = 0.1 * (k % 7);
        for (int i = 0; i < 10; i++, t += h) {
            OK(fmi2SetReal(c, &w, 1, &gust));
            OK(fmi2DoStep(c, t, h, 1));
        }
        void *state = NULL, *back = NULL;
        size_t size = 0;
        double saved[12], restored[12];
        OK(fmi2GetFMUstate(c, &state));
        OK(fmi2GetReal(c, all, 12, saved));
        OK(fmi2SerializedFMUstateSize(c, state, &size));
        char *bytes = malloc(size);
        OK(fmi2SerializeFMUstate(c, state, bytes, size));
        OK(fmi2DoStep(c, t, h, 1));
        OK(fmi2DeSerializeFMUstate(c, bytes, size, &back));
        free(bytes);
        OK(fmi2SetFMUstate(c, back));
        OK(fmi2GetReal(c, all, 12, restored));
        if (memcmp(saved, restored, sizeof saved) != 0) {
            fprintf(stderr, "cycle %d: restored outputs differ\n", k);
            return 1;
        }
        OK(fmi2FreeFMUstate(c, &state));
        if (k % 2) OK(fmi2FreeFMUstate(c, &back)); /* else: freed with the instance */
        OK(fmi2Terminate(c));
        fmi2FreeInstance(c);
    }
    printf("%d cycles OK\n", cycles);
    return 0;
}
