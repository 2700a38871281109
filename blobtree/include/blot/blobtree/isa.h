// The instruction sets that the field evaluator's batch kernels are built for. The binary is
// portable (baseline x86-64, SSE2); the kernels also exist compiled for AVX2 + FMA and for
// AVX-512, and the best one the CPU supports is used, unless BLOT_ISA=sse2|avx2|avx512 in the
// environment picks one (an ISA the CPU lacks falls back to the best it has, with a note on
// stderr). Results agree across ISAs within float rounding (FMA contracts some steps).
#pragma once

#include <string>
#include <vector>

namespace blot::blobtree {

enum class Isa { Sse2, Avx2, Avx512 };

const char* isaName(Isa isa);
// The ISAs this CPU runs, from the baseline up.
std::vector<Isa> supportedIsas();
// The ISA in use; chosen on first use.
Isa activeIsa();
// Uses `isa` from now on (tests run every variant); throws blot::Error if the CPU lacks it.
void setActiveIsa(Isa isa);

}  // namespace blot::blobtree
