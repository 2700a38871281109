// Scene files: the JSON format of DESIGN.md ("format": "blot-scene", "version": 1), documented
// for users in docs/scene-format.md. Loading checks everything (unknown keys, missing keys,
// wrong types, non-finite numbers, out-of-range values, structure) and reports the first
// problem with its file, line and column; a scene that fails to load is never partly built.
// Saving is atomic: a temporary file in the target's folder is renamed over the target.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "blot/blobtree/json.h"
#include "blot/blobtree/json_reader.h"
#include "blot/blobtree/node.h"
#include "blot/blobtree/output.h"

namespace blot::blobtree {

struct Camera {
  enum class Projection : std::uint8_t { Perspective, Orthographic };
  Vec3 eye{0, 0, 6};
  Vec3 target{0, 0, 0};
  Vec3 up{0, 1, 0};
  Projection projection = Projection::Perspective;
  double fov = 35;     // perspective: vertical field of view in degrees
  double height = 4;   // orthographic: world units shown vertically
  bool operator==(const Camera&) const = default;
};

struct Scene {
  Tree tree;
  Camera camera;
  // Pen-and-ink style and lights: kept verbatim (objects) until the renderers define them.
  json::Value style, lights;
  bool operator==(const Scene& o) const {
    return tree == o.tree && camera == o.camera && style == o.style && lights == o.lights;
  }
};

inline constexpr int kSceneVersion = 1;
inline constexpr std::uintmax_t kMaxSceneBytes = 64ull << 20;  // 64 MiB

// Parses scene text; `file` names it in error messages. Throws blot::Error.
Scene parseScene(std::string_view text, const std::string& file = "<scene>");
// Builds a scene from a parsed document (the Python interface builds documents directly).
Scene sceneFromJson(const json::Value& doc, const std::string& file = "<scene>");
// Checks one node object and its subtree as sceneFromJson reads a scene's root (keys, values,
// arity, depth) without building a tree; ids are not checked for uniqueness. Throws
// blot::Error at the offending value, as sceneFromJson does.
void checkNodeJson(const json::Value& node, const std::string& file = "<scene>");
// Reads and parses a file (at most kMaxSceneBytes). Throws blot::Error.
Scene loadScene(const std::string& path);

json::Value sceneToJson(const Scene& scene);
std::string writeScene(const Scene& scene);
// Writes atomically (output.h), after checking that the written text loads back. Throws
// blot::Error; the target is untouched on failure.
void saveScene(const Scene& scene, const std::string& path);

// Reads a camera object ("eye", "target", "up", "projection", "fov", "height"), with errors
// at their location; shared with the stroke-file loader.
Camera readCamera(const json::Reader& r, const json::Value& v);

// The range of camera coordinates (eye, target and up) that scene files accept. It covers the
// eye that frames the largest scene the coordinate limits allow (a radius-1e6 part at 1e6,
// seen with a narrow field of view).
inline constexpr double kMaxCameraCoordinate = 1e9;
// The camera moved into that range: the target clamped (to half of it), the eye pulled in
// along its line of sight, up made unit length. What moves a camera interactively calls it,
// so a saved camera always loads back.
Camera clampCamera(Camera c);

// Reads a whole file with a size limit; shared by the scene and stroke loaders.
std::string readTextFile(const std::string& path, std::uintmax_t maxBytes);

}  // namespace blot::blobtree
