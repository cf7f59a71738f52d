// The CLI's images, plots and report, through the subcommands themselves:
// a hand-made labelled frame rendered and decoded back, a report of
// hand-made runs with known scores.
// SPDX-License-Identifier: BSD-3-Clause
#include "commands.hpp"
#include "config_json.hpp"
#include "frame_image.hpp"
#include "image.hpp"
#include "svg_plot.hpp"
#include "scratch_folder.hpp"

#include "finst/io/pcd_sequence.hpp"
#include "finst/parameter_table.hpp"

#include <gtest/gtest.h>
#include <png.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <limits>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

namespace {
namespace fs = std::filesystem;
using finst::cli::Rgb;

fs::path fresh_folder(const std::string& name) { return finst::testing::scratch_folder("cli/" + name); }

// Runs a subcommand as `finst <args>` would, minus the process.
int run_subcommand(finst::cli::Runner (*add)(CLI::App&), std::vector<std::string> args) {
  CLI::App app;
  const finst::cli::Runner run = add(app);
  std::reverse(args.begin(), args.end());  // CLI11 takes them last first
  app.parse(args);
  return run();
}

struct Decoded {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
  Rgb at(int x, int y) const {
    const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

Decoded read_png(const fs::path& file) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  EXPECT_TRUE(png_image_begin_read_from_file(&image, file.string().c_str())) << file;
  image.format = PNG_FORMAT_RGB;
  Decoded d;
  d.width = static_cast<int>(image.width), d.height = static_cast<int>(image.height);
  d.rgb.resize(PNG_IMAGE_SIZE(image));
  EXPECT_TRUE(png_image_finish_read(&image, nullptr, d.rgb.data(), 0, nullptr)) << file;
  return d;
}

// 40 × 30 frame, every point at 1 m in grey (100, 100, 100): `label_a` on
// columns 2-15, `label_b` on columns 24-37 (rows 2-27), one point without
// depth at (20, 24), the rest background.
pcl::PointCloud<pcl::PointXYZRGBL> tiny_frame(std::uint32_t label_a, std::uint32_t label_b) {
  pcl::PointCloud<pcl::PointXYZRGBL> c;
  c.resize(40 * 30);
  c.width = 40, c.height = 30;
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x) {
      auto& p = c.at(x, y);
      p.x = 0.01f * static_cast<float>(x - 20), p.y = 0.01f * static_cast<float>(y - 15), p.z = 1;
      p.r = p.g = p.b = 100;
      p.label = 0;
      if (y >= 2 && y <= 27 && x >= 2 && x <= 15) p.label = label_a;
      if (y >= 2 && y <= 27 && x >= 24 && x <= 37) p.label = label_b;
    }
  c.at(20, 24).x = c.at(20, 24).y = c.at(20, 24).z = std::numeric_limits<float>::quiet_NaN();
  return c;
}

void write_text(const fs::path& file, const std::string& text) { std::ofstream(file) << text; }

TEST(CliRender, HandMadeFrameDecodesToTheDocumentedColours) {
  const fs::path root = fresh_folder("render");
  fs::create_directories(root / "result");
  fs::create_directories(root / "truth");
  finst::io::write_labelled(root / "result" / "f_0.pcd", tiny_frame(1, 2));
  finst::io::write_labelled(root / "truth" / "f_0.pcd", tiny_frame(5, 0));
  // Rectification split object 2 in frame 0.
  write_text(root / "result" / "tracks.csv",
             "frame,track_id,points,mean_x,mean_y,mean_z,state,rectified\n0,1,364,0,0,1,new,none\n"
             "0,2,364,0,0,1,new,split\n");
  ASSERT_EQ(0, run_subcommand(finst::cli::add_render, {"--input", (root / "result").string(), "--truth",
                                                       (root / "truth").string(), "--output", (root / "png").string()}));
  const Decoded png = read_png(root / "png" / "f_0.png");
  ASSERT_EQ(png.width, 40 + 4 + 40);  // truth | 4 px gap | result
  ASSERT_EQ(png.height, 30);
  const int r = 44;  // the result's left edge
  // docs/cli.md: 0.4 × camera + 0.6 × palette; label 1 (31, 119, 180), 2 (255, 127, 14), 5 (148, 103, 189).
  EXPECT_EQ(png.at(r + 3, 24), (Rgb{59, 111, 148}));
  EXPECT_EQ(png.at(r + 36, 24), (Rgb{193, 116, 48}));
  EXPECT_EQ(png.at(3, 24), (Rgb{129, 102, 153}));      // truth label 5
  EXPECT_EQ(png.at(36, 24), (Rgb{100, 100, 100}));     // truth has no second object
  EXPECT_EQ(png.at(r + 18, 24), (Rgb{100, 100, 100}));  // background: the camera colour
  EXPECT_EQ(png.at(r + 20, 24), (Rgb{0, 0, 0}));        // no depth
  EXPECT_EQ(png.at(r + 23, 20), (Rgb{255, 255, 255}));  // the box around the split object
  EXPECT_EQ(png.at(r + 1, 20), (Rgb{100, 100, 100}));   // none around the other
  EXPECT_EQ(png.at(42, 10), (Rgb{0, 0, 0}));            // the gap
  // The ID "1" at the object's pixel centre (8.5, 14.5): the 5 × 7 glyph's top
  // stroke at column 2, its foot at columns 1-3, one outline cell around.
  EXPECT_EQ(png.at(r + 9, 12), (Rgb{255, 255, 255}));
  for (int x = 8; x <= 10; ++x) EXPECT_EQ(png.at(r + x, 18), (Rgb{255, 255, 255})) << x;
  EXPECT_EQ(png.at(r + 7, 18), (Rgb{0, 0, 0}));
  EXPECT_EQ(png.at(r + 10, 12), (Rgb{0, 0, 0}));
  EXPECT_EQ(png.at(r + 11, 12), (Rgb{59, 111, 148}));  // two cells from the stroke: the object again
}

TEST(CliRender, RefusesWhatItCannotDraw) {
  const fs::path root = fresh_folder("render_bad");
  fs::create_directories(root / "flat");
  auto cloud = tiny_frame(1, 2);
  cloud.width = 40 * 30, cloud.height = 1;
  finst::io::write_labelled(root / "flat" / "f_0.pcd", cloud);
  try {
    run_subcommand(finst::cli::add_render, {"--input", (root / "flat").string(), "--output", (root / "png").string()});
    FAIL() << "an unorganized frame was drawn";
  } catch (const finst::io::Error& e) {
    EXPECT_NE(std::string(e.what()).find("f_0.pcd: not an organized cloud"), std::string::npos) << e.what();
  }
  write_text(root / "flat" / "tracks.csv", "frame,track_id,rectified\n0,x,split\n");
  try {
    finst::cli::read_rectification_events(root / "flat" / "tracks.csv");
    FAIL() << "a malformed tracks.csv was read";
  } catch (const finst::io::Error& e) {
    EXPECT_NE(std::string(e.what()).find("tracks.csv:2"), std::string::npos) << e.what();
  }
}

TEST(CliImage, Base64MatchesRfc4648Vectors) {
  const auto b64 = [](const std::string& s) { return finst::cli::base64(std::vector<std::uint8_t>(s.begin(), s.end())); };
  EXPECT_EQ(b64(""), "");
  EXPECT_EQ(b64("f"), "Zg==");
  EXPECT_EQ(b64("fo"), "Zm8=");
  EXPECT_EQ(b64("foo"), "Zm9v");
  EXPECT_EQ(b64("foob"), "Zm9vYg==");
  EXPECT_EQ(b64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(b64("foobar"), "Zm9vYmFy");
}

TEST(CliPlot, TicksCoverTheRangeAtOneTwoFiveSteps) {
  EXPECT_EQ(finst::cli::nice_ticks(0, 1, 5), (std::vector<double>{0, 0.2, 0.4, 0.6000000000000001, 0.8, 1}));
  const auto t = finst::cli::nice_ticks(-0.3, 299, 8);
  ASSERT_GE(t.size(), 2u);
  EXPECT_DOUBLE_EQ(t[1] - t[0], 50);
  EXPECT_DOUBLE_EQ(t.front(), 0);
  EXPECT_DOUBLE_EQ(t.back(), 250);
}

// name (attr="value")* with optional white space around: the tag's name in `name`.
bool tag_is_well_formed(const std::string& tag, std::string& name) {
  const auto alpha = [](char c) { return std::isalpha(static_cast<unsigned char>(c)) != 0; };
  const auto alnum = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0; };
  const auto space = [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; };
  std::size_t i = 0;
  if (tag.empty() || !alpha(tag[0])) return false;
  while (i < tag.size() && alnum(tag[i])) ++i;
  name = tag.substr(0, i);
  while (i < tag.size()) {
    if (!space(tag[i])) return false;
    while (i < tag.size() && space(tag[i])) ++i;
    if (i == tag.size()) return true;
    if (!alpha(tag[i])) return false;
    while (i < tag.size() && (alnum(tag[i]) || tag[i] == ':' || tag[i] == '-')) ++i;
    if (tag.compare(i, 2, "=\"") != 0) return false;
    i += 2;
    while (i < tag.size() && tag[i] != '"') {
      if (tag[i] == '<' || tag[i] == '>') return false;
      ++i;
    }
    if (i == tag.size()) return false;
    ++i;  // the closing quote
  }
  return true;
}

// Tags balanced and nested, attribute values quoted, nothing fetched from
// outside: what a strict reader of the report needs. Returns "" or the fault.
std::string html_fault(const std::string& html) {
  static const std::vector<std::string> void_elements = {"meta", "img", "br", "hr", "link", "input"};
  std::vector<std::string> open;
  std::size_t i = 0;
  while ((i = html.find('<', i)) != std::string::npos) {
    if (html.compare(i, 9, "<!DOCTYPE") == 0 || html.compare(i, 4, "<!--") == 0) {
      i = html.find('>', i);
      continue;
    }
    const std::size_t end = html.find('>', i);
    if (end == std::string::npos) return "unterminated tag at " + std::to_string(i);
    std::string tag = html.substr(i + 1, end - i - 1);
    i = end + 1;
    const bool closing = !tag.empty() && tag[0] == '/';
    const bool self_closing = !tag.empty() && tag.back() == '/';
    if (closing) tag.erase(0, 1);
    if (self_closing) tag.pop_back();
    std::string name;
    if (!tag_is_well_formed(tag, name)) return "malformed tag <" + tag.substr(0, 60) + ">";
    if (closing) {
      if (open.empty() || open.back() != name) return "</" + name + "> closes " + (open.empty() ? "nothing" : open.back());
      open.pop_back();
    } else if (!self_closing && std::find(void_elements.begin(), void_elements.end(), name) == void_elements.end()) {
      open.push_back(name);
      if (name == "style") {  // raw text up to </style>
        i = html.find("</style>", i);
        if (i == std::string::npos) return "unterminated <style>";
      }
    }
  }
  if (!open.empty()) return "<" + open.back() + "> never closed";
  return "";
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t i = text.find(what); i != std::string::npos; i = text.find(what, i + 1)) ++n;
  return n;
}

TEST(CliReport, OnePlotPerMethodKnownScoresAndStrictHtml) {
  const fs::path root = fresh_folder("report");
  for (const char* f : {"truth", "perfect", "empty"}) fs::create_directories(root / f);
  for (int k = 0; k < 3; ++k) {
    const std::string name = "f_" + std::to_string(k) + ".pcd";
    finst::io::write_labelled(root / "truth" / name, tiny_frame(1, 2));
    finst::io::write_labelled(root / "perfect" / name, tiny_frame(7, 8));  // other IDs, same objects
    finst::io::write_labelled(root / "empty" / name, tiny_frame(0, 0));    // finds nothing
  }
  write_text(root / "perfect" / "run.json", R"({"method": "proposed"})");
  write_text(root / "empty" / "run.json", R"({"method": "location_only"})");
  // 2 ms, 4 ms, 6 ms: mean 4, population std 1.633, p99 6.
  write_text(root / "perfect" / "timing.csv", "frame,total_ms,tracking_ms\n0,2,1\n1,4,1\n2,6,1\n");
  testing::internal::CaptureStdout();
  ASSERT_EQ(0, run_subcommand(finst::cli::add_report,
                              {"--truth", (root / "truth").string(), "--result", (root / "perfect").string(), "--result",
                               (root / "empty").string(), "--output", (root / "report").string()}));
  const std::string printed = testing::internal::GetCapturedStdout();
  std::ifstream in(root / "report" / "report.html");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string html = ss.str();
  EXPECT_EQ(html_fault(html), "");
  // The checker itself: each of these is caught.
  EXPECT_NE(html_fault("<p><b>x</p></b>"), "");
  EXPECT_NE(html_fault("<img src=x>"), "");
  EXPECT_NE(html_fault("<div><svg></svg>"), "");
  EXPECT_EQ(count(html, "class=\"plot pmota\""), 2u);   // Fig. 10, one per method
  EXPECT_EQ(count(html, "class=\"plot timing\""), 1u);  // the run without timing.csv says so
  EXPECT_NE(html.find("no timing.csv"), std::string::npos);
  // Table I rows: every point right (IDs differ, the matching is per frame) → 1; nothing found → 0.
  EXPECT_NE(html.find("<td class=\"name\">proposed</td><td>1.0000</td><td>0.0000</td>"
                      "<td>1.0000</td><td>0</td><td>4.00</td><td>1.63</td><td>6.00</td>"),
            std::string::npos)
      << html.substr(0, 3000);
  EXPECT_NE(html.find("<td class=\"name\">location_only</td><td>0.0000</td>"), std::string::npos);
  EXPECT_NE(printed.find("proposed"), std::string::npos);
  // Offline: images inline, nothing fetched.
  EXPECT_EQ(count(html, "src=\"http"), 0u);
  EXPECT_EQ(count(html, "href=\"http"), 0u);
  EXPECT_EQ(count(html, "<script"), 0u);
  // The worst frames of each method, at least 10 apart: of three frames, one
  // each; PNG bytes (base64 of the PNG signature).
  EXPECT_EQ(count(html, "src=\"data:image/png;base64,iVBORw0KGgo"), 2u);
  // Two runs of one method are told apart by their folders.
  testing::internal::CaptureStdout();
  ASSERT_EQ(0, run_subcommand(finst::cli::add_report, {"--result", (root / "perfect").string(), "--result",
                                                       (root / "perfect").string(), "--output", (root / "twice").string()}));
  const std::string twice = testing::internal::GetCapturedStdout();
  EXPECT_EQ(count(twice, "proposed (perfect)"), 2u) << twice;
  // The input folders are refused as the output.
  EXPECT_THROW(run_subcommand(finst::cli::add_report, {"--result", (root / "perfect").string(), "--output",
                                                       (root / "perfect").string()}),
               finst::io::Error);
}

TEST(CliConfig, EveryParameterRoundTripsAndTyposAreNamed) {
  const fs::path root = fresh_folder("config");
  write_text(root / "c.json", R"({"method": "location",
    "front_end": {"band": {"height_margin": 0.007, "enabled": false}, "workspace": {"centre": [0.1, 0.2, 1.3]},
                  "clustering": {"min_size": 12}},
    "rectification": {"graph": {"gate": "normalized_l2"}, "keep_unobserved": 4},
    "tracker": {"window": 7}})");
  const finst::IndividuatorConfig c = finst::cli::read_config_file((root / "c.json").string());
  EXPECT_EQ(c.method, finst::Method::location_only);
  EXPECT_FLOAT_EQ(c.front_end.band.height_margin, 0.007f);
  EXPECT_FALSE(c.front_end.band.enabled);
  ASSERT_TRUE(c.front_end.workspace.centre.has_value());
  EXPECT_FLOAT_EQ(c.front_end.workspace.centre->z(), 1.3f);
  EXPECT_EQ(c.front_end.clustering.min_size, 12u);
  EXPECT_EQ(c.rectification.graph.gate, finst::AmbiguityGate::normalized_l2);
  EXPECT_EQ(c.rectification.keep_unobserved, 4);
  EXPECT_EQ(c.tracker.window, 7);
  EXPECT_EQ(c.front_end.leaf, finst::IndividuatorConfig{}.front_end.leaf);  // absent: the default
  // What run.json records reads back to the same configuration.
  const nlohmann::json j = finst::cli::config_to_json(c);
  EXPECT_EQ(j["front_end"]["band"]["height_margin"].get<float>(), 0.007f);
  write_text(root / "again.json", j.dump());
  EXPECT_EQ(finst::cli::config_to_json(finst::cli::read_config_file((root / "again.json").string())), j);
  // A typo, a wrong type, a negative count: each named.
  const auto error_of = [&](const std::string& text) {
    write_text(root / "bad.json", text);
    try {
      finst::cli::read_config_file((root / "bad.json").string());
    } catch (const finst::io::Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of(R"({"front_end": {"band": {"hieght_margin": 0.01}}})").find("'front_end.band.hieght_margin' is not a parameter"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"tracker": {"window": "five"}})").find("'tracker.window' must be an integer"), std::string::npos);
  EXPECT_NE(error_of(R"({"front_end": {"clustering": {"min_size": -3}}})").find("'front_end.clustering.min_size'"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"tracker": {"window": 10000000000}})").find("'tracker.window' is out of range"), std::string::npos);
  EXPECT_NE(error_of(R"({"front_end": 3})").find("'front_end' must be an object"), std::string::npos);
  EXPECT_NE(error_of(R"({"front_end": {"band": {"viewpoint": [0, 0, 0]}}})").find("is now 'sensor.viewpoint'"), std::string::npos);
  EXPECT_NE(error_of(R"({"tracker": {"window": 0}})").find("window"), std::string::npos);  // validated
}

// Every parameter of the table (parameter_table.hpp) round-trips through
// --config and run.json, and docs/parameters.md shows each one: its JSON
// block is the defaults, and the section of its top-level key has a row.
TEST(CliConfig, EveryParameterOfTheTableIsReadWrittenAndDocumented) {
  const fs::path root = fresh_folder("config_table");
  write_text(root / "c.json", R"({"rectification": {"registration": {"min_support": 2.5}, "gsf": {"merge_distance": 3},
    "gmm": {"tolerance": 0.001}}, "sensor": {"viewpoint": [0.1, 0, 0]}})");
  const finst::IndividuatorConfig c = finst::cli::read_config_file((root / "c.json").string());
  EXPECT_EQ(c.rectification.registration.min_support, 2.5);
  EXPECT_EQ(c.rectification.gsf.merge_distance, 3.0);
  EXPECT_EQ(c.rectification.gmm.tolerance, 0.001);
  EXPECT_FLOAT_EQ(c.sensor.viewpoint[0], 0.1f);
  const nlohmann::json defaults = finst::cli::config_to_json(finst::IndividuatorConfig{});
  std::vector<std::string> paths;
  const finst::IndividuatorConfig defaults_config;
  finst::for_each_parameter(defaults_config, [&](const std::string& path, const auto&) { paths.push_back(path); });
  std::size_t written = 0;
  for (const auto& path : paths) {
    std::string ptr = "/" + path;
    std::replace(ptr.begin(), ptr.end(), '.', '/');
    written += defaults.contains(nlohmann::json::json_pointer(ptr));
  }
  EXPECT_EQ(written, paths.size() - 3);  // all but the workspace's unset centre, box_min, box_max
  // The docs page.
  std::ifstream in(std::string(FINST_SOURCE_DIR) + "/docs/parameters.md");
  ASSERT_TRUE(in) << "docs/parameters.md";
  const std::string doc((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t open = doc.find("```json\n"), close = doc.find("```", open + 8);
  ASSERT_NE(open, std::string::npos);
  const nlohmann::json shown = nlohmann::json::parse(doc.substr(open + 8, close - open - 8));
  // Same keys, same values (numbers to 6 digits, as the page writes them).
  const auto same = [](const auto& self, const nlohmann::json& a, const nlohmann::json& b, const std::string& where) -> void {
    if (a.is_number() && b.is_number()) {
      const double x = a.get<double>(), y = b.get<double>();
      EXPECT_LE(std::abs(x - y), 1e-5 * std::max(std::abs(x), std::abs(y))) << where;
    } else if (a.is_object() && b.is_object()) {
      for (auto it = a.begin(); it != a.end(); ++it) {
        EXPECT_TRUE(b.contains(it.key())) << where << "." << it.key() << " is not on the page";
        if (b.contains(it.key())) self(self, it.value(), b[it.key()], where + "." + it.key());
      }
      for (auto it = b.begin(); it != b.end(); ++it) EXPECT_TRUE(a.contains(it.key())) << where << "." << it.key() << " is no parameter";
    } else if (a.is_array() && b.is_array() && a.size() == b.size()) {
      for (std::size_t k = 0; k < a.size(); ++k) self(self, a[k], b[k], where);
    } else {
      EXPECT_EQ(a, b) << where;
    }
  };
  same(same, defaults, shown, "");
  for (const auto& path : paths) {
    const std::string top = path.substr(0, path.find('.'));
    const std::size_t section = doc.find("## `" + top + "`");
    ASSERT_NE(section, std::string::npos) << "no section for " << top;
    if (top == path) continue;
    const std::size_t end = doc.find("\n## ", section + 1);
    const std::string rest = path.substr(top.size() + 1);
    EXPECT_NE(doc.substr(section, end - section).find("| `" + rest + "`"), std::string::npos) << path << " has no row";
  }
}

}  // namespace
