// PLACEHOLDER (being written): ITK-based volume I/O.
#include "scene/VolumeIO.hpp"
namespace thinvol {
std::uint64_t defaultMemoryBudget() { return 1ull << 33; }
std::optional<std::uint64_t> parseByteSize(std::string_view) { return std::nullopt; }
Result<Volume> loadVolume(const std::filesystem::path& p, const VolumeLoadOptions&) { return badInput(p.string(), "volume I/O not implemented yet"); }
Result<void> saveVolume(const Volume&, const std::filesystem::path& p, bool) { return badInput(p.string(), "volume I/O not implemented yet"); }
}  // namespace thinvol
