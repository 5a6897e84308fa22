#pragma once
// An RGB image in memory (row 0 at the top), PNG files (libpng), colour maps and the overlay
// drawing the renderer does on the CPU after the GL pass: text in a built-in 5x7 bitmap font,
// filled rectangles, the legend and the caption. No GL here.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace scree::render {

/// A colour, components in [0, 1].
struct Rgb {
  float r = 0, g = 0, b = 0;
  bool operator==(const Rgb&) const = default;
};

/// An 8-bit RGB image; pixel (x, y) with y = 0 at the top.
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  ///< width * height * 3 bytes, row-major from the top

  Image() = default;
  Image(int w, int h, Rgb fill = {1, 1, 1});
  std::uint8_t* at(int x, int y) { return &rgb[(static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)) * 3]; }
  const std::uint8_t* at(int x, int y) const {
    return &rgb[(static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)) * 3];
  }
  /// Blend `c` over pixel (x, y) with opacity `a`; clipped to the image.
  void blend(int x, int y, Rgb c, float a = 1.0f);
  void fill_rect(int x0, int y0, int w, int h, Rgb c, float a = 1.0f);
  void frame_rect(int x0, int y0, int w, int h, Rgb c);
};

/// Write `img` as an 8-bit RGB PNG. Throws scree::Error naming the file if it cannot be written.
void write_png(const std::string& path, const Image& img);
/// Read an 8-bit RGB or RGBA PNG (alpha dropped). Throws scree::Error naming the file.
Image read_png(const std::string& path);

/// Mean absolute difference per channel (0..255) and the fraction of pixels whose largest
/// channel difference exceeds `tol`; images of different sizes differ completely.
struct ImageDiff {
  double mean_abs = 0;
  double frac_differing = 0;
};
ImageDiff compare(const Image& a, const Image& b, int tol = 24);

// ---------------------------------------------------------------- colour maps

/// The names the colour maps answer to, in documentation order.
const std::vector<std::string>& colormap_names();
/// True if `name` is a colour map.
bool is_colormap(std::string_view name);
/// The colour of t in [0, 1] (clamped) under colour map `name` (throws for an unknown one).
Rgb colormap(std::string_view name, double t);
/// A colour of a categorical palette (materials, inside/outside): distinct, repeating after 10.
Rgb category_color(int k);
/// A named colour ("grey", "red", ...) or "#rrggbb"; false if it is neither.
bool parse_color(std::string_view s, Rgb& out);
/// The names parse_color knows.
const std::vector<std::string>& color_names();

// ---------------------------------------------------------------- text

constexpr int kGlyphW = 5, kGlyphH = 7;
/// Width in pixels of `s` drawn at integer `scale` (glyphs 6 x scale apart).
int text_width(std::string_view s, int scale);
/// Draw `s` with its top-left corner at (x, y); printable ASCII, other bytes as '?'.
void draw_text(Image& img, int x, int y, std::string_view s, Rgb c, int scale);
/// The 7 rows of a glyph (bit 4 = leftmost column); for tests.
std::array<std::uint8_t, kGlyphH> glyph(char ch);

}  // namespace scree::render
