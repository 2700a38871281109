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
  // Optional, one value per pixel or empty: coverage in [0, 1] (an image with a transparent
  // background); camera-space depth of the nearest surface (+inf where there is none); its
  // camera-space unit normal (x right, y up, z towards the viewer; 3 floats, NaN for none).
  std::vector<float> alpha, depth, normal;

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

// A colour as it shows (sRGB-encoded components in [0, 1]) in linear RGB.
Vec3 linearFromSrgb(const Vec3& shown);
// Linear [0, 1] -> sRGB-encoded 8 bit (clamped).
std::uint8_t encodeSrgb(float linear);
float decodeSrgb(std::uint8_t v);

// PNG bytes of the image (8-bit sRGB, with an sRGB chunk). Throws blot::Error.
std::string encodePng(const Image& image);
// Writes atomically (temporary file + rename); the target is untouched on failure.
void writePng(const Image& image, const std::string& path);
// The depth pass as a 16-bit grey PNG: depths nearDepth..farDepth map linearly to 0..65535,
// and pixels without a surface are 65535. Throws blot::Error without a depth pass.
std::string encodeDepthPng(const Image& image, double nearDepth, double farDepth);
// The normal pass as an 8-bit RGB PNG without an sRGB curve: each component n in [-1, 1] as
// round(127.5 (n + 1)); pixels without a surface are black.
std::string encodeNormalPng(const Image& image);
// Reads an 8-bit RGB or RGBA PNG back to linear RGB (alpha, when the PNG has it, into `alpha`;
// for tests and tools). Throws blot::Error.
Image readPng(const std::string& path);

}  // namespace blot::render
