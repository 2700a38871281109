// Run-time dispatch of a kernel to the build of it for the active instruction set (isa.h),
// as Embree does with its per-ISA kernels: `runFor<Body>(isa, args...)` calls
// `Body::run(args...)` from a wrapper compiled for that ISA. Each wrapper inlines the whole
// body (flatten), so its loops are compiled and vectorised for the ISA; what the body calls
// out of line keeps the default target, so no copy built for a wider ISA can reach a CPU
// without it. Translation units using this are built without floating-point contraction, so
// every ISA gives the same bits.
#pragma once

#include <utility>

#include "blot/blobtree/isa.h"

namespace blot::blobtree::detail {

template <class Body, class... A>
__attribute__((flatten)) void runForSse2(A&&... a) {
  Body::run(std::forward<A>(a)...);
}
template <class Body, class... A>
__attribute__((target("avx2,fma"), flatten)) void runForAvx2(A&&... a) {
  Body::run(std::forward<A>(a)...);
}
template <class Body, class... A>
__attribute__((target("avx512f,avx512vl,avx512bw,avx512dq,avx2,fma"), flatten)) void runForAvx512(A&&... a) {
  Body::run(std::forward<A>(a)...);
}

template <class Body, class... A>
void runFor(Isa isa, A&&... a) {
  switch (isa) {
    case Isa::Avx512: runForAvx512<Body>(std::forward<A>(a)...); break;
    case Isa::Avx2: runForAvx2<Body>(std::forward<A>(a)...); break;
    default: runForSse2<Body>(std::forward<A>(a)...); break;
  }
}

}  // namespace blot::blobtree::detail
