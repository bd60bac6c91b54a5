// OMNIGUIDE_HOT_PATH marks a function on a frame's hot path: the renderer's loop and the
// scene's ray queries. With GCC on x86-64 Linux such a function is compiled twice, for AVX2 and
// for the x86-64 baseline, and the loader picks the one the machine runs (an ifunc); what it
// calls from its own source file is inlined into it (flatten). Neither copy uses FMA, so both
// do the same IEEE single- and double-precision steps and give the same results, to the bit,
// on any machine. Elsewhere (Clang, other targets) it is an ordinary function.
#pragma once

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define OMNIGUIDE_HOT_PATH __attribute__((flatten, target_clones("avx2", "default")))
#else
#define OMNIGUIDE_HOT_PATH
#endif
