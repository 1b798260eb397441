// A client for Monado's remote driver (P_OVERRIDE_ACTIVE_CONFIG=remote): it
// connects to 127.0.0.1:4242 and writes fixed-size `struct r_remote_data`
// packets (Monado 25.0.0, src/xrt/drivers/remote/r_interface.h), which
// replace the HMD's and both controllers' state as a whole. The layout is
// mirrored here (the Monado headers need its whole include tree); the
// static_asserts pin the sizes that header documents.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>
#include <cstring>

namespace thinvol::test {

struct RemoteQuat {
  float x = 0, y = 0, z = 0, w = 1;
};
struct RemoteVec3 {
  float x = 0, y = 0, z = 0;
};
struct RemotePose {
  RemoteQuat orientation;
  RemoteVec3 position;
};
struct RemoteFov {
  float left = -0.7f, right = 0.7f, up = 0.7f, down = -0.7f;
};

struct RemoteController {
  RemotePose pose;
  RemoteVec3 linearVelocity, angularVelocity;
  float handCurl[5] = {};
  float trigger = 0, squeeze = 0, squeezeForce = 0;
  float thumbstick[2] = {};
  float trackpadForce = 0;
  float trackpad[2] = {};
  bool handTrackingActive = false, active = true;
  bool systemClick = false, systemTouch = false, aClick = false, aTouch = false, bClick = false,
       bTouch = false, triggerClick = false, triggerTouch = false, thumbstickClick = false,
       thumbstickTouch = false, trackpadTouch = false, pad0 = false, pad1 = false, pad2 = false;
};
static_assert(sizeof(RemoteController) == 120, "r_remote_controller_data is 120 bytes");

struct RemoteHead {
  struct View {
    RemoteFov fov;
    RemotePose pose;
    std::uint32_t pad = 0;
  } views[2];
  RemotePose center;
  bool perViewDataValid = false, pad0 = false, pad1 = false, pad2 = false;
};
static_assert(sizeof(RemoteHead) == 128, "r_head_data is 128 bytes");

struct RemoteData {
  std::uint64_t header = 0;
  RemoteHead head;
  RemoteController left, right;
  RemoteData() { std::memcpy(&header, "mndrmt3\0", 8); }
};
static_assert(sizeof(RemoteData) == 376, "r_remote_data is 376 bytes");

class RemoteClient {
 public:
  ~RemoteClient() {
    if (fd_ >= 0) ::close(fd_);
  }
  // One attempt; the app's runtime opens the port during xrCreateInstance.
  bool connect(std::uint16_t port = 4242) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    if (fd_ < 0) return false;
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(port);
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
      ::close(fd_);
      fd_ = -1;
      return false;
    }
    int one = 1;
    ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    return true;
  }
  bool send(const RemoteData& d) {
    const auto* p = reinterpret_cast<const char*>(&d);
    std::size_t done = 0;
    while (done < sizeof d) {
      ssize_t n = ::send(fd_, p + done, sizeof d - done, MSG_NOSIGNAL);
      if (n <= 0) return false;
      done += std::size_t(n);
    }
    return true;
  }

 private:
  int fd_ = -1;
};

}  // namespace thinvol::test
