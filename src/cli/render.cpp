// finst render — PNG images of a labelled sequence.
// SPDX-License-Identifier: BSD-3-Clause
#include "commands.hpp"

#include "finst/io/output_folder.hpp"
#include "finst/io/pcd_sequence.hpp"

#include <png.h>

#include <cstdio>
#include <iostream>

namespace finst::cli {
namespace fs = std::filesystem;

namespace {

// A stable, well-spread colour per label (0 stays dark grey).
std::array<std::uint8_t, 3> label_colour(std::uint32_t label) {
  if (label == 0) return {40, 40, 40};
  const double hue = std::fmod(label * 0.618033988749895, 1.0);
  const double h6 = hue * 6;
  const double f = h6 - std::floor(h6);
  const auto c = [](double x) { return static_cast<std::uint8_t>(std::lround(60 + 195 * x)); };
  switch (static_cast<int>(h6) % 6) {
    case 0: return {c(1), c(f), c(0)};
    case 1: return {c(1 - f), c(1), c(0)};
    case 2: return {c(0), c(1), c(f)};
    case 3: return {c(0), c(1 - f), c(1)};
    case 4: return {c(f), c(0), c(1)};
    default: return {c(1), c(0), c(1 - f)};
  }
}

void write_png(const fs::path& path, int width, int height, const std::vector<std::uint8_t>& rgb) {
  std::FILE* f = std::fopen(path.string().c_str(), "wb");
  if (!f) throw io::Error(path.string() + ": cannot write");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(f);
    throw io::Error(path.string() + ": PNG encoding failed");
  }
  png_init_io(png, f);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), 8, PNG_COLOR_TYPE_RGB,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < height; ++y)
    png_write_row(png, const_cast<png_bytep>(rgb.data() + static_cast<std::size_t>(y) * width * 3));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fclose(f) != 0) throw io::Error(path.string() + ": cannot write");
}

}  // namespace

Runner add_render(CLI::App& app) {
  struct Options {
    std::string input, output;
    int every = 1;
  };
  auto o = std::make_shared<Options>();
  app.add_option("--input", o->input, "Folder of organized labelled frames")->required();
  app.add_option("--output", o->output, "Folder for the PNG images (never the input folder)")->required();
  app.add_option("--every", o->every, "Draw every n-th frame")->check(CLI::PositiveNumber)->capture_default_str();
  return [o] {
    const io::PcdSequence seq(o->input);
    io::prepare_output_folder(o->output, {o->input});
    Progress progress("finst render");
    for (std::size_t i = 0; i < seq.size(); i += static_cast<std::size_t>(o->every)) {
      const auto frame = io::read_frame<pcl::PointXYZRGBL>(seq.path(i));
      const auto& c = *frame.cloud;
      if (c.height <= 1) throw io::Error(seq.path(i).string() + ": not organized (height 1); cannot draw an image");
      const int w = static_cast<int>(c.width), h = static_cast<int>(c.height);
      // Left: the camera image; right: the labels.
      std::vector<std::uint8_t> rgb(static_cast<std::size_t>(2 * w) * h * 3, 0);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          const auto& p = c.at(x, y);
          std::uint8_t* left = &rgb[(static_cast<std::size_t>(y) * 2 * w + x) * 3];
          std::uint8_t* right = left + static_cast<std::size_t>(w) * 3;
          if (!std::isfinite(p.z)) continue;
          left[0] = p.r, left[1] = p.g, left[2] = p.b;
          const auto lc = label_colour(p.label);
          right[0] = lc[0], right[1] = lc[1], right[2] = lc[2];
        }
      write_png(fs::path(o->output) / (seq.path(i).stem().string() + ".png"), 2 * w, h, rgb);
      progress.update(static_cast<int>(i + 1), static_cast<int>(seq.size()));
    }
    progress.finish();
    std::cout << "finst render: images of " << o->input << " in " << o->output << '\n';
    return 0;
  };
}

}  // namespace finst::cli
