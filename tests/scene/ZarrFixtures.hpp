// Zarr stores written by independent writers, for the reader's tests: Zarr
// v2 / NGFF 0.4 by Debian's python3-zarr (zarr/write_v2_fixtures.py), sharded
// v3 and transposed v3 arrays from the spec (zarr/write_sharded_fixture.py),
// Zarr v3 / NGFF 0.5 by zarrita under node (zarr/write_v3_fixtures.mjs, with
// the npm folder .deps/npm). Each case is a folder under fixtures().dir with
// case.json (what the reader must report) and expected<level>.raw.
#pragma once

#include <unistd.h>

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

// Written once per test binary run. Always /usr/bin/python3: the python3 on
// PATH may lack Debian's zarr and numcodecs.
struct ZarrFixtures {
  std::filesystem::path dir;
  bool python = false, zarrita = false;
  ZarrFixtures() {
    dir = std::filesystem::temp_directory_path() /
          ("thinvol-zarr-fixtures-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    python = runQuietly("/usr/bin/python3 " + (kZarrScripts / "write_v2_fixtures.py").string() +
                        " " + dir.string()) == 0 &&
             runQuietly("/usr/bin/python3 " + (kZarrScripts / "write_sharded_fixture.py").string() +
                        " " + dir.string()) == 0;
    zarrita = runQuietly("node " + (kZarrScripts / "write_v3_fixtures.mjs").string() + " " +
                         (kRepo / ".deps/npm").string() + " " + dir.string()) == 0;
  }
  ~ZarrFixtures() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  ZarrFixtures(const ZarrFixtures&) = delete;
  ZarrFixtures& operator=(const ZarrFixtures&) = delete;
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
