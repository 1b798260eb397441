// CHECK: assertions for programming errors, on in release builds too (like
// hello_xr's check.h and Filament's Panic.h). They throw InternalError with the
// expression and file:line; main() catches it once and prints one line.
#pragma once

#include <stdexcept>
#include <string>

namespace thinvol {

class InternalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

[[noreturn]] void throwCheckFailure(const char* expr, const std::string& msg, const char* file,
                                    int line);

}  // namespace thinvol

#define CHECK(expr) \
  ((expr) ? void(0) : ::thinvol::throwCheckFailure(#expr, std::string(), __FILE__, __LINE__))
#define CHECK_MSG(expr, msg) \
  ((expr) ? void(0) : ::thinvol::throwCheckFailure(#expr, (msg), __FILE__, __LINE__))
