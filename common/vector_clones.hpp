#pragma once
// MMT_VECTOR_CLONES: put on the declaration of a hot, vectorisable loop's function. GCC then compiles it twice —
// for the x86-64 baseline (SSE2, 4 floats a vector) and for x86-64-v3 (AVX2 and FMA, 8 floats) — and picks one
// at load time from the CPU, so the binary still runs anywhere while a recent CPU runs the wide loop. Results may
// differ in the last bits between the two (FMA contraction); on one machine they are always the same.
// Elsewhere (another compiler or architecture) it is nothing.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define MMT_VECTOR_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define MMT_VECTOR_CLONES
#endif
