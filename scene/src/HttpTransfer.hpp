// HttpTransfer: one HTTP request of an HttpStore across its tries — what it
// asks for (Plan), what the responses say (headers, body), and the verdict on
// each try (done, retry, fail). Every body byte is counted against the
// request's bound before it is stored, so a server that ignores ranges or lies
// about lengths never makes us allocate more than maxBytes (plus the range
// when skipping to it). Private to scene; the curl multi loop is HttpStore's.
#pragma once

#include <curl/curl.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "scene/ByteStore.hpp"

namespace thinvol::http {

constexpr std::uint64_t kOpen = std::numeric_limits<std::uint64_t>::max();

bool startsWithNoCase(std::string_view text, std::string_view lowerPrefix);
// One line for a message: lower-case first letter, no trailing period.
std::string lowerLine(std::string text);

// What one request asks for, checked before anything is sent.
struct Plan {
  enum class Kind { Whole, Range, Open, Suffix, Probe } kind = Kind::Whole;
  std::uint64_t offset = 0, length = 0, maxBytes = 0;
  std::string range;  // CURLOPT_RANGE ("a-b", "a-", "-n"); empty: none
};

// A plan, or the error a request earns without being sent (a range longer
// than its maxBytes); where = the URL for messages.
Result<Plan> makePlan(const ByteRequest& request, const std::string& where);

struct Outcome {
  enum class Kind { Done, Retry, Fail } kind = Kind::Done;
  std::string what;  // Retry, Fail: one lower-case line
};

class Transfer {
 public:
  std::size_t index = 0;  // in the fetch() call
  Plan plan;
  std::string url;
  std::string where;  // the url without password or query, for messages
  int tries = 0;
  std::chrono::steady_clock::time_point notBefore{};  // a retry waits until then
  CURL* easy = nullptr;                               // while in flight

  // The current try; the header fields describe the latest response (a
  // redirect or an interim response starts a new one).
  long status = 0;
  bool headersDone = false;
  std::optional<std::uint64_t> contentLength;
  std::string contentRange;
  enum class Sink { Discard, Slice, Tail } sink = Sink::Discard;
  std::uint64_t received = 0;                             // body bytes of this response
  std::uint64_t keepFrom = 0, keepTo = 0, keepLimit = 0;  // Slice: body bytes [from, to)
  bool complete = false;                                  // stopped early with the slice in hand
  bool stopped = false;                                   // we aborted the transfer on purpose
  std::optional<std::string> fatal;                       // an error no retry can fix
  std::vector<std::byte> body;
  char errorBuffer[CURL_ERROR_SIZE] = {};

  // Resets the per-try state before the try starts.
  void newTry();

  // The verdict once libcurl reports the try done with rc; on Done, blob
  // holds the answer (nullopt: absent).
  Outcome judge(CURLcode rc, double stallSeconds, Blob& blob);

  // CURLOPT_HEADERFUNCTION / CURLOPT_WRITEFUNCTION with this as user data.
  static std::size_t onHeaderData(char* data, std::size_t size, std::size_t n, void* self);
  static std::size_t onBodyData(char* data, std::size_t size, std::size_t n, void* self);

 private:
  void newResponse();
  bool fail(std::string what);
  void keep(std::uint64_t from, std::uint64_t to, std::uint64_t limit);
  std::optional<std::string> checkPartial(std::string_view contentRange, std::uint64_t& n) const;
  bool onHeaders();
  void onHeaderLine(std::string_view line);
  bool onBody(const char* data, std::size_t n);
  Outcome classify(CURLcode rc, double stallSeconds) const;
};

}  // namespace thinvol::http
