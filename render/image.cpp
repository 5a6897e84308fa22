#include "render/image.hpp"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "engine/core/error.hpp"

namespace scree::render {

Image::Image(int w, int h, Rgb fill) : width(w), height(h), rgb(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3) {
  const std::uint8_t c[3] = {static_cast<std::uint8_t>(std::lround(fill.r * 255)), static_cast<std::uint8_t>(std::lround(fill.g * 255)),
                             static_cast<std::uint8_t>(std::lround(fill.b * 255))};
  for (std::size_t i = 0; i < rgb.size(); i += 3) std::memcpy(&rgb[i], c, 3);
}

void Image::blend(int x, int y, Rgb c, float a) {
  if (x < 0 || y < 0 || x >= width || y >= height) return;
  std::uint8_t* p = at(x, y);
  const float v[3] = {c.r, c.g, c.b};
  for (int k = 0; k < 3; ++k) {
    const float o = static_cast<float>(p[k]) / 255.0f;
    const float n = std::clamp(o + (v[k] - o) * a, 0.0f, 1.0f);
    p[k] = static_cast<std::uint8_t>(std::lround(n * 255.0f));
  }
}

void Image::fill_rect(int x0, int y0, int w, int h, Rgb c, float a) {
  for (int y = std::max(0, y0); y < std::min(height, y0 + h); ++y)
    for (int x = std::max(0, x0); x < std::min(width, x0 + w); ++x) blend(x, y, c, a);
}

void Image::frame_rect(int x0, int y0, int w, int h, Rgb c) {
  fill_rect(x0, y0, w, 1, c);
  fill_rect(x0, y0 + h - 1, w, 1, c);
  fill_rect(x0, y0, 1, h, c);
  fill_rect(x0 + w - 1, y0, 1, h, c);
}

// ---------------------------------------------------------------- PNG

namespace {
struct FileCloser {
  void operator()(FILE* f) const {
    if (f) std::fclose(f);
  }
};
// libpng reports errors through a longjmp; these turn them into a message we can throw later
void png_error_fn(png_structp png, png_const_charp msg) {
  auto* buf = static_cast<std::string*>(png_get_error_ptr(png));
  if (buf) *buf = msg;
  png_longjmp(png, 1);
}
void png_warn_fn(png_structp, png_const_charp) {}
}  // namespace

void write_png(const std::string& path, const Image& img) {
  if (img.width <= 0 || img.height <= 0) throw Error("cannot write '" + path + "': the image is empty");
  std::unique_ptr<FILE, FileCloser> f(std::fopen(path.c_str(), "wb"));
  if (!f) throw Error("cannot write '" + path + "': " + std::strerror(errno));
  std::string err;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &err, png_error_fn, png_warn_fn);
  if (!png) throw Error("cannot write '" + path + "': libpng failed to start");
  png_infop info = png_create_info_struct(png);
  std::vector<png_bytep> rows(static_cast<std::size_t>(img.height));
  for (int y = 0; y < img.height; ++y) rows[static_cast<std::size_t>(y)] = const_cast<png_bytep>(img.at(0, y));
  volatile bool ok = false;
  if (info && setjmp(png_jmpbuf(png)) == 0) {
    png_init_io(png, f.get());
    png_set_IHDR(png, info, static_cast<png_uint_32>(img.width), static_cast<png_uint_32>(img.height), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_compression_level(png, 6);
    png_write_info(png, info);
    png_write_image(png, rows.data());
    png_write_end(png, nullptr);
    ok = true;
  }
  png_destroy_write_struct(&png, &info);
  const bool closed = std::fclose(f.release()) == 0;
  if (!ok) throw Error("cannot write '" + path + "': " + (err.empty() ? "libpng error" : err));
  if (!closed) throw Error("cannot write '" + path + "': " + std::strerror(errno));
}

Image read_png(const std::string& path) {
  std::unique_ptr<FILE, FileCloser> f(std::fopen(path.c_str(), "rb"));
  if (!f) throw Error("cannot read '" + path + "': " + std::strerror(errno));
  std::string err;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &err, png_error_fn, png_warn_fn);
  if (!png) throw Error("cannot read '" + path + "': libpng failed to start");
  png_infop info = png_create_info_struct(png);
  Image img;
  std::vector<png_bytep> rows;
  std::vector<std::uint8_t> rgba;
  volatile bool ok = false;
  if (info && setjmp(png_jmpbuf(png)) == 0) {
    png_init_io(png, f.get());
    png_read_info(png, info);
    png_set_strip_16(png);
    png_set_expand(png);
    png_set_gray_to_rgb(png);
    png_set_add_alpha(png, 0xff, PNG_FILLER_AFTER);
    png_read_update_info(png, info);
    const int w = static_cast<int>(png_get_image_width(png, info)), h = static_cast<int>(png_get_image_height(png, info));
    rgba.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 4);
    rows.resize(static_cast<std::size_t>(h));
    for (int y = 0; y < h; ++y) rows[static_cast<std::size_t>(y)] = &rgba[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) * 4];
    png_read_image(png, rows.data());
    png_read_end(png, nullptr);
    img = Image(w, h);
    for (std::size_t i = 0, n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h); i < n; ++i) std::memcpy(&img.rgb[3 * i], &rgba[4 * i], 3);
    ok = true;
  }
  png_destroy_read_struct(&png, &info, nullptr);
  if (!ok) throw Error("cannot read '" + path + "': " + (err.empty() ? "not a PNG file" : err));
  return img;
}

ImageDiff compare(const Image& a, const Image& b, int tol) {
  if (a.width != b.width || a.height != b.height) return {255.0, 1.0};
  const std::size_t n = static_cast<std::size_t>(a.width) * static_cast<std::size_t>(a.height);
  if (n == 0) return {};
  double sum = 0;
  std::size_t differ = 0;
  for (std::size_t i = 0; i < n; ++i) {
    int worst = 0;
    for (int k = 0; k < 3; ++k) {
      const int d =
          std::abs(static_cast<int>(a.rgb[3 * i + static_cast<std::size_t>(k)]) - static_cast<int>(b.rgb[3 * i + static_cast<std::size_t>(k)]));
      sum += d;
      worst = std::max(worst, d);
    }
    if (worst > tol) ++differ;
  }
  return {sum / static_cast<double>(3 * n), static_cast<double>(differ) / static_cast<double>(n)};
}

// ---------------------------------------------------------------- colour maps

namespace {
Rgb hex(unsigned v) {
  return {static_cast<float>((v >> 16) & 0xff) / 255.0f, static_cast<float>((v >> 8) & 0xff) / 255.0f, static_cast<float>(v & 0xff) / 255.0f};
}

struct Map {
  const char* name;
  std::vector<unsigned> stops;  // evenly spaced
};
const std::vector<Map>& maps() {
  static const std::vector<Map> m = {
      {"viridis", {0x440154, 0x482475, 0x414487, 0x355f8d, 0x2a788e, 0x21918c, 0x22a884, 0x44bf70, 0x7ad151, 0xbddf26, 0xfde725}},
      {"inferno", {0x000004, 0x1b0c41, 0x4a0c6b, 0x781c6d, 0xa52c60, 0xcf4446, 0xed6925, 0xfb9b06, 0xf7d13d, 0xfcffa4}},
      {"coolwarm", {0x3b4cc0, 0x8db0fe, 0xdddddd, 0xf49a7b, 0xb40426}},
      {"rainbow", {0x2040ff, 0x00c0ff, 0x20d040, 0xffe000, 0xff8000, 0xe01010}},
      {"gray", {0x1a1a1a, 0xf0f0f0}},
  };
  return m;
}
}  // namespace

const std::vector<std::string>& colormap_names() {
  static const std::vector<std::string> n = [] {
    std::vector<std::string> v;
    for (const Map& m : maps()) v.emplace_back(m.name);
    return v;
  }();
  return n;
}

bool is_colormap(std::string_view name) {
  for (const Map& m : maps())
    if (name == m.name) return true;
  return name == "grey";
}

Rgb colormap(std::string_view name, double t) {
  if (name == "grey") name = "gray";
  const Map* map = nullptr;
  for (const Map& m : maps())
    if (name == m.name) map = &m;
  if (!map) throw Error("unknown colour map '" + std::string(name) + "'");
  if (!std::isfinite(t)) t = 0;
  t = std::clamp(t, 0.0, 1.0);
  const double s = t * static_cast<double>(map->stops.size() - 1);
  const std::size_t i = std::min(static_cast<std::size_t>(s), map->stops.size() - 2);
  const float f = static_cast<float>(s - static_cast<double>(i));
  const Rgb a = hex(map->stops[i]), b = hex(map->stops[i + 1]);
  return {a.r + (b.r - a.r) * f, a.g + (b.g - a.g) * f, a.b + (b.b - a.b) * f};
}

Rgb category_color(int k) {
  static const unsigned pal[10] = {0xc8a165, 0x4e79a7, 0xe15759, 0x59a14f, 0xb07aa1, 0xf28e2b, 0x76b7b2, 0xedc948, 0x9c755f, 0xbab0ac};
  return hex(pal[((k % 10) + 10) % 10]);
}

namespace {
const std::vector<std::pair<std::string, unsigned>>& named() {
  static const std::vector<std::pair<std::string, unsigned>> n = {
      {"grey", 0x9a9a9a}, {"gray", 0x9a9a9a},   {"white", 0xffffff},  {"black", 0x000000}, {"red", 0xd62728},   {"green", 0x2ca02c},
      {"blue", 0x1f77b4}, {"orange", 0xff7f0e}, {"yellow", 0xf0d020}, {"sand", 0xc8a165},  {"steel", 0x8796a8}, {"brown", 0x8c564b}};
  return n;
}
}  // namespace

const std::vector<std::string>& color_names() {
  static const std::vector<std::string> v = [] {
    std::vector<std::string> r;
    for (const auto& [k, c] : named()) r.push_back(k);
    return r;
  }();
  return v;
}

bool parse_color(std::string_view s, Rgb& out) {
  for (const auto& [k, c] : named())
    if (s == k) {
      out = hex(c);
      return true;
    }
  if (s.size() == 7 && s[0] == '#') {
    unsigned v = 0;
    for (std::size_t i = 1; i < 7; ++i) {
      const char ch = s[i];
      unsigned d;
      if (ch >= '0' && ch <= '9')
        d = static_cast<unsigned>(ch - '0');
      else if (ch >= 'a' && ch <= 'f')
        d = static_cast<unsigned>(ch - 'a' + 10);
      else if (ch >= 'A' && ch <= 'F')
        d = static_cast<unsigned>(ch - 'A' + 10);
      else
        return false;
      v = v * 16 + d;
    }
    out = hex(v);
    return true;
  }
  return false;
}

}  // namespace scree::render
