#include "HttpTransfer.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>

namespace thinvol::http {

namespace {

// The body of an error response (404, 500) is read and dropped so the
// connection stays reusable, up to this much; beyond, the connection is closed.
constexpr std::uint64_t kErrorBodyLimit = 64 * 1024;

std::uint64_t satAdd(std::uint64_t a, std::uint64_t b) {
  return a > kOpen - b ? kOpen : a + b;
}

std::optional<std::uint64_t> parseU64(std::string_view s) {
  if (s.empty() || s.size() > 19) return std::nullopt;
  std::uint64_t v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return std::nullopt;
    v = v * 10 + std::uint64_t(c - '0');
  }
  return v;
}

std::string trim(std::string_view s) {
  auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  while (!s.empty() && blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && blank(s.back())) s.remove_suffix(1);
  return std::string(s);
}

// "bytes a-b/total" or "bytes a-b/*" (RFC 9110 14.4); "bytes */total" on 416.
struct ContentRange {
  std::uint64_t first = 0, last = 0;
  std::optional<std::uint64_t> total;
  bool unsatisfied = false;
};

std::optional<ContentRange> parseContentRange(std::string_view v) {
  if (!startsWithNoCase(v, "bytes ")) return std::nullopt;
  v.remove_prefix(6);
  std::size_t slash = v.find('/');
  if (slash == std::string_view::npos) return std::nullopt;
  ContentRange cr;
  std::string_view total = v.substr(slash + 1), span = v.substr(0, slash);
  if (total != "*") {
    cr.total = parseU64(total);
    if (!cr.total) return std::nullopt;
  }
  if (span == "*") {
    cr.unsatisfied = true;
    return cr;
  }
  std::size_t dash = span.find('-');
  if (dash == std::string_view::npos) return std::nullopt;
  auto first = parseU64(span.substr(0, dash)), last = parseU64(span.substr(dash + 1));
  if (!first || !last || *last < *first || (cr.total && *last >= *cr.total)) return std::nullopt;
  cr.first = *first;
  cr.last = *last;
  return cr;
}

std::string tooLarge(std::uint64_t maxBytes) {
  return "object larger than " + std::to_string(maxBytes) + " bytes";
}

std::string ignoredRange(std::uint64_t maxBytes) {
  return tooLarge(maxBytes) + " (the server ignored the range request)";
}

std::string pastEnd(const Plan& p, std::optional<std::uint64_t> size) {
  std::string what;
  if (p.kind == Plan::Kind::Suffix)
    what = "suffix of " + std::to_string(p.length) + " bytes";
  else if (p.kind == Plan::Kind::Range)
    what = "range [" + std::to_string(p.offset) + ", " + std::to_string(p.offset + p.length) + ")";
  else
    what = "range starting at " + std::to_string(p.offset);
  what += " reaches past the end of the object";
  if (size) what += " (" + std::to_string(*size) + " bytes)";
  return what;
}

}  // namespace

bool startsWithNoCase(std::string_view text, std::string_view lowerPrefix) {
  if (text.size() < lowerPrefix.size()) return false;
  for (std::size_t i = 0; i < lowerPrefix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(text[i])) != lowerPrefix[i]) return false;
  return true;
}

std::string lowerLine(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '.' || s.back() == ' ')) s.pop_back();
  std::replace(s.begin(), s.end(), '\n', ' ');
  if (!s.empty()) s[0] = char(std::tolower(static_cast<unsigned char>(s[0])));
  return s;
}

Result<Plan> makePlan(const ByteRequest& r, const std::string& where) {
  Plan p;
  p.offset = r.offset;
  p.length = r.length;
  p.maxBytes = r.maxBytes;
  if (r.suffix) {
    if (r.length == ByteRequest::kWhole)
      return Error{ErrorCode::Internal, where, "suffix without a length"};
    p.kind = r.length == 0 ? Plan::Kind::Probe : Plan::Kind::Suffix;
    p.offset = 0;
    if (r.length != 0) p.range = "-" + std::to_string(r.length);
  } else if (r.length == ByteRequest::kWhole) {
    p.kind = r.offset == 0 ? Plan::Kind::Whole : Plan::Kind::Open;
    if (r.offset != 0) p.range = std::to_string(r.offset) + "-";
  } else if (r.length == 0) {
    p.kind = Plan::Kind::Probe;  // a HEAD request: does it exist, is it long enough
  } else {
    if (r.offset > kOpen - r.length)
      return Error{ErrorCode::Internal, where, "range end overflows 64 bits"};
    p.kind = Plan::Kind::Range;
    p.range = std::to_string(r.offset) + "-" + std::to_string(r.offset + r.length - 1);
  }
  if ((p.kind == Plan::Kind::Range || p.kind == Plan::Kind::Suffix) && r.length > r.maxBytes)
    return ioError(where, "range of " + std::to_string(r.length) +
                              " bytes larger than the limit of " + std::to_string(r.maxBytes) +
                              " bytes");
  return p;
}

void Transfer::newResponse() {
  status = 0;
  headersDone = false;
  contentLength.reset();
  contentRange.clear();
  sink = Sink::Discard;
  received = 0;
  body.clear();
}

void Transfer::newTry() {
  newResponse();
  complete = stopped = false;
  fatal.reset();
  errorBuffer[0] = '\0';
}

bool Transfer::fail(std::string what) {
  fatal = std::move(what);
  stopped = true;
  return false;
}

void Transfer::keep(std::uint64_t from, std::uint64_t to, std::uint64_t limit) {
  sink = Sink::Slice;
  keepFrom = from;
  keepTo = to;
  keepLimit = limit;
  std::uint64_t expect = 0;
  if (to != kOpen)
    expect = to - from;
  else if (contentLength && *contentLength > from)
    expect = *contentLength - from;
  body.reserve(std::size_t(std::min(expect, limit)));
}

// A 206 must carry exactly the bytes asked for; nullopt when it does.
std::optional<std::string> Transfer::checkPartial(std::string_view header, std::uint64_t& n) const {
  auto cr = parseContentRange(header);
  if (!cr || cr->unsatisfied) return "http 206 without a valid content-range";
  const Plan& p = plan;
  n = cr->last - cr->first + 1;
  std::string mismatch = "server sent bytes " + std::to_string(cr->first) + "-" +
                         std::to_string(cr->last) + " for range " + p.range;
  bool atEnd = cr->total && cr->last + 1 == *cr->total;
  switch (p.kind) {
    case Plan::Kind::Range:
      if (cr->first == p.offset && n == p.length) break;
      if (cr->first == p.offset && n < p.length && atEnd) return pastEnd(p, cr->total);
      return mismatch;
    case Plan::Kind::Open:
      if (cr->first == p.offset && (!cr->total || atEnd)) break;
      return mismatch;
    case Plan::Kind::Suffix:
      if (cr->total && !atEnd) return mismatch;
      if (n == p.length) break;
      // RFC 9110: a suffix longer than the object selects all of it.
      if (n < p.length && cr->first == 0 && cr->total) return pastEnd(p, cr->total);
      return mismatch;
    default:
      return "unexpected http 206 to a request without a range";
  }
  if (n > p.maxBytes) return tooLarge(p.maxBytes);
  if (contentLength && *contentLength != n) return "content-length does not match content-range";
  return std::nullopt;
}

// Decides where the body goes once the final response's headers are in;
// false aborts the transfer.
bool Transfer::onHeaders() {
  const Plan& p = plan;
  if (status < 200 || status >= 300 || p.kind == Plan::Kind::Probe) return true;
  const auto& cl = contentLength;
  if (status == 206) {
    std::uint64_t n = 0;
    if (auto bad = checkPartial(contentRange, n)) return fail(*bad);
    keep(0, n, n);
    return true;
  }
  if (status != 200) return fail("unexpected http " + std::to_string(status));
  // 200: the whole object, also when a range was asked for (a server or
  // proxy without range support): skip to the range, bounded.
  switch (p.kind) {
    case Plan::Kind::Whole:
      if (cl && *cl > p.maxBytes) return fail(tooLarge(p.maxBytes));
      keep(0, kOpen, p.maxBytes);
      return true;
    case Plan::Kind::Range:
    case Plan::Kind::Open: {
      std::uint64_t end = p.kind == Plan::Kind::Range ? p.offset + p.length : kOpen;
      if (cl && (*cl < p.offset || (end != kOpen && *cl < end))) return fail(pastEnd(p, cl));
      if (p.offset > p.maxBytes || (end == kOpen && cl && *cl - p.offset > p.maxBytes))
        return fail(ignoredRange(p.maxBytes));
      keep(p.offset, end, p.kind == Plan::Kind::Range ? p.length : p.maxBytes);
      return true;
    }
    case Plan::Kind::Suffix:
      if (!cl) {
        sink = Sink::Tail;  // where the suffix starts shows only at the end
        return true;
      }
      if (*cl < p.length) return fail(pastEnd(p, cl));
      if (*cl > satAdd(p.maxBytes, p.length)) return fail(ignoredRange(p.maxBytes));
      keep(*cl - p.length, *cl, p.length);
      return true;
    default:
      return true;
  }
}

void Transfer::onHeaderLine(std::string_view line) {
  if (startsWithNoCase(line, "http/")) {
    newResponse();
    std::size_t sp = line.find(' ');
    auto code =
        sp == std::string_view::npos ? std::nullopt : parseU64(trim(line.substr(sp + 1, 3)));
    status = code ? long(*code) : 0;
  } else if (headersDone) {
    // trailers of a chunked body
  } else if (line == "\r\n" || line == "\n") {
    headersDone = true;
    if (status >= 100 && status < 200) status = 0;  // an interim response; the real one follows
  } else if (startsWithNoCase(line, "content-length:")) {
    contentLength = parseU64(trim(line.substr(15)));
  } else if (startsWithNoCase(line, "content-range:")) {
    contentRange = trim(line.substr(14));
  }
}

// false: stop the transfer (see complete / fatal / stopped).
bool Transfer::onBody(const char* data, std::size_t n) {
  std::uint64_t pos = received;
  received += n;
  const auto* bytes = reinterpret_cast<const std::byte*>(data);
  switch (sink) {
    case Sink::Discard:
      if (received <= kErrorBodyLimit) return true;
      stopped = true;
      return false;
    case Sink::Tail:
      if (received > satAdd(plan.maxBytes, plan.length)) return fail(ignoredRange(plan.maxBytes));
      body.insert(body.end(), bytes, bytes + n);
      return true;
    case Sink::Slice: {
      std::uint64_t lo = std::max(pos, keepFrom), hi = std::min(received, keepTo);
      if (hi > lo) {
        if (body.size() + (hi - lo) > keepLimit) {
          if (status == 206) return fail("response longer than its content-range");
          return fail(plan.kind == Plan::Kind::Whole ? tooLarge(plan.maxBytes)
                                                     : ignoredRange(plan.maxBytes));
        }
        body.insert(body.end(), bytes + (lo - pos), bytes + (hi - pos));
      }
      // Past the slice: stop, unless the body ends here anyway (keep-alive).
      if (keepTo != kOpen && received >= keepTo && !(contentLength && *contentLength == keepTo)) {
        complete = stopped = true;
        return false;
      }
      return true;
    }
  }
  return true;
}

// libcurl calls these from C: nothing may throw through them.
std::size_t Transfer::onHeaderData(char* data, std::size_t size, std::size_t n, void* self) {
  auto* t = static_cast<Transfer*>(self);
  try {
    bool wasDone = t->headersDone;
    t->onHeaderLine(std::string_view(data, size * n));
    if (!wasDone && t->headersDone && t->status != 0 && !t->onHeaders()) return 0;
  } catch (...) {
    t->fail("out of memory");
    return 0;
  }
  return size * n;
}

std::size_t Transfer::onBodyData(char* data, std::size_t size, std::size_t n, void* self) {
  auto* t = static_cast<Transfer*>(self);
  try {
    return t->onBody(data, size * n) ? size * n : 0;
  } catch (...) {
    t->fail("out of memory");
    return 0;
  }
}

Outcome Transfer::classify(CURLcode rc, double stallSeconds) const {
  std::string detail = errorBuffer[0] ? errorBuffer : curl_easy_strerror(rc);
  auto retry = [](std::string w) { return Outcome{Outcome::Kind::Retry, std::move(w)}; };
  switch (rc) {
    case CURLE_OPERATION_TIMEDOUT:
      if (detail.find("too slow") != std::string::npos)
        return retry("timed out (less than 1 byte/s for " +
                     std::to_string(long(std::max(1.0, std::ceil(stallSeconds)))) + " s)");
      return retry("timed out");
    case CURLE_COULDNT_CONNECT: {
      long osErrno = 0;
      curl_easy_getinfo(easy, CURLINFO_OS_ERRNO, &osErrno);
      return retry(osErrno == ECONNREFUSED ? "connection refused" : "cannot connect");
    }
    case CURLE_GOT_NOTHING:
    case CURLE_RECV_ERROR:
    case CURLE_SEND_ERROR:
      return retry("connection dropped");
    case CURLE_PARTIAL_FILE:
      return retry("truncated body");
    case CURLE_HTTP2:
    case CURLE_HTTP2_STREAM:
      return retry("http/2 stream error");
    case CURLE_SSL_CONNECT_ERROR:
      return retry("tls handshake failed");
    case CURLE_COULDNT_RESOLVE_HOST:
      return {Outcome::Kind::Fail, "cannot resolve host"};
    case CURLE_TOO_MANY_REDIRECTS:
      return {Outcome::Kind::Fail, "too many redirects"};
    default:
      return {Outcome::Kind::Fail, lowerLine(detail)};
  }
}

Outcome Transfer::judge(CURLcode rc, double stallSeconds, Blob& blob) {
  const Plan& p = plan;
  if (fatal) return {Outcome::Kind::Fail, *fatal};
  if (complete) {
    blob = std::move(body);
    return {};
  }
  if (rc != CURLE_OK && !stopped) return classify(rc, stallSeconds);
  long s = status;
  if (s == 0) curl_easy_getinfo(easy, CURLINFO_RESPONSE_CODE, &s);
  std::string http = "http " + std::to_string(s);
  if (s == 404 || s == 403) {
    blob = std::nullopt;
    return {};
  }
  if (s == 416) {
    auto cr = parseContentRange(contentRange);
    return {Outcome::Kind::Fail, pastEnd(p, cr ? cr->total : std::nullopt)};
  }
  // 408 and 429 ask the client to come back later: retried like 5xx.
  if (s >= 500 || s == 408 || s == 429) return {Outcome::Kind::Retry, http};
  if (s < 200 || s >= 300) return {Outcome::Kind::Fail, http};
  if (p.kind == Plan::Kind::Probe) {
    if (contentLength && p.offset > *contentLength)
      return {Outcome::Kind::Fail, pastEnd(p, contentLength)};
    blob = std::vector<std::byte>();
    return {};
  }
  if (sink == Sink::Tail) {
    if (body.size() < p.length) return {Outcome::Kind::Fail, pastEnd(p, body.size())};
    body.erase(body.begin(), body.end() - std::ptrdiff_t(p.length));
  } else if (sink != Sink::Slice) {
    return {Outcome::Kind::Fail, "unexpected " + http};
  } else if (contentLength && received != *contentLength) {
    return {Outcome::Kind::Retry, "truncated body"};
  } else if (keepTo != kOpen && received < keepTo) {
    if (s == 206) return {Outcome::Kind::Retry, "truncated body"};
    return {Outcome::Kind::Fail, pastEnd(p, received)};
  }
  blob = std::move(body);
  return {};
}

}  // namespace thinvol::http
