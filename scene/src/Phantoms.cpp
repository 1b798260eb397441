// PLACEHOLDER (being written): phantoms.
#include "scene/Phantoms.hpp"
namespace thinvol {
std::vector<std::string> phantomNames() { return {"scroll", "papyrus", "dome", "battery"}; }
Result<Phantom> makePhantom(std::string_view name) { return badInput(std::string(name), "phantoms not implemented yet"); }
Result<void> writePhantom(const Phantom&, const std::filesystem::path& dir) { return badInput(dir.string(), "phantoms not implemented yet"); }
}  // namespace thinvol
