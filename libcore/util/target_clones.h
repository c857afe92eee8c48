// Functions built twice — for a CPU feature and for any x86-64 — with the clone chosen when the
// program starts (GCC's target_clones, an ifunc): the per-pixel and per-particle loops run
// wider where the CPU can, and the library still runs on the x86-64 baseline. Elsewhere (other
// architectures, other compilers) the attribute is left out and the function is built once.
#pragma once

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define MOCAP_TARGET_CLONES(feature) __attribute__((target_clones(feature, "default")))
#else
#define MOCAP_TARGET_CLONES(feature)
#endif
