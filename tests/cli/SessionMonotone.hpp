// The kill tests' check (desktop and XR): after a SIGKILL the session folder
// loads, and with a tool that only grows the lengths ("both +") every
// vertex's front and back are at least what the previous round loaded —
// the last or the previous save, never a mix or a step back.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <vector>

#include "interaction/Session.hpp"

namespace thinvol::test {

struct SessionMonotone {
  std::vector<double> front, back;
  int grown = 0;        // rounds whose lengths grew since the previous one
  int insideSave = 0;   // rounds that found a save in progress (.tmp files)

  // One round's check; false (with a failure recorded) when it does not hold.
  bool check(const std::filesystem::path& session) {
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(session, ec))
      if (e.path().filename().string().rfind(".", 0) == 0) {
        ++insideSave;
        break;
      }
    auto data = interaction::loadSession(session);
    EXPECT_TRUE(data.ok()) << (data.ok() ? "" : data.error().message());
    if (!data.ok()) return false;
    if (!front.empty()) {
      EXPECT_EQ(data->front.size(), front.size());
      if (data->front.size() != front.size()) return false;
      bool grew = false;
      for (std::size_t v = 0; v < front.size(); ++v) {
        if (data->front[v] < front[v] || data->back[v] < back[v]) {
          ADD_FAILURE() << "vertex " << v << ": a step back";
          return false;
        }
        grew = grew || data->front[v] > front[v];
      }
      grown += grew ? 1 : 0;
    }
    front = data->front;
    back = data->back;
    return true;
  }
};

}  // namespace thinvol::test
