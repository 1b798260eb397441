// PLACEHOLDER (being written): OpenMesh-based mesh I/O and validation.
#include "scene/Mesh.hpp"
namespace thinvol {
Result<RawMesh> readMesh(const std::filesystem::path& p, bool) { return badInput(p.string(), "mesh I/O not implemented yet"); }
Result<void> writeMesh(const std::filesystem::path& p, const std::vector<glm::dvec3>&, const std::vector<Face>&, const std::vector<glm::dvec2>*) { return badInput(p.string(), "mesh I/O not implemented yet"); }
MeshTopology analyseTopology(std::size_t, const std::vector<Face>&) { return {}; }
Result<void> validateMeshPair(MeshPair&, const std::string&, const std::string&, std::vector<std::string>*) { return {}; }
Result<MeshPair> loadMeshPair(const std::filesystem::path& p, const MeshPairLoadOptions&, std::vector<std::string>*) { return badInput(p.string(), "mesh I/O not implemented yet"); }
}  // namespace thinvol
