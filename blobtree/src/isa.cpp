#include "blot/blobtree/isa.h"

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "blot/blobtree/error.h"

namespace blot::blobtree {

namespace {

bool cpuHas(Isa isa) {
  switch (isa) {
    case Isa::Sse2: return true;
    case Isa::Avx2: return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    case Isa::Avx512:
      return cpuHas(Isa::Avx2) && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
             __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq");
  }
  return false;
}

// The best supported ISA, or BLOT_ISA's when the CPU has it.
Isa initialIsa() {
  __builtin_cpu_init();
  Isa best = Isa::Sse2;
  for (Isa i : {Isa::Avx2, Isa::Avx512})
    if (cpuHas(i)) best = i;
  const char* env = std::getenv("BLOT_ISA");
  if (!env || !*env) return best;
  for (Isa i : {Isa::Sse2, Isa::Avx2, Isa::Avx512})
    if (std::strcmp(env, isaName(i)) == 0) {
      if (cpuHas(i)) return i;
      std::fprintf(stderr, "blot: BLOT_ISA=%s: this CPU lacks it; using %s\n", env, isaName(best));
      return best;
    }
  std::fprintf(stderr, "blot: BLOT_ISA=%s is not one of sse2, avx2, avx512; using %s\n", env, isaName(best));
  return best;
}

std::atomic<int>& current() {
  static std::atomic<int> isa{int(initialIsa())};
  return isa;
}

}  // namespace

const char* isaName(Isa isa) {
  switch (isa) {
    case Isa::Sse2: return "sse2";
    case Isa::Avx2: return "avx2";
    case Isa::Avx512: return "avx512";
  }
  return "?";
}

std::vector<Isa> supportedIsas() {
  __builtin_cpu_init();
  std::vector<Isa> out;
  for (Isa i : {Isa::Sse2, Isa::Avx2, Isa::Avx512})
    if (cpuHas(i)) out.push_back(i);
  return out;
}

Isa activeIsa() { return Isa(current().load(std::memory_order_relaxed)); }

void setActiveIsa(Isa isa) {
  __builtin_cpu_init();
  if (!cpuHas(isa)) throw Error(std::string("this CPU does not support ") + isaName(isa));
  current().store(int(isa), std::memory_order_relaxed);
}

}  // namespace blot::blobtree
