// Mesh export: writes a polygonized blot::polygonize::Mesh as Wavefront OBJ, binary PLY,
// binary STL or binary glTF 2.0 (GLB), the formats of `blot mesh SCENE -o OUT.{obj,ply,stl,glb}`.
// Each encoder documents the layout it writes and the specification it follows in export.cpp.
//
// What each format keeps:
//   OBJ  positions, normals (vn, faces a//a), colours as the common `v x y z r g b` extension,
//        written in sRGB [0, 1] as Blender and MeshLab read them. Numbers are the shortest
//        decimal that reads back as the same float (at most 9 digits, like %.9g but without
//        trailing noise and independent of the C locale).
//   PLY  binary_little_endian 1.0: float positions, float normals, uchar sRGB colours (the
//        linear colours are converted with the sRGB transfer function and rounded).
//   STL  binary: positions only; each facet carries its normalised geometric normal (zero for
//        a degenerate triangle). Per-vertex normals and colours are dropped.
//   GLB  glTF 2.0 binary: POSITION (with min/max), NORMAL, COLOR_0 (linear VEC3 float, as glTF
//        specifies) and UNSIGNED_INT indices, one mesh, one node, one scene.
// Colours are clamped to [0, 1] before they are written. Normals that are not of unit length
// (beyond float rounding) are renormalised, and zero ones replaced by the area-weighted normal
// of the vertex's triangles, since glTF validators reject non-unit NORMAL data; unit normals
// are written bit for bit.
//
// Empty meshes: OBJ, PLY and STL write a valid file with no vertices and no faces. glTF
// forbids accessors with count 0, so a mesh without triangles becomes a valid GLB holding only
// the asset and one empty default scene (no nodes, meshes or buffers, no BIN chunk); its
// vertices, if any, are dropped.
//
// All functions are thread-safe (they share no state) and take the mesh by const reference.
#pragma once

#include <optional>
#include <string>

#include "blot/polygonize/mesh.h"

namespace blot::polygonize {

enum class MeshFormat { Obj, Ply, Stl, Glb };

// The format named by the extension of `path` (".obj", ".ply", ".stl", ".glb", any case), or
// nothing for another or a missing extension.
std::optional<MeshFormat> meshFormatFromPath(const std::string& path);

// The lower-case extension of a format, without the dot ("obj", ...).
const char* meshFormatExtension(MeshFormat format);

// The bytes of the file that stores `mesh` in `format`. Throws blot::Error if the mesh breaks
// its own invariants (a triangle index out of range, normals or colours present but not one
// per vertex, a non-finite position), so that no malformed file is ever produced.
std::string encodeMesh(const Mesh& mesh, MeshFormat format);

// Encodes `mesh` in the format named by the extension of `path` and writes it atomically (a
// temporary file in the same folder, renamed over the target). Throws blot::Error naming the
// supported extensions for an unknown extension, and blot::Error with the path when the file
// cannot be written; in both cases nothing is left at `path`.
void writeMesh(const Mesh& mesh, const std::string& path);

}  // namespace blot::polygonize
