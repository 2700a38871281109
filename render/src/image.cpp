#include "blot/render/image.h"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "blot/blobtree/error.h"
#include "blot/blobtree/scene.h"

namespace blot::render {

std::uint8_t encodeSrgb(float linear) {
  float c = std::clamp(linear, 0.f, 1.f);
  float s = c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1 / 2.4f) - 0.055f;
  return std::uint8_t(std::lround(s * 255));
}

float decodeSrgb(std::uint8_t v) {
  float s = float(v) / 255;
  return s <= 0.04045f ? s / 12.92f : std::pow((s + 0.055f) / 1.055f, 2.4f);
}

namespace {

// libpng reports errors through a callback that must not return: throw from it (libpng is C,
// but its callbacks run on our stack frames; we compile it as a library that tolerates this
// because png_error's contract is only "does not return").
[[noreturn]] void pngError(png_structp, png_const_charp msg) { throw Error(std::string("PNG: ") + msg); }
void pngWarning(png_structp, png_const_charp) {}

void appendBytes(png_structp png, png_bytep data, png_size_t n) {
  auto* out = static_cast<std::string*>(png_get_io_ptr(png));
  out->append(reinterpret_cast<const char*>(data), n);
}
void noFlush(png_structp) {}

}  // namespace

std::string encodePng(const Image& image) {
  if (image.width <= 0 || image.height <= 0) throw Error("cannot write an empty image");
  std::string out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, pngError, pngWarning);
  if (!png) throw Error("PNG: out of memory");
  png_infop info = png_create_info_struct(png);
  struct Guard {
    png_structp& p;
    png_infop& i;
    ~Guard() { png_destroy_write_struct(&p, &i); }
  } guard{png, info};
  png_set_write_fn(png, &out, appendBytes, noFlush);
  png_set_IHDR(png, info, png_uint_32(image.width), png_uint_32(image.height), 8, PNG_COLOR_TYPE_RGB,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
  png_write_info(png, info);
  std::vector<png_byte> row(std::size_t(image.width) * 3);
  for (int y = 0; y < image.height; ++y) {
    const float* src = &image.rgb[std::size_t(y) * std::size_t(image.width) * 3];
    for (std::size_t i = 0; i < row.size(); ++i) row[i] = encodeSrgb(src[i]);
    png_write_row(png, row.data());
  }
  png_write_end(png, nullptr);
  return out;
}

void writePng(const Image& image, const std::string& path) {
  blobtree::writeFileAtomic(path, encodePng(image));
}

Image readPng(const std::string& path) {
  std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(path.c_str(), "rb"), std::fclose);
  if (!f) throw Error("cannot open the PNG", FileLoc{path});
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, pngError, pngWarning);
  png_infop info = png_create_info_struct(png);
  struct Guard {
    png_structp& p;
    png_infop& i;
    ~Guard() { png_destroy_read_struct(&p, &i, nullptr); }
  } guard{png, info};
  png_init_io(png, f.get());
  png_read_info(png, info);
  png_set_strip_16(png);
  png_set_palette_to_rgb(png);
  png_set_gray_to_rgb(png);
  png_set_strip_alpha(png);
  png_read_update_info(png, info);
  Image img(int(png_get_image_width(png, info)), int(png_get_image_height(png, info)));
  std::vector<png_byte> row(png_get_rowbytes(png, info));
  for (int y = 0; y < img.height; ++y) {
    png_read_row(png, row.data(), nullptr);
    for (int x = 0; x < img.width * 3; ++x)
      img.rgb[std::size_t(y) * std::size_t(img.width) * 3 + std::size_t(x)] = decodeSrgb(row[std::size_t(x)]);
  }
  return img;
}

}  // namespace blot::render
