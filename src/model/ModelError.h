#pragma once
// A model file that cannot be used (Lua model table or URDF): the message names the file,
// the line where known, and the field or element.
#include <stdexcept>

namespace crawlsim {

class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace crawlsim
