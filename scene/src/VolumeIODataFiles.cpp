// The voxel data files a text header names (MetaImage's ElementDataFile,
// NRRD's "data file"), checked before ITK's readers see them: one file, a
// LIST of names on the lines that follow, or a NAME%d FIRST LAST STEP
// pattern, which MetaIO and NrrdIO both expand with sprintf and the
// header's own format string. And the NRRD guard that uses them.
#include <cctype>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "TextNumbers.hpp"
#include "VolumeIOInternal.hpp"

namespace thinvol::volio {

std::vector<std::string> words(const std::string& s) {
  std::vector<std::string> w;
  std::size_t pos = 0;
  while (pos < s.size()) {
    const std::size_t a = s.find_first_not_of(" \t", pos);
    if (a == std::string::npos) break;
    std::size_t b = s.find_first_of(" \t", a);
    if (b == std::string::npos) b = s.size();
    w.push_back(s.substr(a, b - a));
    pos = b;
  }
  return w;
}

namespace {

// One integer conversion (%d or %i, a width of at most two digits) and no
// other: the readers sprintf the pattern into a buffer sized for that
// (found here: NrrdIO overflowed its heap buffer on "s%999999d.raw").
bool onePatternConversion(const std::string& pattern) {
  int conversions = 0;
  for (std::size_t i = 0; i < pattern.size(); ++i) {
    if (pattern[i] != '%') continue;
    std::size_t j = i + 1;
    while (j < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[j]))) ++j;
    if (j >= pattern.size() || (pattern[j] != 'd' && pattern[j] != 'i')) return false;
    if (j - i > 3) return false;  // a width over 99
    ++conversions;
    i = j;
  }
  return conversions == 1;
}

Result<void> fileExists(const std::filesystem::path& header, const std::string& where,
                        const std::string& name, const char* what,
                        std::vector<std::filesystem::path>& files) {
  std::filesystem::path p = besideHeader(header, name);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(p, ec))
    return badInput(where, std::string(what) + " '" + name + "' named by the header is missing");
  files.push_back(std::move(p));
  return {};
}

}  // namespace

Result<std::vector<std::filesystem::path>> namedDataFiles(const DataFileField& f) {
  auto refuse = [&](const std::string& what) -> Error {
    return badInput(f.where, f.notReadable + f.key + " " + what);
  };
  std::vector<std::filesystem::path> files;
  const std::vector<std::string> w = words(f.value);
  if (w.empty()) return refuse("names no data");
  if (w[0] == "LIST") {
    if (w.size() > 2) return refuse("LIST takes at most a dimension");
    std::size_t pos = f.listBegin, count = 0;
    const std::size_t end = std::min(f.listEnd, f.text.size());
    while (pos < end) {
      std::size_t nl = f.text.find('\n', pos);
      if (nl == std::string::npos || nl > end) nl = end;
      const std::string name = trim(std::string_view(f.text).substr(pos, nl - pos));
      pos = nl + 1;
      if (name.empty()) continue;
      if (++count > f.maxFiles)
        return refuse("LIST names more files than the " + std::to_string(f.maxFiles) +
                      " the sizes allow");
      TV_TRY(fileExists(f.header, f.where, name, "data file", files));
    }
    if (files.empty()) return refuse("LIST names no files");
    return files;
  }
  if (w[0].find('%') != std::string::npos) {
    if (w.size() < 4 || w.size() > 5 || !onePatternConversion(w[0]))
      return refuse("pattern '" + f.value + "': expected NAME%d FIRST LAST STEP with one %d");
    long long v[3] = {0, 0, 0};
    bool numbers = true;
    for (int i = 0; i < 3; ++i) {
      const std::string& t = w[std::size_t(i) + 1];
      char* stop = nullptr;
      v[i] = std::strtoll(t.c_str(), &stop, 10);
      numbers = numbers && !t.empty() && t.size() <= 9 && stop == t.c_str() + t.size();
    }
    const long long first = v[0], last = v[1], step = v[2];
    if (!numbers || step == 0 || (last - first) / step < 0 ||
        std::uint64_t((last - first) / step) >= f.maxFiles)
      return refuse("pattern '" + f.value + "': FIRST LAST STEP must name at most " +
                    std::to_string(f.maxFiles) + " files");
    for (long long i = first; step > 0 ? i <= last : i >= last; i += step) {
      char name[4096];
      std::snprintf(name, sizeof name, w[0].c_str(), int(i));
      TV_TRY(fileExists(f.header, f.where, name, "slice file", files));
    }
    return files;
  }
  TV_TRY(fileExists(f.header, f.where, f.value, "data file", files));
  return files;
}

std::uint64_t totalFileBytes(const std::vector<std::filesystem::path>& files) {
  std::uint64_t total = 0;
  for (const auto& p : files) total += fileSize(p);
  return total;
}

Result<NrrdFields> guardNrrdHeader(const std::filesystem::path& path, const std::string& where) {
  auto notNrrd = [&](const std::string& what) -> Error {
    return badInput(where, "not a readable NRRD file: " + what);
  };
  NrrdFields out;
  out.text = readPrefix(path, kHeaderScanLimit);
  if (out.text.rfind("NRRD000", 0) != 0) return notNrrd("it does not start with NRRD000");
  out.lines = headerLines(out.text, ':', &out.headerEnd);
  const HeaderLine* dimLine = findField(out.lines, {"dimension"});
  std::uint64_t dimension = 0;
  if (!dimLine || !detail::wholeNumber(dimLine->value, 16, dimension) || dimension < 1)
    return notNrrd(dimLine ? "dimension: " + dimLine->value + " must be 1 to 16"
                           : std::string("the header has no dimension line"));
  const HeaderLine* sizesLine = findField(out.lines, {"sizes"});
  if (!sizesLine) return notNrrd("the header has no sizes line");
  const std::vector<std::string> sizes = words(sizesLine->value);
  if (sizes.size() != dimension)
    return notNrrd("sizes has " + std::to_string(sizes.size()) + " numbers, dimension is " +
                   std::to_string(dimension));
  out.voxels = 1;
  for (const std::string& s : sizes) {
    std::uint64_t n = 0;
    if (!detail::wholeNumber(s, std::uint64_t(std::numeric_limits<std::int32_t>::max()), n) ||
        n < 1)
      return notNrrd("sizes " + s + ": every size must be 1 to 2147483647");
    out.voxels = out.voxels > (std::uint64_t(1) << 62) / n ? std::uint64_t(1) << 62
                                                            : out.voxels * n;
  }
  const HeaderLine* dataFile = findField(out.lines, {"data file", "datafile"});
  if (!dataFile) return out;
  DataFileField f{path,        where,          "not a readable NRRD file: ", "data file",
                  dataFile->value, out.text, dataFile->end,
                  out.headerEnd == std::string::npos ? out.text.size() : out.headerEnd,
                  out.voxels};
  auto files = namedDataFiles(f);
  if (!files) return files.error();
  out.dataFiles = std::move(*files);
  out.listed = out.dataFiles.size() > 1 || words(dataFile->value).size() > 1;
  return out;
}

}  // namespace thinvol::volio
