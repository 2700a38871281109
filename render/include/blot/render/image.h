// Images for the renderers: linear RGB floats in memory, written as 8-bit sRGB PNG (the
// transfer curve of IEC 61966-2-1, so mid-grey in linear light looks mid-grey on screen).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "blot/blobtree/math.h"

namespace blot::render {

using blobtree::Vec3;

struct Image {
  int width = 0, height = 0;
  std::vector<float> rgb;  // linear, row-major from the top row, 3 floats per pixel

  Image() = default;
  Image(int w, int h) : width(w), height(h), rgb(std::size_t(w) * std::size_t(h) * 3, 0.f) {}
  Vec3 at(int x, int y) const {
    const float* p = &rgb[(std::size_t(y) * std::size_t(width) + std::size_t(x)) * 3];
    return {p[0], p[1], p[2]};
  }
  void set(int x, int y, const Vec3& c) {
    float* p = &rgb[(std::size_t(y) * std::size_t(width) + std::size_t(x)) * 3];
    p[0] = float(c.x), p[1] = float(c.y), p[2] = float(c.z);
  }
};

// Linear [0, 1] -> sRGB-encoded 8 bit (clamped).
std::uint8_t encodeSrgb(float linear);
float decodeSrgb(std::uint8_t v);

// PNG bytes of the image (8-bit sRGB, with an sRGB chunk). Throws blot::Error.
std::string encodePng(const Image& image);
// Writes atomically (temporary file + rename); the target is untouched on failure.
void writePng(const Image& image, const std::string& path);
// Reads an 8-bit RGB or RGBA PNG back to linear RGB (for tests and tools). Throws blot::Error.
Image readPng(const std::string& path);

}  // namespace blot::render
