#pragma once
// A small RGB raster canvas for the apps' plots (eval_placer's learning curve as PNG): lines of a given
// width, solid or dashed, filled discs, rectangles and text in a built-in 5 x 7 pixel font (ASCII 32..126,
// scaled by an integer factor), written through our own PNG encoder (sensor/range_image_io.h). Pixel
// coordinates: x right, y down, origin at the top-left corner; anything outside the canvas is clipped.
#include <cstdint>
#include <string>
#include <vector>

namespace dishload::plot {

struct Rgb {
  std::uint8_t r{0}, g{0}, b{0};
};

/// "#rrggbb" to a colour; throws InvalidInput on anything else.
Rgb ParseColor(const std::string& hex);

class Canvas {
 public:
  /// A width x height canvas (both in [1, 8192], else InvalidInput) filled with `background`.
  Canvas(int width, int height, Rgb background = {255, 255, 255});
  int width() const { return width_; }
  int height() const { return height_; }
  Rgb At(int x, int y) const;  ///< throws InvalidInput outside the canvas

  void Set(int x, int y, Rgb c);  ///< ignored outside
  void FillRect(double x0, double y0, double x1, double y1, Rgb c);
  void StrokeRect(double x0, double y0, double x1, double y1, Rgb c, double line_width = 1.0);
  /// A segment as a capsule of diameter line_width. dash > 0: on/off runs of that length (pixels),
  /// starting at `dash_phase` along the segment (returned: the phase at its end, to continue a polyline).
  double Line(double x0, double y0, double x1, double y1, Rgb c, double line_width = 1.0, double dash = 0.0,
              double dash_phase = 0.0);
  void Disc(double cx, double cy, double radius, Rgb c);
  /// Text with its top-left at (x, y) when align = 0; align = 1 centres it on x, 2 puts its right end at x.
  /// Each glyph is 5 x 7 cells of `scale` pixels (descenders one more row), advance 6 * scale. Characters outside ASCII 32..126 draw '?'.
  void Text(double x, double y, const std::string& text, Rgb c, int scale = 1, int align = 0);
  static int TextWidth(const std::string& text, int scale = 1) { return static_cast<int>(text.size()) * 6 * scale - scale; }

  /// The canvas as an 8-bit RGB PNG file's bytes.
  std::string EncodePng() const;

 private:
  int width_, height_;
  std::vector<std::uint8_t> rgb_;
};

}  // namespace dishload::plot
