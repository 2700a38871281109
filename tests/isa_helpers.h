// Running a test body once with each instruction set the machine supports (isa.h).
#pragma once

#include <functional>
#include <string>

#include "blot/blobtree/isa.h"

namespace blot::test {

// body(" [name]") with each supported ISA active in turn; the one active before is restored.
inline void forEachIsa(const std::function<void(const std::string&)>& body) {
  const blobtree::Isa was = blobtree::activeIsa();
  for (blobtree::Isa isa : blobtree::supportedIsas()) {
    blobtree::setActiveIsa(isa);
    body(std::string(" [") + blobtree::isaName(isa) + "]");
  }
  blobtree::setActiveIsa(was);
}

}  // namespace blot::test
