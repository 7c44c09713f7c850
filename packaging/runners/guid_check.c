/* guid_check <library> <guid>...: exit 0 if fmi2Instantiate of the library accepts every
 * GUID (each the GUID of one model description the library carries), else 1.
 * Packaging builds it for a platform it cannot load natively and runs it there under Wine
 * (win64) or qemu-user (aarch64 Linux): the counterpart of its native GUID check. */
#include <stdio.h>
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

typedef void (*Logger)(void *, const char *, int, const char *, const char *, ...);
typedef struct {
    Logger logger;
    void *(*allocate)(size_t, size_t);
    void (*free)(void *);
    void (*step_finished)(void *, int);
    void *environment;
} Callbacks;
typedef void *(*Instantiate)(const char *, int, const char *, const char *, const Callbacks *,
                             int, int);
typedef void (*FreeInstance)(void *);

static void logger(void *env, const char *name, int status, const char *category,
                   const char *message, ...)
{
    (void)env;
    fprintf(stderr, "  [%s] %s status %d: %s\n", name, category, status, message);
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: guid_check library guid...\n");
        return 2;
    }
    void *lib = OPEN(argv[1]);
    if (!lib) {
        fprintf(stderr, "cannot load %s\n", argv[1]);
        return 1;
    }
    Instantiate instantiate = (Instantiate)SYMBOL(lib, "fmi2Instantiate");
    FreeInstance free_instance = (FreeInstance)SYMBOL(lib, "fmi2FreeInstance");
    if (!instantiate || !free_instance) {
        fprintf(stderr, "%s lacks fmi2Instantiate/fmi2FreeInstance\n", argv[1]);
        return 1;
    }
    Callbacks callbacks = {logger, NULL, NULL, NULL, NULL};
    int refused = 0;
    for (int i = 2; i < argc; i++) {
        void *c = instantiate("packaging-check", 1, argv[i], NULL, &callbacks, 0, 0);
        if (c) {
            free_instance(c);
        } else {
            fprintf(stderr, "%s refuses GUID %s\n", argv[1], argv[i]);
            refused = 1;
        }
    }
    CLOSE(lib);
    return refused;
}
