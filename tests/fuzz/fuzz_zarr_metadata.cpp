// The Zarr array metadata (.zarray, zarr.json) and OME-NGFF multiscales
// (.zattrs, attributes.ome) parsers on arbitrary JSON text: every input is
// accepted or refused with an error, never a crash, an exception or a hang.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ZarrMetadata.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace thinvol::zarr;
  const nlohmann::json j = nlohmann::json::parse(data, data + size, nullptr,
                                                 /*allow_exceptions=*/false);
  if (j.is_discarded()) return 0;
  for (int format : {2, 3}) {
    auto meta = parseArrayMeta(j, format, "fuzz");
    if (!meta.ok()) continue;
    // What the source does next with an accepted array: the keys of its
    // first and last stored chunk.
    const ArrayMeta& m = *meta;
    std::vector<std::uint64_t> first(m.shape.size(), 0), last(m.shape.size(), 0);
    for (std::size_t d = 0; d < m.shape.size() && d < m.chunks.size(); ++d)
      if (m.chunks[d] > 0) last[d] = m.shape[d] == 0 ? 0 : (m.shape[d] - 1) / m.chunks[d];
    (void)m.chunkKey(first);
    (void)m.chunkKey(last);
    (void)m.readChunks();
  }
  auto ome = parseOmeMultiscales(j, "fuzz");
  if (ome.ok() && ome->has_value())
    for (const std::string& unit : (*ome)->axisNames) (void)unitToMm(unit);
  if (j.is_object() && j.contains("ome")) (void)parseOmeMultiscales(j["ome"], "fuzz");
  return 0;
}
