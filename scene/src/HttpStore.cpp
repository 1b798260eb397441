// HttpStore: the objects under an http(s) URL prefix, read with libcurl's
// multi interface. One fetch() drives up to maxInFlight transfers at once on
// one CURLM, retrying with backoff what HttpTransfer judges retryable.
// Concurrent fetch() calls each lease their own CURLM from a pool, whose
// connection cache outlives the call (keep-alive across calls); the DNS and
// TLS session caches are shared by all (CURLSH, locked).
#include <curl/curl.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <deque>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "HttpTransfer.hpp"
#include "scene/ByteStore.hpp"

namespace thinvol {

namespace {

using Clock = std::chrono::steady_clock;
using http::Outcome;
using http::Plan;
using http::Transfer;

// curl_global_init is not thread-safe; it runs once, on the first store.
CURLcode globalInit() {
  static std::once_flag once;
  static CURLcode result = CURLE_OK;
  std::call_once(once, [] { result = curl_global_init(CURL_GLOBAL_DEFAULT); });
  return result;
}

std::string encodeKey(std::string_view key) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string out;
  for (unsigned char c : key) {
    bool plain = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                 c == '.' || c == '_' || c == '~' || c == '/' || c == '-';
    if (plain) {
      out += char(c);
    } else {
      out += '%';
      out += kHex[c >> 4];
      out += kHex[c & 15];
    }
  }
  return out;
}

class HttpStore final : public ByteStore {
 public:
  HttpStore(std::string prefix, std::string query, std::string shown, const HttpOptions& options)
      : prefix_(std::move(prefix)),
        query_(std::move(query)),
        shown_(std::move(shown)),
        options_(options) {
    share_ = curl_share_init();
    if (share_) {
      curl_share_setopt(share_, CURLSHOPT_LOCKFUNC, &HttpStore::lock);
      curl_share_setopt(share_, CURLSHOPT_UNLOCKFUNC, &HttpStore::unlock);
      curl_share_setopt(share_, CURLSHOPT_USERDATA, this);
      curl_share_setopt(share_, CURLSHOPT_SHARE, CURL_LOCK_DATA_DNS);
      curl_share_setopt(share_, CURLSHOPT_SHARE, CURL_LOCK_DATA_SSL_SESSION);
    }
  }

  ~HttpStore() override {
    idle_.clear();  // every easy handle goes before the share they use
    if (share_) curl_share_cleanup(share_);
  }

  std::vector<Result<Blob>> fetch(std::span<const ByteRequest> requests) override;

  std::string describe(std::string_view key) const override { return shown_ + "/" + path(key); }

 private:
  // A CURLM with its idle easy handles, used by one fetch() at a time.
  struct Session {
    CURLM* multi = nullptr;
    std::vector<CURL*> easies;
    // Back to the idle handles, reset so that none points at a transfer.
    void release(Transfer& t) {
      curl_easy_reset(t.easy);
      easies.push_back(t.easy);
      t.easy = nullptr;
    }
    ~Session() {
      for (CURL* e : easies) curl_easy_cleanup(e);
      if (multi) curl_multi_cleanup(multi);
    }
  };

  std::string path(std::string_view key) const {
    while (!key.empty() && key.front() == '/') key.remove_prefix(1);
    return encodeKey(key);
  }

  static void lock(CURL*, curl_lock_data data, curl_lock_access, void* user) {
    static_cast<HttpStore*>(user)->locks_[std::size_t(data) % kLocks].lock();
  }
  static void unlock(CURL*, curl_lock_data data, void* user) {
    static_cast<HttpStore*>(user)->locks_[std::size_t(data) % kLocks].unlock();
  }

  std::unique_ptr<Session> lease() {
    {
      std::lock_guard<std::mutex> guard(mutex_);
      if (!idle_.empty()) {
        auto s = std::move(idle_.back());
        idle_.pop_back();
        return s;
      }
    }
    auto s = std::make_unique<Session>();
    s->multi = curl_multi_init();
    if (!s->multi) return nullptr;
    curl_multi_setopt(s->multi, CURLMOPT_MAXCONNECTS, long(options_.maxInFlight));
    return s;
  }

  void giveBack(std::unique_ptr<Session> s) {
    std::lock_guard<std::mutex> guard(mutex_);
    if (idle_.size() < 8) idle_.push_back(std::move(s));
  }

  bool start(Session& s, Transfer& t);
  void run(Session& s, std::vector<Transfer>& ts, std::deque<std::size_t> ready,
           std::vector<std::optional<Result<Blob>>>& results);

  static constexpr std::size_t kLocks = CURL_LOCK_DATA_LAST;
  std::string prefix_, query_, shown_;
  HttpOptions options_;
  CURLSH* share_ = nullptr;
  std::array<std::mutex, kLocks> locks_;
  std::mutex mutex_;
  std::vector<std::unique_ptr<Session>> idle_;
};

bool HttpStore::start(Session& s, Transfer& t) {
  CURL* e = nullptr;
  if (!s.easies.empty()) {
    e = s.easies.back();
    s.easies.pop_back();
  } else {
    e = curl_easy_init();
    if (!e) return false;
  }
  t.easy = e;
  t.newTry();
  ++t.tries;
  const HttpOptions& o = options_;
  curl_easy_setopt(e, CURLOPT_URL, t.url.c_str());
  curl_easy_setopt(e, CURLOPT_NOSIGNAL, 1L);
#if LIBCURL_VERSION_NUM >= 0x075500
  curl_easy_setopt(e, CURLOPT_PROTOCOLS_STR, "http,https");
  curl_easy_setopt(e, CURLOPT_REDIR_PROTOCOLS_STR, "http,https");
#else
  curl_easy_setopt(e, CURLOPT_PROTOCOLS, long(CURLPROTO_HTTP | CURLPROTO_HTTPS));
  curl_easy_setopt(e, CURLOPT_REDIR_PROTOCOLS, long(CURLPROTO_HTTP | CURLPROTO_HTTPS));
#endif
  curl_easy_setopt(e, CURLOPT_FOLLOWLOCATION, 1L);
  curl_easy_setopt(e, CURLOPT_MAXREDIRS, 5L);
  curl_easy_setopt(e, CURLOPT_CONNECTTIMEOUT_MS, long(std::ceil(o.connectTimeoutSeconds * 1000)));
  curl_easy_setopt(e, CURLOPT_TIMEOUT_MS, long(std::ceil(o.timeoutSeconds * 1000)));
  curl_easy_setopt(e, CURLOPT_LOW_SPEED_LIMIT, 1L);
  curl_easy_setopt(e, CURLOPT_LOW_SPEED_TIME, std::max(1L, long(std::ceil(o.stallSeconds))));
  curl_easy_setopt(e, CURLOPT_TCP_KEEPALIVE, 1L);
  curl_easy_setopt(e, CURLOPT_USERAGENT, "thinvol");
  curl_easy_setopt(e, CURLOPT_ERRORBUFFER, t.errorBuffer);
  curl_easy_setopt(e, CURLOPT_HEADERFUNCTION, &Transfer::onHeaderData);
  curl_easy_setopt(e, CURLOPT_HEADERDATA, static_cast<void*>(&t));
  curl_easy_setopt(e, CURLOPT_WRITEFUNCTION, &Transfer::onBodyData);
  curl_easy_setopt(e, CURLOPT_WRITEDATA, static_cast<void*>(&t));
  curl_easy_setopt(e, CURLOPT_PRIVATE, static_cast<void*>(&t));
  if (share_) curl_easy_setopt(e, CURLOPT_SHARE, share_);
  if (t.plan.kind == Plan::Kind::Probe) curl_easy_setopt(e, CURLOPT_NOBODY, 1L);
  if (!t.plan.range.empty()) curl_easy_setopt(e, CURLOPT_RANGE, t.plan.range.c_str());
  if (curl_multi_add_handle(s.multi, e) != CURLM_OK) {
    s.release(t);
    return false;
  }
  return true;
}

void HttpStore::run(Session& s, std::vector<Transfer>& ts, std::deque<std::size_t> ready,
                    std::vector<std::optional<Result<Blob>>>& results) {
  std::vector<std::size_t> delayed;  // waiting for a retry
  std::size_t inFlight = 0;
  std::minstd_rand rng(unsigned(Clock::now().time_since_epoch().count()));
  std::uniform_real_distribution<double> jitter(0.0, 0.25);
  auto answer = [&](Transfer& t, Result<Blob> r) { results[t.index] = std::move(r); };
  auto failWith = [&](Transfer& t, const std::string& what) {
    std::string text = what;
    if (t.tries > 1) text += " after " + std::to_string(t.tries) + " tries";
    answer(t, ioError(t.where, text));
  };
  // libcurl itself failed (out of memory): nothing in this call can go on.
  auto failAll = [&](CURLMcode mc) {
    for (Transfer& t : ts)
      if (!results[t.index])
        answer(t, Error{ErrorCode::Internal, t.where,
                        "libcurl: " + http::lowerLine(curl_multi_strerror(mc))});
  };

  // Whatever happens (an exception included), no easy handle stays in the multi.
  struct Detach {
    Session& s;
    std::vector<Transfer>& ts;
    ~Detach() {
      for (Transfer& t : ts)
        if (t.easy) {
          curl_multi_remove_handle(s.multi, t.easy);
          s.release(t);
        }
    }
  } detach{s, ts};

  while (true) {
    Clock::time_point now = Clock::now();
    for (auto it = delayed.begin(); it != delayed.end();) {
      if (ts[*it].notBefore <= now) {
        ready.push_front(*it);
        it = delayed.erase(it);
      } else {
        ++it;
      }
    }
    while (inFlight < std::size_t(options_.maxInFlight) && !ready.empty()) {
      Transfer& t = ts[ready.front()];
      ready.pop_front();
      if (start(s, t))
        ++inFlight;
      else
        answer(t, Error{ErrorCode::Internal, t.where, "cannot start a libcurl transfer"});
    }
    Clock::time_point wake = now + std::chrono::seconds(1);
    for (std::size_t i : delayed) wake = std::min(wake, ts[i].notBefore);
    if (inFlight == 0) {
      if (delayed.empty()) return;
      std::this_thread::sleep_until(wake);
      continue;
    }
    int running = 0;
    if (CURLMcode mc = curl_multi_perform(s.multi, &running); mc != CURLM_OK) return failAll(mc);
    bool finished = false;
    int queued = 0;
    while (CURLMsg* msg = curl_multi_info_read(s.multi, &queued)) {
      if (msg->msg != CURLMSG_DONE) continue;
      void* priv = nullptr;
      curl_easy_getinfo(msg->easy_handle, CURLINFO_PRIVATE, &priv);
      Transfer& t = *static_cast<Transfer*>(priv);
      CURLcode rc = msg->data.result;
      Blob blob;
      Outcome o = t.judge(rc, options_.stallSeconds, blob);
      curl_multi_remove_handle(s.multi, t.easy);
      s.release(t);
      t.body = {};
      --inFlight;
      finished = true;
      if (o.kind == Outcome::Kind::Done) {
        answer(t, std::move(blob));
      } else if (o.kind == Outcome::Kind::Retry && t.tries <= options_.retries) {
        double delay = options_.backoffSeconds * std::pow(2.0, t.tries - 1) * (1.0 + jitter(rng));
        delay = std::min(delay, 60.0);
        t.notBefore = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                         std::chrono::duration<double>(delay));
        delayed.push_back(t.index);
      } else {
        failWith(t, o.what);
      }
    }
    if (finished) continue;
    auto waitMs =
        std::chrono::duration_cast<std::chrono::milliseconds>(wake - Clock::now()).count();
    if (CURLMcode mc = curl_multi_poll(s.multi, nullptr, 0,
                                       int(std::clamp<long long>(waitMs, 0, 1000)), nullptr);
        mc != CURLM_OK)
      return failAll(mc);
  }
}

std::vector<Result<Blob>> HttpStore::fetch(std::span<const ByteRequest> requests) {
  std::vector<std::optional<Result<Blob>>> results(requests.size());
  try {
    std::vector<Transfer> ts(requests.size());
    std::deque<std::size_t> ready;
    for (std::size_t i = 0; i < requests.size(); ++i) {
      Transfer& t = ts[i];
      t.index = i;
      t.url = prefix_ + "/" + path(requests[i].key) + query_;
      t.where = describe(requests[i].key);
      Result<Plan> plan = http::makePlan(requests[i], t.where);
      if (!plan.ok()) {
        results[i] = plan.error();
        continue;
      }
      t.plan = std::move(plan.value());
      ready.push_back(i);
    }
    if (!ready.empty()) {
      std::unique_ptr<Session> s = lease();
      if (s) {
        run(*s, ts, std::move(ready), results);
        giveBack(std::move(s));
      }
    }
  } catch (...) {
    // Out of memory: the requests not yet answered fail below.
  }
  std::vector<Result<Blob>> out;
  out.reserve(requests.size());
  for (std::size_t i = 0; i < requests.size(); ++i) {
    if (results[i])
      out.push_back(std::move(*results[i]));
    else
      out.push_back(Error{ErrorCode::Internal, describe(requests[i].key), "request failed"});
  }
  return out;
}

// The URL without its password, for messages.
std::string withoutPassword(const std::string& url) {
  std::size_t scheme = url.find("://");
  if (scheme == std::string::npos) return url;
  std::size_t hostStart = scheme + 3;
  std::size_t hostEnd = url.find_first_of("/?#", hostStart);
  if (hostEnd == std::string::npos) hostEnd = url.size();
  std::size_t at = url.rfind('@', hostEnd);
  if (at == std::string::npos || at < hostStart) return url;
  std::size_t colon = url.find(':', hostStart);
  if (colon == std::string::npos || colon > at) return url;
  return url.substr(0, colon) + ":***" + url.substr(at);
}

}  // namespace

bool isHttpUrl(std::string_view text) {
  return http::startsWithNoCase(text, "http://") || http::startsWithNoCase(text, "https://");
}

Result<std::unique_ptr<ByteStore>> openHttpStore(std::string_view url, const HttpOptions& options) {
  std::string text(url);
  std::string shown = withoutPassword(text);
  if (!isHttpUrl(text)) return badInput(shown, "not an http(s) url");
  auto finite = [](double v) { return std::isfinite(v) && v > 0 && v < 1e6; };
  if (options.maxInFlight < 1 || options.maxInFlight > 1024 || options.retries < 0 ||
      options.retries > 100 || !std::isfinite(options.backoffSeconds) ||
      options.backoffSeconds < 0 || !finite(options.connectTimeoutSeconds) ||
      !finite(options.timeoutSeconds) || !finite(options.stallSeconds))
    return badInput(shown, "http options out of range");
  if (globalInit() != CURLE_OK)
    return Error{ErrorCode::Internal, shown, "cannot initialise libcurl"};

  CURLU* handle = curl_url();
  if (!handle) return Error{ErrorCode::Internal, shown, "out of memory"};
  CURLUcode rc = curl_url_set(handle, CURLUPART_URL, text.c_str(), 0);
  char* host = nullptr;
  if (rc == CURLUE_OK) rc = curl_url_get(handle, CURLUPART_HOST, &host, 0);
  bool hasHost = host && host[0];
  curl_free(host);
  curl_url_cleanup(handle);
  if (rc != CURLUE_OK || !hasHost)
    return badInput(
        shown,
        "not a valid url: " + http::lowerLine(rc != CURLUE_OK ? curl_url_strerror(rc) : "no host"));

  // Keys go between the path and the query; a fragment is never sent.
  std::size_t cut = text.find_first_of("?#");
  std::string query;
  if (cut != std::string::npos && text[cut] == '?')
    query = text.substr(cut, text.find('#', cut) - cut);
  std::string prefix = text.substr(0, cut);
  shown = withoutPassword(prefix);
  while (!prefix.empty() && prefix.back() == '/') prefix.pop_back();
  while (!shown.empty() && shown.back() == '/') shown.pop_back();
  return std::unique_ptr<ByteStore>(
      std::make_unique<HttpStore>(std::move(prefix), std::move(query), std::move(shown), options));
}

}  // namespace thinvol
