/* Test scaffolding only, never packed: Wine 8 (Debian 12's) has no bcryptprimitives.dll, whose
 * ProcessPrng the Rust standard library of Windows builds imports (Windows 10 and later have
 * it). Built beside ghv.exe by scripts/test, it answers from BCryptGenRandom, which Wine has. */
#include <windows.h>
#include <bcrypt.h>

BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T len) {
    return BCryptGenRandom(NULL, data, (ULONG)len, BCRYPT_USE_SYSTEM_PREFERRED_RNG) == 0;
}
