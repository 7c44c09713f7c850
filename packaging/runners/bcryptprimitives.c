/* Stand-in for Windows' bcryptprimitives.dll, for running our DLLs under Wine 8 only.
 *
 * Rust's standard library gets its random seeds from ProcessPrng (bcryptprimitives.dll,
 * Windows 10 and later); Wine 8 does not export it, so a DLL built by Rust fails to load
 * there. This shim forwards to RtlGenRandom (advapi32's SystemFunction036), which Wine has.
 * It is used by packaging's instantiation check and by the tests; it never goes into an FMU. */
#include <windows.h>

BOOLEAN WINAPI SystemFunction036(PVOID buffer, ULONG length);

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T length)
{
    while (length > 0) {
        ULONG chunk = length > 0x10000000 ? 0x10000000 : (ULONG)length;
        if (!SystemFunction036(data, chunk))
            return FALSE;
        data += chunk;
        length -= chunk;
    }
    return TRUE;
}
