// ByteStore: a read-only store of named byte objects, the storage under a
// chunked volume (OME-Zarr): a folder on disk or an HTTP(S) URL prefix.
// Keys are '/'-separated paths relative to the store's root (".zarray",
// "0/c/1/2/3"). Every object read is bounded by the request's maxBytes, so a
// hostile server or a corrupt file never makes us allocate more.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "scene/Result.hpp"

namespace thinvol {

// nullopt: the object does not exist (a missing file, HTTP 404/403 on a
// chunk): the caller decides whether that means "fill".
using Blob = std::optional<std::vector<std::byte>>;

struct ByteRequest {
  std::string key;
  // Whole object (offset 0, length kWhole), a range [offset, offset+length)
  // or, with suffix, the last `length` bytes (a shard's index).
  static constexpr std::uint64_t kWhole = std::numeric_limits<std::uint64_t>::max();
  std::uint64_t offset = 0;
  std::uint64_t length = kWhole;
  bool suffix = false;
  // An object (or range) longer than this is an error, not an allocation.
  std::uint64_t maxBytes = std::uint64_t(1) << 30;
};

class ByteStore {
 public:
  virtual ~ByteStore() = default;
  ByteStore() = default;
  ByteStore(const ByteStore&) = delete;
  ByteStore& operator=(const ByteStore&) = delete;

  // Answers every request; results in request order. Implementations may run
  // them in parallel (HTTP: many in flight). A range that reaches past the
  // end of an existing object is an error. Thread-safe.
  virtual std::vector<Result<Blob>> fetch(std::span<const ByteRequest> requests) = 0;

  // The file path or URL of key, for messages.
  virtual std::string describe(std::string_view key) const = 0;

  Result<Blob> fetchOne(const ByteRequest& request) {
    return std::move(fetch(std::span(&request, 1)).front());
  }
};

// The objects of a local folder (key = relative path).
std::unique_ptr<ByteStore> openFolderStore(const std::filesystem::path& root);

struct HttpOptions {
  int maxInFlight = 16;         // parallel requests
  int retries = 4;              // after the first try, for 5xx, timeouts, dropped connections
  double backoffSeconds = 0.2;  // first retry delay, doubled each time (with jitter)
  double connectTimeoutSeconds = 10.0;
  double timeoutSeconds = 60.0;  // a whole request
  double stallSeconds = 10.0;    // a request receiving < 1 byte/s this long fails (whole seconds)
};

// True for "http://..." and "https://...".
bool isHttpUrl(std::string_view text);

// The objects under an HTTP(S) URL prefix (key appended after a '/'), read
// with libcurl. 404 and 403 are "absent"; other 4xx are errors at once; 5xx,
// 408, 429, timeouts and dropped connections are retried with backoff, then
// an error.
Result<std::unique_ptr<ByteStore>> openHttpStore(std::string_view url,
                                                 const HttpOptions& options = {});

// A disk cache in front of a (remote) store: each answer (an object, a
// range or "absent") kept as a checked file in dir (created if needed),
// least recently used files removed past maxBytes. A damaged file is
// fetched again; a full disk only stops the caching. For stores whose
// objects do not change (published scans).
Result<std::unique_ptr<ByteStore>> openDiskCache(std::unique_ptr<ByteStore> inner,
                                                 const std::filesystem::path& dir,
                                                 std::uint64_t maxBytes);

}  // namespace thinvol
