// finst — RGB images for the CLI: the label palette, text, PNG encoding.
// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace finst::cli {

using Rgb = std::array<std::uint8_t, 3>;

/// An 8-bit RGB image, rows top to bottom.
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  ///< width * height * 3

  Image() = default;
  Image(int w, int h, Rgb fill = {0, 0, 0});
  std::uint8_t* at(int x, int y) { return &rgb[(static_cast<std::size_t>(y) * width + x) * 3]; }
  const std::uint8_t* at(int x, int y) const { return &rgb[(static_cast<std::size_t>(y) * width + x) * 3]; }
  void set(int x, int y, Rgb c);  ///< ignores pixels outside the image
};

/// The colour of a label: 0 has none; label k > 0 takes entry (k - 1) mod 10
/// of the ten-colour palette listed in docs/cli.md, so a track keeps its
/// colour in every frame and in every image of a run.
Rgb label_colour(std::uint32_t label);

/// `a` * (1 - w) + `b` * w, rounded.
Rgb blend(const std::uint8_t* a, Rgb b, double w);

/// Text in a 5 × 7 pixel font scaled by `scale`, white with a one-cell black
/// outline, top-left corner at (x, y). Digits, space and the capitals
/// A D E F G H I L M N O P R S T U and '-'; other characters are drawn as a space.
void draw_text(Image& image, int x, int y, const std::string& text, int scale);
/// Width in pixels of `text` drawn at `scale`.
int text_width(const std::string& text, int scale);

/// The outline of the rectangle [x0, x1] × [y0, y1], clipped to the image.
void draw_rectangle(Image& image, int x0, int y0, int x1, int y1, Rgb colour);

/// `a` and `b` next to each other (heights may differ; the rest is black).
Image side_by_side(const Image& a, const Image& b, int gap);
/// Each output pixel the mean of a factor × factor block.
Image downscale(const Image& image, int factor);

/// PNG bytes of the image (libpng).
std::vector<std::uint8_t> encode_png(const Image& image);
/// Writes the image as a PNG file; throws io::Error naming the file.
void write_png(const std::filesystem::path& path, const Image& image);
/// Base64 of `bytes` (RFC 4648, with padding), for data: URLs.
std::string base64(const std::vector<std::uint8_t>& bytes);

}  // namespace finst::cli
