/* instantiate_check <library> fmi2:<guid>... fmi3:<instantiationToken>...
 * Exit 0 if the library accepts every identity: fmi2Instantiate (Co-Simulation) with each
 * GUID and fmi3InstantiateCoSimulation with each instantiation token, each the identity of
 * one model description the library carries; else 1 (what was refused goes to stderr).
 * Packaging builds it for a platform it cannot load natively and runs it there under Wine
 * (win64) or qemu-user (aarch64 Linux): the counterpart of its native checks. */
#include <stdio.h>
#include <string.h>
#ifdef _WIN32
#include <windows.h>
#define OPEN(path) ((void *)LoadLibraryExA(path, NULL, LOAD_WITH_ALTERED_SEARCH_PATH))
#define SYMBOL(lib, name) ((void *)GetProcAddress((HMODULE)lib, name))
#define CLOSE(lib) FreeLibrary((HMODULE)lib)
#else
#include <dlfcn.h>
#define OPEN(path) dlopen(path, RTLD_NOW | RTLD_LOCAL)
#define SYMBOL(lib, name) dlsym(lib, name)
#define CLOSE(lib) dlclose(lib)
#endif

/* FMI 2.0 (fmi2FunctionTypes.h) */
typedef void (*Logger2)(void *, const char *, int, const char *, const char *, ...);
typedef struct {
    Logger2 logger;
    void *(*allocate)(size_t, size_t);
    void (*free)(void *);
    void (*step_finished)(void *, int);
    void *environment;
} Callbacks2;
typedef void *(*Instantiate2)(const char *, int, const char *, const char *, const Callbacks2 *,
                              int, int);
/* FMI 3.0 (fmi3FunctionTypes.h): instanceName, instantiationToken, resourcePath, visible,
 * loggingOn, eventModeUsed, earlyReturnAllowed, requiredIntermediateVariables, nRequired,
 * instanceEnvironment, logMessage, intermediateUpdate. fmi3Boolean is a C bool. */
typedef void (*Logger3)(void *, int, const char *, const char *);
typedef void *(*Instantiate3)(const char *, const char *, const char *, _Bool, _Bool, _Bool,
                              _Bool, const unsigned int *, size_t, void *, Logger3, void *);
typedef void (*FreeInstance)(void *);

static void logger2(void *env, const char *name, int status, const char *category,
                    const char *message, ...)
{
    (void)env;
    fprintf(stderr, "  [%s] %s status %d: %s\n", name, category, status, message);
}

static void logger3(void *env, int status, const char *category, const char *message)
{
    (void)env;
    fprintf(stderr, "  [fmi3] %s status %d: %s\n", category, status, message);
}

static void *symbol(void *lib, const char *library, const char *name)
{
    void *f = SYMBOL(lib, name);
    if (!f)
        fprintf(stderr, "%s lacks %s\n", library, name);
    return f;
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: instantiate_check library fmi2:guid... fmi3:token...\n");
        return 2;
    }
    const char *library = argv[1];
    void *lib = OPEN(library);
    if (!lib) {
        fprintf(stderr, "cannot load %s\n", library);
        return 1;
    }
    Instantiate2 instantiate2 = (Instantiate2)symbol(lib, library, "fmi2Instantiate");
    FreeInstance free2 = (FreeInstance)symbol(lib, library, "fmi2FreeInstance");
    Instantiate3 instantiate3 =
        (Instantiate3)symbol(lib, library, "fmi3InstantiateCoSimulation");
    FreeInstance free3 = (FreeInstance)symbol(lib, library, "fmi3FreeInstance");
    if (!instantiate2 || !free2 || !instantiate3 || !free3)
        return 1;
    Callbacks2 callbacks = {logger2, NULL, NULL, NULL, NULL};
    int refused = 0;
    for (int i = 2; i < argc; i++) {
        const char *arg = argv[i];
        void *c = NULL;
        if (strncmp(arg, "fmi2:", 5) == 0) {
            c = instantiate2("packaging-check", 1, arg + 5, NULL, &callbacks, 0, 0);
            if (c)
                free2(c);
        } else if (strncmp(arg, "fmi3:", 5) == 0) {
            c = instantiate3("packaging-check", arg + 5, NULL, 0, 0, 0, 0, NULL, 0, NULL,
                             logger3, NULL);
            if (c)
                free3(c);
        } else {
            fprintf(stderr, "argument %s is neither fmi2:<guid> nor fmi3:<token>\n", arg);
            return 2;
        }
        if (!c) {
            fprintf(stderr, "%s refuses %s\n", library, arg);
            refused = 1;
        }
    }
    CLOSE(lib);
    return refused;
}
