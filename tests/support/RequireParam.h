#pragma once
// A registry entry a test relies on: throws (failing the test) if it is gone.
#include <stdexcept>
#include <string>

#include "params/ParamRegistry.h"

namespace crawlsim::test {

inline const ParamSpec& requireParam(const char* group, const char* name) {
  const ParamSpec* s = findParam(group, name);
  if (!s) throw std::logic_error(std::string("no parameter ") + group + "." + name);
  return *s;
}

}  // namespace crawlsim::test
