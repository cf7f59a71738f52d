// PCD sequence I/O: round trips of every point type and encoding, natural
// order, sequence.json, output-folder safety, and a clear error for every
// kind of bad file.
#include "finst/io/output_folder.hpp"
#include "finst/io/pcd_sequence.hpp"
#include "finst/io/sequence_info.hpp"
#include "../src/io/pcd_parser.hpp"
#include "scratch_folder.hpp"

#include <gtest/gtest.h>

#include <pcl/io/pcd_io.h>

#include <cstring>
#include <fstream>
#include <random>

namespace {
namespace fs = std::filesystem;

// A fresh folder under the test's temporary directory.
fs::path scratch(const std::string& name) { return finst::testing::scratch_folder("io/" + name); }

template <typename PointT>
pcl::PointCloud<PointT> organized_cloud(std::uint32_t w, std::uint32_t h, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1, 1);
  pcl::PointCloud<PointT> c;
  c.resize(w * h);
  c.width = w;
  c.height = h;
  c.is_dense = false;
  for (std::size_t i = 0; i < c.size(); ++i) {
    c[i].x = u(rng);
    c[i].y = u(rng);
    c[i].z = 1 + u(rng);
    if (i % 7 == 3) c[i].x = c[i].y = c[i].z = std::numeric_limits<float>::quiet_NaN();
    if constexpr (pcl::traits::has_color_v<PointT>) c[i].rgba = 0xff000000u | (static_cast<std::uint32_t>(i) * 2654435761u >> 8);
    if constexpr (pcl::traits::has_label_v<PointT>) c[i].label = static_cast<std::uint32_t>(i % 5);
  }
  return c;
}

bool same_float(float a, float b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

template <typename PointT>
void round_trip(int encoding) {
  const fs::path dir = scratch("round_trip");
  const auto cloud = organized_cloud<PointT>(8, 6, 3);
  const fs::path file = dir / "f.pcd";
  pcl::PCDWriter w;
  const int rc = encoding == 0   ? w.writeASCII(file.string(), cloud, 9)
                 : encoding == 1 ? w.writeBinary(file.string(), cloud)
                                 : w.writeBinaryCompressed(file.string(), cloud);
  ASSERT_EQ(rc, 0);
  const auto frame = finst::io::read_frame<PointT>(file);
  ASSERT_EQ(frame.cloud->width, 8u);
  ASSERT_EQ(frame.cloud->height, 6u);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    EXPECT_TRUE(same_float((*frame.cloud)[i].x, cloud[i].x)) << i;
    EXPECT_TRUE(same_float((*frame.cloud)[i].z, cloud[i].z)) << i;
    if constexpr (pcl::traits::has_color_v<PointT>) {
      EXPECT_EQ((*frame.cloud)[i].r, cloud[i].r) << i;
      EXPECT_EQ((*frame.cloud)[i].b, cloud[i].b) << i;
    }
  }
  EXPECT_EQ(frame.has_truth, pcl::traits::has_label_v<PointT>);
  if constexpr (pcl::traits::has_label_v<PointT>) {
    for (std::size_t i = 0; i < cloud.size(); ++i) EXPECT_EQ(frame.truth[i], cloud[i].label);
  }
}

TEST(PcdIo, RoundTripOfEveryPointTypeAndEncoding) {
  for (int enc = 0; enc < 3; ++enc) {
    SCOPED_TRACE(enc);
    round_trip<pcl::PointXYZ>(enc);
    round_trip<pcl::PointXYZRGB>(enc);
    round_trip<pcl::PointXYZRGBA>(enc);
    round_trip<pcl::PointXYZRGBL>(enc);
  }
}

TEST(PcdIo, ReadsAnyStoredTypeIntoAnyRequestedType) {
  const fs::path dir = scratch("cross");
  const auto labelled = organized_cloud<pcl::PointXYZRGBL>(4, 3, 1);
  pcl::io::savePCDFileBinary((dir / "l.pcd").string(), labelled);
  const auto as_xyz = finst::io::read_frame<pcl::PointXYZ>(dir / "l.pcd");
  EXPECT_TRUE(as_xyz.has_truth);  // truth comes with any requested type
  EXPECT_EQ(as_xyz.truth[4], labelled[4].label);
  const auto plain = organized_cloud<pcl::PointXYZ>(4, 3, 1);
  pcl::io::savePCDFileBinary((dir / "p.pcd").string(), plain);
  const auto as_rgbl = finst::io::read_frame<pcl::PointXYZRGBL>(dir / "p.pcd");
  EXPECT_FALSE(as_rgbl.has_truth);
  EXPECT_EQ((*as_rgbl.cloud)[5].label, 0u);
  EXPECT_EQ((*as_rgbl.cloud)[5].x, plain[5].x);
}

// One reader over files of other sizes, encodings and fields in turn: every
// frame as PCL reads it, nothing left over from the frame before, and a cloud
// someone else holds never overwritten.
TEST(PcdIo, OneReaderReadsEveryFrameAsPclDoes) {
  const fs::path dir = scratch("reader");
  pcl::PCDWriter w;
  std::vector<fs::path> files;
  for (int k = 0; k < 6; ++k) {
    const fs::path file = dir / ("f" + std::to_string(k) + ".pcd");
    const std::uint32_t width = 3 + 2 * static_cast<std::uint32_t>(k % 3), height = 2 + static_cast<std::uint32_t>(k % 2);
    if (k % 2 == 0) {  // labelled, colour as rgba
      const auto c = organized_cloud<pcl::PointXYZRGBL>(width, height, 10 + k);
      ASSERT_EQ(k % 3 == 0 ? w.writeBinaryCompressed(file.string(), c) : w.writeBinary(file.string(), c), 0);
    } else {  // no label, no colour
      const auto c = organized_cloud<pcl::PointXYZ>(width, height, 10 + k);
      ASSERT_EQ(k % 3 == 1 ? w.writeBinaryCompressed(file.string(), c) : w.writeASCII(file.string(), c, 9), 0);
    }
    files.push_back(file);
  }
  finst::io::PcdReader reader;
  finst::io::Frame<pcl::PointXYZRGBL> frame;
  std::vector<std::uint32_t> labels;
  for (int pass = 0; pass < 2; ++pass)
    for (const auto& file : files) {
      SCOPED_TRACE(file.string());
      // The second pass holds on to the frame before: it must stay as it was.
      std::shared_ptr<const pcl::PointCloud<pcl::PointXYZRGBL>> held;
      if (pass == 1) held = frame.cloud;
      const auto before = held ? *held : pcl::PointCloud<pcl::PointXYZRGBL>();
      reader.read(file, frame);
      pcl::PointCloud<pcl::PointXYZRGBL> oracle;
      ASSERT_EQ(pcl::io::loadPCDFile(file.string(), oracle), 0);
      ASSERT_EQ(frame.cloud->width, oracle.width);
      ASSERT_EQ(frame.cloud->height, oracle.height);
      const bool labelled = finst::io::read_pcd_info(file).has_field("label");
      EXPECT_EQ(frame.has_truth, labelled);
      EXPECT_EQ(frame.truth.size(), labelled ? oracle.size() : 0u);
      for (std::size_t i = 0; i < oracle.size(); ++i) {
        const auto& p = (*frame.cloud)[i];
        ASSERT_TRUE(same_float(p.x, oracle[i].x) && same_float(p.y, oracle[i].y) && same_float(p.z, oracle[i].z)) << i;
        ASSERT_EQ(p.rgba, oracle[i].rgba) << i;
        ASSERT_EQ(p.label, oracle[i].label) << i;
        if (labelled) {
          ASSERT_EQ(frame.truth[i], oracle[i].label) << i;
        }
      }
      EXPECT_EQ(frame.cloud->is_dense, false);  // every seventh point is NaN
      if (held) {
        EXPECT_NE(held.get(), frame.cloud.get());
        ASSERT_EQ(held->size(), before.size());
        for (std::size_t i = 0; i < before.size(); ++i) ASSERT_TRUE(same_float((*held)[i].x, before[i].x)) << i;
      }
      EXPECT_EQ(reader.read_labels(file, labels), labelled);
      if (labelled) {
        EXPECT_EQ(labels, frame.truth);
      }
    }
}

TEST(PcdIo, WriteLabelledKeepsLayoutAndOrder) {
  const fs::path dir = scratch("labelled");
  const auto cloud = organized_cloud<pcl::PointXYZRGB>(5, 4, 2);
  std::vector<std::uint32_t> labels(cloud.size());
  for (std::size_t i = 0; i < labels.size(); ++i) labels[i] = static_cast<std::uint32_t>(100 + i);
  for (const bool compressed : {false, true}) {
    const auto out = finst::io::make_labelled(cloud, labels);
    finst::io::write_labelled(dir / "o.pcd", out, compressed);
    const auto back = finst::io::read_frame<pcl::PointXYZRGBL>(dir / "o.pcd");
    EXPECT_EQ(back.cloud->width, 5u);
    EXPECT_EQ(back.cloud->height, 4u);
    EXPECT_EQ(back.truth, labels);
    EXPECT_EQ((*back.cloud)[7].rgba, cloud[7].rgba);
  }
  EXPECT_THROW(finst::io::make_labelled(cloud, std::vector<std::uint32_t>(3)), finst::io::Error);
  // An empty frame is still written and read back as empty.
  finst::io::write_labelled(dir / "empty.pcd", pcl::PointCloud<pcl::PointXYZRGBL>());
  EXPECT_EQ(finst::io::read_frame<pcl::PointXYZ>(dir / "empty.pcd").cloud->size(), 0u);
  EXPECT_THROW(finst::io::write_labelled(dir / "missing" / "o.pcd", finst::io::make_labelled(cloud, labels)),
               finst::io::Error);
}

TEST(PcdSequence, NaturalOrder) {
  EXPECT_TRUE(finst::io::natural_less("frame2.pcd", "frame10.pcd"));
  EXPECT_FALSE(finst::io::natural_less("frame10.pcd", "frame2.pcd"));
  EXPECT_TRUE(finst::io::natural_less("a.pcd", "b.pcd"));
  EXPECT_TRUE(finst::io::natural_less("f_007.pcd", "f_8.pcd"));
  EXPECT_TRUE(finst::io::natural_less("x1", "x1a"));
  EXPECT_FALSE(finst::io::natural_less("x1", "x1"));
  const fs::path dir = scratch("order");
  const auto c = organized_cloud<pcl::PointXYZ>(2, 2, 0);
  for (const char* name : {"learn10.pcd", "learn2.pcd", "learn1.pcd", "notes.txt"})
    pcl::io::savePCDFileBinary((dir / name).string(), c);
  const finst::io::PcdSequence seq(dir);
  ASSERT_EQ(seq.size(), 3u);
  EXPECT_EQ(seq.path(0).filename(), "learn1.pcd");
  EXPECT_EQ(seq.path(1).filename(), "learn2.pcd");
  EXPECT_EQ(seq.path(2).filename(), "learn10.pcd");
}

// Expects an Error whose message names `needle` (the file) and `what`.
void expect_error(const std::function<void()>& f, const std::string& needle, const std::string& what) {
  try {
    f();
    ADD_FAILURE() << "no error for " << needle;
  } catch (const finst::io::Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(needle), std::string::npos) << m;
    EXPECT_NE(m.find(what), std::string::npos) << m;
  }
}

TEST(PcdIo, BadFilesGiveErrorsNamingTheFile) {
  const fs::path dir = scratch("bad");
  expect_error([&] { finst::io::PcdSequence s(dir / "nowhere"); }, "nowhere", "no such folder");
  expect_error([&] { finst::io::PcdSequence s(dir); }, dir.string(), "no .pcd files");
  expect_error([&] { finst::io::read_frame<pcl::PointXYZ>(dir / "absent.pcd"); }, "absent.pcd", "no such file");
  std::ofstream(dir / "zero.pcd").close();
  expect_error([&] { finst::io::read_frame<pcl::PointXYZ>(dir / "zero.pcd"); }, "zero.pcd", "empty file");
  {
    std::ofstream garbage(dir / "garbage.pcd", std::ios::binary);
    std::mt19937 rng(9);
    for (int i = 0; i < 4096; ++i) garbage.put(static_cast<char>(rng()));
  }
  expect_error([&] { finst::io::read_frame<pcl::PointXYZ>(dir / "garbage.pcd"); }, "garbage.pcd", "");
  // Truncated binary and binary_compressed files.
  const auto cloud = organized_cloud<pcl::PointXYZRGBL>(40, 30, 4);
  for (const bool compressed : {false, true}) {
    const fs::path full = dir / "full.pcd";
    compressed ? pcl::io::savePCDFileBinaryCompressed(full.string(), cloud)
               : pcl::io::savePCDFileBinary(full.string(), cloud);
    const auto size = fs::file_size(full);
    fs::copy_file(full, dir / "cut.pcd", fs::copy_options::overwrite_existing);
    fs::resize_file(dir / "cut.pcd", size - 100);
    expect_error([&] { finst::io::read_frame<pcl::PointXYZ>(dir / "cut.pcd"); }, "cut.pcd", "");
  }
  // A truncated ASCII file.
  pcl::PCDWriter w;
  w.writeASCII((dir / "ascii.pcd").string(), cloud);
  fs::resize_file(dir / "ascii.pcd", fs::file_size(dir / "ascii.pcd") / 2);
  expect_error([&] { finst::io::read_frame<pcl::PointXYZ>(dir / "ascii.pcd"); }, "ascii.pcd", "");
  // No z field.
  {
    std::ofstream f(dir / "noz.pcd");
    f << "VERSION .7\nFIELDS x y\nSIZE 4 4\nTYPE F F\nCOUNT 1 1\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
         "POINTS 2\nDATA ascii\n1 2\n3 4\n";
  }
  expect_error([&] { finst::io::read_frame<pcl::PointXYZ>(dir / "noz.pcd"); }, "noz.pcd", "'z'");
  expect_error([&] { finst::io::read_pcd_info(dir / "noz.pcd"); }, "noz.pcd", "'z'");
}

TEST(PcdIo, LabelsAloneRoundTripAndJoinTheirFrameAgain) {
  const fs::path dir = scratch("labels_alone");
  const auto cloud = organized_cloud<pcl::PointXYZRGBA>(6, 5, 7);
  pcl::io::savePCDFileBinaryCompressed((dir / "frame.pcd").string(), cloud);
  std::vector<std::uint32_t> labels(cloud.size());
  for (std::size_t i = 0; i < labels.size(); ++i) labels[i] = static_cast<std::uint32_t>(i * 2654435761u % 9);
  finst::io::PcdReader reader;
  for (const bool compressed : {false, true}) {
    SCOPED_TRACE(compressed);
    finst::io::write_labels(dir / "labels.pcd", 6, 5, labels, compressed);
    const auto header = finst::io::read_pcd_header(dir / "labels.pcd");
    EXPECT_EQ(header.fields, std::vector<std::string>{"label"});
    EXPECT_EQ(header.width, 6u);
    EXPECT_EQ(header.height, 5u);
    std::vector<std::uint32_t> back;
    ASSERT_TRUE(reader.read_labels(dir / "labels.pcd", back));
    EXPECT_EQ(back, labels);
    // PCL reads it as the same one-field cloud.
    pcl::PCLPointCloud2 theirs;
    ASSERT_EQ(pcl::io::loadPCDFile((dir / "labels.pcd").string(), theirs), 0);
    ASSERT_EQ(theirs.data.size(), 4 * labels.size());
    EXPECT_EQ(std::memcmp(theirs.data.data(), labels.data(), theirs.data.size()), 0);
    // Joined with its frame: the frame's points and colours, these labels.
    const auto joined = finst::io::read_result(dir / "labels.pcd", dir / "frame.pcd");
    ASSERT_EQ(joined.cloud->width, 6u);
    ASSERT_EQ(joined.cloud->height, 5u);
    EXPECT_EQ(joined.truth, labels);
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      ASSERT_TRUE(same_float((*joined.cloud)[i].x, cloud[i].x) && same_float((*joined.cloud)[i].z, cloud[i].z)) << i;
      ASSERT_EQ((*joined.cloud)[i].rgba, cloud[i].rgba) << i;
      ASSERT_EQ((*joined.cloud)[i].label, labels[i]) << i;
    }
  }
  // A whole labelled cloud reads the same through read_result, its frame not needed.
  finst::io::write_labelled(dir / "whole.pcd", finst::io::make_labelled(cloud, labels), true);
  EXPECT_EQ(finst::io::read_result(dir / "whole.pcd").truth, labels);
  // Errors name the file and say what is missing.
  expect_error([&] { finst::io::read_result(dir / "labels.pcd"); }, "labels.pcd", "labels only");
  expect_error([&] { finst::io::read_result(dir / "labels.pcd", dir / "absent.pcd"); }, "absent.pcd", "no such file");
  pcl::io::savePCDFileBinary((dir / "other.pcd").string(), organized_cloud<pcl::PointXYZ>(5, 6, 1));
  expect_error([&] { finst::io::read_result(dir / "labels.pcd", dir / "other.pcd"); }, "labels.pcd", "6 x 5");
  expect_error([&] { finst::io::read_result(dir / "frame.pcd"); }, "frame.pcd", "no 'label'");
  expect_error([&] { finst::io::read_pcd_info(dir / "labels.pcd"); }, "labels.pcd", "'x'");
  expect_error([&] { finst::io::write_labels(dir / "wrong.pcd", 6, 4, labels); }, "wrong.pcd", "30 labels");
  expect_error([&] { finst::io::write_labels(dir / "missing" / "l.pcd", 6, 5, labels); }, "l.pcd", "could not write");
  // An empty frame's labels.
  finst::io::write_labels(dir / "empty.pcd", 0, 1, {});
  std::vector<std::uint32_t> none(3);
  ASSERT_TRUE(reader.read_labels(dir / "empty.pcd", none));
  EXPECT_TRUE(none.empty());
}

TEST(SequenceInfo, RoundTripAndValidation) {
  const fs::path dir = scratch("info");
  EXPECT_FALSE(finst::io::read_sequence_info(dir).frame_rate.has_value());
  finst::io::SequenceInfo info;
  info.frame_rate = 30;
  info.intrinsics = finst::io::Intrinsics{};
  info.intrinsics->fx = 520;
  info.workspace = finst::io::WorkspaceInfo{};
  info.workspace->centre = std::array<double, 3>{0, 0.1, 1.0};
  info.workspace->radius = 0.4;
  finst::io::write_sequence_info(dir, info);
  const auto back = finst::io::read_sequence_info(dir);
  EXPECT_EQ(*back.frame_rate, 30);
  EXPECT_EQ(back.intrinsics->fx, 520);
  EXPECT_EQ(back.intrinsics->width, 640);
  EXPECT_EQ((*back.workspace->centre)[2], 1.0);
  EXPECT_EQ(back.workspace->radius, 0.4);
  for (const std::string bad : {"{", "[1, 2]", R"({"frame_rate": -3})", R"({"frame_rate": "fast"})",
                                R"({"intrinsics": {"fx": 0}})", R"({"workspace": {"centre": [1, 2]}})",
                                R"({"workspace": {"box_min": [0, 0, 0], "box_max": [1, -1, 1]}})"}) {
    std::ofstream(dir / "sequence.json") << bad;
    expect_error([&] { finst::io::read_sequence_info(dir); }, "sequence.json", "");
  }
}

TEST(OutputFolder, NeverInsideTheInputAndNeverOverAForeignFolder) {
  const fs::path root = scratch("out");
  const fs::path in = root / "in";
  fs::create_directories(in);
  std::ofstream(in / "frame.pcd") << "x";
  expect_error([&] { finst::io::prepare_output_folder(in, {in}); }, "in", "input folder");
  expect_error([&] { finst::io::prepare_output_folder(in / "sub", {in}); }, "sub", "inside the input folder");
  expect_error([&] { finst::io::prepare_output_folder(in / ".." / "in", {in}); }, "in", "input folder");
  const fs::path foreign = root / "foreign";
  fs::create_directories(foreign);
  std::ofstream(foreign / "thesis.tex") << "precious";
  expect_error([&] { finst::io::prepare_output_folder(foreign, {in}); }, "foreign", "not empty");
  EXPECT_TRUE(fs::exists(foreign / "thesis.tex"));
  std::ofstream(root / "file") << "x";
  expect_error([&] { finst::io::prepare_output_folder(root / "file", {in}); }, "file", "not a folder");
  // A new folder, then the same folder again (made by finst): fine.
  const fs::path out = root / "result" / "run1";
  finst::io::prepare_output_folder(out, {in});
  EXPECT_TRUE(fs::exists(out / finst::io::output_marker));
  std::ofstream(out / "frame.pcd") << "old";
  EXPECT_NO_THROW(finst::io::prepare_output_folder(out, {in}));
  // A sibling whose name starts like the input is not inside it.
  EXPECT_NO_THROW(finst::io::prepare_output_folder(root / "in_result", {in}));
  EXPECT_EQ(std::ifstream(in / "frame.pcd").get(), 'x');
}

TEST(OutputFolder, AnOutputFileNeverInAnInputFolder) {
  const fs::path root = scratch("outfile");
  const fs::path truth = root / "truth", result = root / "result";
  fs::create_directories(truth);
  fs::create_directories(result);
  std::ofstream(result / "frame.pcd") << "x";
  expect_error([&] { finst::io::check_output_file(truth / "m.json", {truth, result}); }, "m.json", "lies in the input folder");
  expect_error([&] { finst::io::check_output_file(result / "frame.pcd", {truth, result}); }, "frame.pcd", "input folder");
  expect_error([&] { finst::io::check_output_file(result / ".." / "result" / "s.csv", {truth, result}); }, "s.csv",
               "input folder");
  expect_error([&] { finst::io::check_output_file(truth, {result}); }, "truth", "is a folder");
  EXPECT_NO_THROW(finst::io::check_output_file(root / "m.json", {truth, result}));
  EXPECT_NO_THROW(finst::io::check_output_file(root / "truth_scores.csv", {truth, result}));  // a sibling, not inside
  EXPECT_EQ(std::ifstream(result / "frame.pcd").get(), 'x');
}

}  // namespace

namespace {

// Real Kinect frames (SPEC §9), when the shared data folder is present.
fs::path shared_data() {
  if (const char* env = std::getenv("FINST_DATA_DIR")) return env;
  return FINST_SHARED_DATA;
}

TEST(PcdIo, RealFramesReadExactlyAsPclReadsThem) {
  std::vector<fs::path> files;
  for (const char* sub : {"mosd/learn", "pcl_grabber"}) {
    const fs::path dir = shared_data() / sub;
    if (!fs::is_directory(dir)) continue;
    const finst::io::PcdSequence seq(dir);
    files.push_back(seq.path(0));
    files.push_back(seq.path(seq.size() - 1));
  }
  if (files.empty()) GTEST_SKIP() << "no shared data under " << shared_data() << " (set FINST_DATA_DIR)";
  for (const auto& file : files) {
    SCOPED_TRACE(file.string());
    pcl::PointCloud<pcl::PointXYZRGBA> oracle;
    ASSERT_EQ(pcl::io::loadPCDFile(file.string(), oracle), 0);
    const auto frame = finst::io::read_frame<pcl::PointXYZRGBA>(file);
    ASSERT_EQ(frame.cloud->width, oracle.width);
    ASSERT_EQ(frame.cloud->height, oracle.height);
    std::size_t differing = 0;
    for (std::size_t i = 0; i < oracle.size(); ++i)
      if (!same_float((*frame.cloud)[i].x, oracle[i].x) || !same_float((*frame.cloud)[i].z, oracle[i].z) ||
          (*frame.cloud)[i].rgba != oracle[i].rgba)
        ++differing;
    EXPECT_EQ(differing, 0u);
    if (finst::io::read_pcd_info(file).has_field("label")) {
      pcl::PointCloud<pcl::PointXYZRGBL> labelled;
      ASSERT_EQ(pcl::io::loadPCDFile(file.string(), labelled), 0);
      ASSERT_TRUE(frame.has_truth);
      for (std::size_t i = 0; i < labelled.size(); i += 97) ASSERT_EQ(frame.truth[i], labelled[i].label) << i;
    }
  }
}

// LZF by its definition, one byte at a time: the oracle of the reader's decoder.
bool lzf_by_definition(const std::vector<std::uint8_t>& in, std::vector<std::uint8_t>& out) {
  std::size_t i = 0;
  out.clear();
  while (i < in.size()) {
    const std::size_t ctrl = in[i++];
    if (ctrl < 32) {
      for (std::size_t k = 0; k <= ctrl; ++k) {
        if (i >= in.size()) return false;
        out.push_back(in[i++]);
      }
      continue;
    }
    std::size_t len = ctrl >> 5;
    if (len == 7) {
      if (i >= in.size()) return false;
      len += in[i++];
    }
    if (i >= in.size()) return false;
    const std::size_t back = ((ctrl & 0x1f) << 8) + in[i++] + 1;
    if (back > out.size()) return false;
    for (std::size_t k = 0; k < len + 2; ++k) out.push_back(out[out.size() - back]);
  }
  return true;
}

// A valid LZF stream of random commands: literals of 1..32 bytes, back
// references of every length (3..264) at periods from 1 to 8192, the near ones
// (below 16 bytes, each handled apart by the decoder) often.
std::vector<std::uint8_t> random_lzf(std::mt19937& rng, std::size_t commands) {
  std::vector<std::uint8_t> in;
  std::size_t produced = 0;
  for (std::size_t c = 0; c < commands; ++c) {
    if (produced == 0 || rng() % 3 == 0) {
      const std::size_t len = 1 + rng() % 32;
      in.push_back(static_cast<std::uint8_t>(len - 1));
      for (std::size_t k = 0; k < len; ++k) in.push_back(static_cast<std::uint8_t>(rng()));
      produced += len;
      continue;
    }
    const std::size_t far = std::min<std::size_t>(produced, 8192);
    const std::size_t back = rng() % 2 ? 1 + rng() % std::min<std::size_t>(far, 20) : 1 + rng() % far;
    const std::size_t len = rng() % 4 ? 3 + rng() % 14 : 3 + rng() % 262;
    const std::size_t l = std::min<std::size_t>(len - 2, 7);
    in.push_back(static_cast<std::uint8_t>(l << 5 | (back - 1) >> 8));
    if (l == 7) in.push_back(static_cast<std::uint8_t>(len - 9));
    in.push_back(static_cast<std::uint8_t>((back - 1) & 0xff));
    produced += len;
  }
  return in;
}

TEST(PcdIo, LzfDecodesEveryCommandAsItsDefinitionSays) {
  std::mt19937 rng(5);
  std::vector<std::uint8_t> expected;
  for (int trial = 0; trial < 400; ++trial) {
    const auto in = random_lzf(rng, trial < 100 ? static_cast<std::size_t>(trial) : 1 + rng() % 3000);
    ASSERT_TRUE(lzf_by_definition(in, expected));
    std::vector<std::uint8_t> out(expected.size(), 0xee);
    ASSERT_TRUE(finst::io::detail::lzf_decompress(in.data(), in.size(), out.data(), out.size())) << trial;
    ASSERT_EQ(out, expected) << trial;
    // The wrong output size, and a damaged stream: refused or, where the
    // damage still decodes, decoded exactly as the definition does.
    std::vector<std::uint8_t> other(expected.size() + 1);
    EXPECT_FALSE(finst::io::detail::lzf_decompress(in.data(), in.size(), other.data(), other.size()));
    if (in.empty()) continue;
    auto damaged = in;
    damaged[rng() % damaged.size()] = static_cast<std::uint8_t>(rng());
    std::vector<std::uint8_t> truth;
    const bool valid = lzf_by_definition(damaged, truth) && truth.size() == expected.size();
    std::vector<std::uint8_t> got(expected.size());
    ASSERT_EQ(finst::io::detail::lzf_decompress(damaged.data(), damaged.size(), got.data(), got.size()), valid) << trial;
    if (valid) {
      ASSERT_EQ(got, truth) << trial;
    }
  }
}

// Every truncation and many byte flips of valid files, in each encoding:
// either a frame or an Error, never a crash (run under ASan in CI).
TEST(PcdIo, CorruptedFilesNeverCrash) {
  const fs::path dir = scratch("corrupt");
  const auto cloud = organized_cloud<pcl::PointXYZRGBL>(6, 5, 8);
  pcl::PCDWriter w;
  w.writeASCII((dir / "a.pcd").string(), cloud);
  w.writeBinary((dir / "b.pcd").string(), cloud);
  w.writeBinaryCompressed((dir / "c.pcd").string(), cloud);
  std::mt19937 rng(21);
  std::size_t errors = 0, frames = 0;
  for (const char* name : {"a.pcd", "b.pcd", "c.pcd"}) {
    std::ifstream in(dir / name, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto attempt = [&](const std::string& content) {
      std::ofstream(dir / "x.pcd", std::ios::binary) << content;
      try {
        finst::io::read_frame<pcl::PointXYZRGBL>(dir / "x.pcd");
        ++frames;
      } catch (const finst::io::Error&) {
        ++errors;
      }
    };
    for (std::size_t cut = 1; cut < bytes.size(); cut += 3) attempt(bytes.substr(0, cut));
    for (int k = 0; k < 400; ++k) {
      std::string flipped = bytes;
      for (int f = 0; f < 3; ++f) flipped[rng() % flipped.size()] = static_cast<char>(rng());
      attempt(flipped);
    }
  }
  EXPECT_GT(errors, 100u);  // the damage was noticed
  EXPECT_GT(frames, 10u);   // and harmless flips (inside values) still read
}

}  // namespace
