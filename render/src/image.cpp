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

namespace {

// The sRGB decoding curve (IEC 61966-2-1), in the precision of T.
template <class T>
T srgbToLinear(T s) {
  return s <= T(0.04045) ? s / T(12.92) : std::pow((s + T(0.055)) / T(1.055), T(2.4));
}

}  // namespace

Vec3 linearFromSrgb(const Vec3& shown) {
  return {srgbToLinear(shown.x), srgbToLinear(shown.y), srgbToLinear(shown.z)};
}

float decodeSrgb(std::uint8_t v) { return srgbToLinear(float(v) / 255); }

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

// PNG bytes of rows that `row(y, bytes)` fills: `channels` samples of `bitDepth` bits per
// pixel (16-bit samples big-endian, as PNG stores them), with an sRGB chunk for colour.
template <class Row>
std::string encodeRows(int width, int height, int colorType, int bitDepth, std::size_t bytesPerPixel, bool srgb,
                       Row&& row) {
  if (width <= 0 || height <= 0) throw Error("cannot write an empty image");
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
  png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), bitDepth, colorType, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  if (srgb) png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
  png_write_info(png, info);
  std::vector<png_byte> bytes(std::size_t(width) * bytesPerPixel);
  for (int y = 0; y < height; ++y) {
    row(y, bytes.data());
    png_write_row(png, bytes.data());
  }
  png_write_end(png, nullptr);
  return out;
}

void checkPass(const Image& image, std::size_t perPixel, const std::vector<float>& pass, const char* what) {
  if (pass.size() != std::size_t(image.width) * std::size_t(image.height) * perPixel)
    throw Error(std::string("the image has no ") + what + " pass (render with passes)");
}

}  // namespace

std::string encodePng(const Image& image) {
  const bool alpha = !image.alpha.empty();
  if (alpha) checkPass(image, 1, image.alpha, "alpha");
  const std::size_t w = std::size_t(image.width);
  // Colour sRGB-encoded; alpha (straight, not premultiplied) is linear coverage.
  return encodeRows(image.width, image.height, alpha ? PNG_COLOR_TYPE_RGBA : PNG_COLOR_TYPE_RGB, 8, alpha ? 4 : 3, true,
                    [&](int y, png_byte* row) {
                      const float* src = &image.rgb[std::size_t(y) * w * 3];
                      for (std::size_t x = 0; x < w; ++x) {
                        png_byte* o = row + x * (alpha ? 4 : 3);
                        for (int c = 0; c < 3; ++c) o[c] = encodeSrgb(src[x * 3 + std::size_t(c)]);
                        if (alpha)
                          o[3] = png_byte(std::lround(255 * std::clamp(image.alpha[std::size_t(y) * w + x], 0.f, 1.f)));
                      }
                    });
}

void writePng(const Image& image, const std::string& path) {
  blobtree::writeFileAtomic(path, encodePng(image));
}

std::string encodeDepthPng(const Image& image, double nearDepth, double farDepth) {
  checkPass(image, 1, image.depth, "depth");
  if (!(farDepth > nearDepth)) throw Error("the depth range must not be empty");
  const std::size_t w = std::size_t(image.width);
  return encodeRows(image.width, image.height, PNG_COLOR_TYPE_GRAY, 16, 2, false, [&](int y, png_byte* row) {
    for (std::size_t x = 0; x < w; ++x) {
      const float d = image.depth[std::size_t(y) * w + x];
      const double u = std::isfinite(d) ? std::clamp((d - nearDepth) / (farDepth - nearDepth), 0.0, 1.0) : 1.0;
      const auto v = std::uint16_t(std::lround(65535 * u));
      row[2 * x] = png_byte(v >> 8), row[2 * x + 1] = png_byte(v & 0xff);
    }
  });
}

std::string encodeNormalPng(const Image& image) {
  checkPass(image, 3, image.normal, "normal");
  const std::size_t w = std::size_t(image.width);
  return encodeRows(image.width, image.height, PNG_COLOR_TYPE_RGB, 8, 3, false, [&](int y, png_byte* row) {
    for (std::size_t i = 0; i < 3 * w; ++i) {
      const float n = image.normal[std::size_t(y) * w * 3 + i];
      row[i] = std::isfinite(n) ? png_byte(std::lround(127.5 * (std::clamp(n, -1.f, 1.f) + 1))) : png_byte(0);
    }
  });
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
  const bool alpha = (png_get_color_type(png, info) & PNG_COLOR_MASK_ALPHA) != 0 || png_get_valid(png, info, PNG_INFO_tRNS);
  if (alpha) png_set_tRNS_to_alpha(png);
  png_read_update_info(png, info);
  Image img(int(png_get_image_width(png, info)), int(png_get_image_height(png, info)));
  if (alpha) img.alpha.assign(std::size_t(img.width) * std::size_t(img.height), 1.f);
  const std::size_t channels = alpha ? 4 : 3, w = std::size_t(img.width);
  std::vector<png_byte> row(png_get_rowbytes(png, info));
  for (int y = 0; y < img.height; ++y) {
    png_read_row(png, row.data(), nullptr);
    for (std::size_t x = 0; x < w; ++x) {
      for (std::size_t c = 0; c < 3; ++c) img.rgb[(std::size_t(y) * w + x) * 3 + c] = decodeSrgb(row[x * channels + c]);
      if (alpha) img.alpha[std::size_t(y) * w + x] = float(row[x * channels + 3]) / 255.f;
    }
  }
  return img;
}

}  // namespace blot::render
