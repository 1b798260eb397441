#include "scene/Check.hpp"

namespace thinvol {

void throwCheckFailure(const char* expr, const std::string& msg, const char* file, int line) {
  std::string text =
      std::string("CHECK(") + expr + ") failed at " + file + ":" + std::to_string(line);
  if (!msg.empty()) text += ": " + msg;
  throw InternalError(text);
}

}  // namespace thinvol
