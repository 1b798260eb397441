// The marching extras shared by the thin and classical passes, the last
// member (`ext`) of both uniform blocks (mirrors MarchUniforms in
// renderer/src/MarchUniforms.hpp): empty-space skipping, pre-integration,
// constant thickness and the volume's texture pieces (bricking).
struct MarchExtra {
  ivec4 bricks;      // xyz: min/max brick count; w: brick size (voxels)
  ivec4 flags;       // x: empty-space skipping, y: pre-integrated dvr, z: constant thickness
  vec4 preint;       // x: table's vMin; y: (size - 1) / (vMax - vMin); z: size; w: its step h (mm)
  ivec4 pieceGrid;   // xyz: texture pieces along each axis; w: their count
  ivec4 pieceCells;  // xyz: cells (voxels - 1) per piece along each axis
  vec4 thickness;    // x: the largest constant-thickness scale
};
