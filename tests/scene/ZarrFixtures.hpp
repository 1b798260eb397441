// Zarr stores written by independent writers, for the reader's tests: Zarr
// v2 / NGFF 0.4 by Debian's python3-zarr (zarr/write_v2_fixtures.py), sharded
// v3 and transposed v3 arrays from the spec (zarr/write_sharded_fixture.py),
// Zarr v3 / NGFF 0.5 by zarrita under node (zarr/write_v3_fixtures.mjs, with
// the npm folder .deps/npm). Each case is a folder under fixtures().dir with
// case.json (what the reader must report) and expected<level>.raw. The
// folder is shared by every test process of a build: read it, never change it.
#pragma once

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace thinvol::test {

// __FILE__ is absolute in CMake builds: tests/scene/ZarrFixtures.hpp.
inline const std::filesystem::path kRepo =
    std::filesystem::path(__FILE__).parent_path().parent_path().parent_path();
inline const std::filesystem::path kZarrScripts = kRepo / "tests/scene/zarr";

inline std::string readAll(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

inline void writeAll(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
}

inline int runQuietly(const std::string& cmd) {
  return std::system((cmd + " >/dev/null 2>&1").c_str());
}

// FNV-1a: a stable name for the fixture folder (std::hash promises no
// stability across builds).
inline std::string hashHex(const std::string& bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

// Written once per build, not once per process (ctest runs every test in its
// own process, and the writers take seconds): into
// $THINVOL_TEST_OUTPUT_DIR/zarr-fixtures-<hash of the writer scripts>, under
// an flock (ctest -j runs processes side by side), with the "complete"
// marker written last; a folder with the marker is reused as it is. When a
// writer is missing (a machine without python3-zarr or zarrita) nothing is
// published: the process keeps its own folder, the tests that need the
// missing writer skip. Tests that change a fixture change a copy of it.
// Always /usr/bin/python3: the python3 on PATH may lack Debian's zarr and
// numcodecs.
struct ZarrFixtures {
  std::filesystem::path dir;
  bool python = false, zarrita = false;
  ZarrFixtures() {
    namespace fs = std::filesystem;
    const char* env = std::getenv("THINVOL_TEST_OUTPUT_DIR");
    const fs::path root = env ? fs::path(env) : fs::temp_directory_path() / "thinvol-test-output";
    fs::create_directories(root);
    const fs::path v2 = kZarrScripts / "write_v2_fixtures.py",
                   sharded = kZarrScripts / "write_sharded_fixture.py",
                   v3 = kZarrScripts / "write_v3_fixtures.mjs";
    const std::string name =
        "zarr-fixtures-" + hashHex(readAll(v2) + '\0' + readAll(sharded) + '\0' + readAll(v3));
    const fs::path shared = root / name;
    const int lock = ::open((root / (name + ".lock")).c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (lock >= 0) ::flock(lock, LOCK_EX);
    if (lock >= 0 && fs::exists(shared / kComplete)) {
      dir = shared;
      python = zarrita = true;
    } else {
      dir = root / (name + ".tmp-" + std::to_string(::getpid()));
      fs::remove_all(dir);
      fs::create_directories(dir);
      python = runQuietly("/usr/bin/python3 " + v2.string() + " " + dir.string()) == 0 &&
               runQuietly("/usr/bin/python3 " + sharded.string() + " " + dir.string()) == 0;
      zarrita = runQuietly("node " + v3.string() + " " + (kRepo / ".deps/npm").string() + " " +
                           dir.string()) == 0;
      if (lock >= 0 && python && zarrita) {
        writeAll(dir / kComplete, "written by the three scripts of tests/scene/zarr\n");
        fs::remove_all(shared);  // an incomplete one, left by a killed run
        fs::rename(dir, shared);
        dir = shared;
      } else {
        own_ = true;
      }
    }
    if (lock >= 0) ::close(lock);  // releases the flock
  }
  ~ZarrFixtures() {
    std::error_code ec;
    if (own_) std::filesystem::remove_all(dir, ec);
  }
  ZarrFixtures(const ZarrFixtures&) = delete;
  ZarrFixtures& operator=(const ZarrFixtures&) = delete;

 private:
  static constexpr const char* kComplete = "complete";
  bool own_ = false;  // dir is this process's alone (not published): removed at exit
};

// One instance for the whole binary (an inline function's static).
inline const ZarrFixtures& fixtures() {
  static ZarrFixtures f;
  return f;
}

}  // namespace thinvol::test

#define REQUIRE_PYTHON()                 \
  if (!thinvol::test::fixtures().python) \
  GTEST_SKIP() << "Debian's python3-zarr/numcodecs are missing (scripts/setup.sh)"
#define REQUIRE_ZARRITA()                 \
  if (!thinvol::test::fixtures().zarrita) \
  GTEST_SKIP() << "node or zarrita in .deps/npm are missing (scripts/setup.sh)"
