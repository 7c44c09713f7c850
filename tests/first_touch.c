/* Which pages of a shipped library the first fmi2Instantiate + fmi2FreeInstance and
 * fmi3InstantiateCoSimulation + fmi3FreeInstance after a load touch, found exactly: after
 * dlopen every read-only and executable page of the library is made inaccessible, and each
 * first touch traps once (SIGSEGV), is recorded and the page is given back its protection.
 * Independent of the kernel's fault-around and of timing (tests/test_binaries.py).
 *
 * Usage: first_touch <library> <fmi2 guid> <fmi3 instantiation token>
 * Prints "segment r|x <first> <end>" for each read-only / executable segment, then
 * "touched r|x <page>" for each page touched; offsets from the library's load address. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <link.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>

typedef struct {
    void (*logger)(void *, const char *, int, const char *, const char *, ...);
    void *(*allocate)(size_t, size_t);
    void (*release)(void *);
    void (*step_finished)(void *, int);
    void *environment;
} callbacks;

static void log_fmi2(void *e, const char *n, int s, const char *c, const char *m, ...) {}
static void log_fmi3(void *e, int s, const char *c, const char *m) {}

static struct { uintptr_t first, end; int prot; } segments[16];
static int n_segments;
static uintptr_t base;
static const char *library;
static struct { uintptr_t page; int executable; } touched[4096];
static int n_touched;

static int find_segments(struct dl_phdr_info *info, size_t size, void *data) {
    if (strcmp(info->dlpi_name, library) != 0) return 0;
    base = info->dlpi_addr;
    for (int k = 0; k < info->dlpi_phnum && n_segments < 16; k++) {
        const ElfW(Phdr) *p = &info->dlpi_phdr[k];
        if (p->p_type != PT_LOAD || (p->p_flags & PF_W)) continue;
        segments[n_segments].first = (base + p->p_vaddr) & ~(uintptr_t)0xfff;
        segments[n_segments].end = (base + p->p_vaddr + p->p_memsz + 0xfff) & ~(uintptr_t)0xfff;
        segments[n_segments].prot = PROT_READ | ((p->p_flags & PF_X) ? PROT_EXEC : 0);
        n_segments++;
    }
    return 1;
}

static void on_fault(int sig, siginfo_t *info, void *context) {
    uintptr_t at = (uintptr_t)info->si_addr;
    for (int k = 0; k < n_segments; k++) {
        if (at >= segments[k].first && at < segments[k].end && n_touched < 4096) {
            uintptr_t page = at & ~(uintptr_t)0xfff;
            touched[n_touched].page = page - base;
            touched[n_touched].executable = (segments[k].prot & PROT_EXEC) != 0;
            n_touched++;
            mprotect((void *)page, 4096, segments[k].prot);
            return;
        }
    }
    signal(SIGSEGV, SIG_DFL); /* a fault of something else: crash as it would */
}

static void protect(int none) {
    for (int k = 0; k < n_segments; k++)
        mprotect((void *)segments[k].first, segments[k].end - segments[k].first,
                 none ? PROT_NONE : segments[k].prot);
}

int main(int argc, char **argv) {
    if (argc != 4) {
        fprintf(stderr, "usage: first_touch <library> <guid> <instantiation token>\n");
        return 2;
    }
    library = argv[1];
    void *lib = dlopen(library, RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "%s\n", dlerror()); return 1; }
    void *(*instantiate2)(const char *, int, const char *, const char *, const callbacks *, int, int) =
        (void *(*)(const char *, int, const char *, const char *, const callbacks *, int, int))dlsym(lib, "fmi2Instantiate");
    void (*free2)(void *) = (void (*)(void *))dlsym(lib, "fmi2FreeInstance");
    void *(*instantiate3)(const char *, const char *, const char *, int, int, int, int,
                          const unsigned *, size_t, void *, void *, void *) =
        (void *(*)(const char *, const char *, const char *, int, int, int, int,
                   const unsigned *, size_t, void *, void *, void *))dlsym(lib, "fmi3InstantiateCoSimulation");
    void (*free3)(void *) = (void (*)(void *))dlsym(lib, "fmi3FreeInstance");
    if (!instantiate2 || !free2 || !instantiate3 || !free3) { fprintf(stderr, "missing export\n"); return 1; }
    dl_iterate_phdr(find_segments, NULL);
    if (n_segments == 0) { fprintf(stderr, "no segments found for %s\n", library); return 1; }
    callbacks cb = {log_fmi2, calloc, free, NULL, NULL};
    struct sigaction action;
    memset(&action, 0, sizeof action);
    action.sa_sigaction = on_fault;
    action.sa_flags = SA_SIGINFO;
    sigaction(SIGSEGV, &action, NULL);

    protect(1);
    void *c2 = instantiate2("first_touch", 1, argv[2], "file:///tmp/", &cb, 0, 0);
    if (c2) free2(c2);
    void *c3 = instantiate3("first_touch", argv[3], "/tmp/", 0, 0, 0, 0, NULL, 0, NULL, (void *)log_fmi3, NULL);
    if (c3) free3(c3);
    protect(0);

    if (!c2 || !c3) { fprintf(stderr, "instantiation refused (fmi2 %p, fmi3 %p)\n", c2, c3); return 1; }
    for (int k = 0; k < n_segments; k++)
        printf("segment %s %lx %lx\n", (segments[k].prot & PROT_EXEC) ? "x" : "r",
               (unsigned long)(segments[k].first - base), (unsigned long)(segments[k].end - base));
    for (int k = 0; k < n_touched; k++)
        printf("touched %s %lx\n", touched[k].executable ? "x" : "r", (unsigned long)touched[k].page);
    return 0;
}
