// Individuation by location: finst's front end against the stock PCL chain
// (crop → pcl::VoxelGrid → pcl::SACSegmentation → pcl::EuclideanClusterExtraction
// with a k-d tree), per stage and in total, on the same 640×480 frames in one
// run: synthetic frames of the stacking scenario and, when the shared data is
// there, the 45 real mOSD Kinect frames.
//   build/release/benchmarks/finst_bench_front_end
// Counters: clusters = mean clusters per frame; identical = 1 when finst's
// clusters equal PCL's as sets on every frame of the set.
#include "lccp_baseline.hpp"

#include "finst/io/pcd_sequence.hpp"
#include "finst/pcl/front_end.hpp"
#include "finst/sim/scenario.hpp"

#include <benchmark/benchmark.h>

#include <pcl/filters/voxel_grid.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <sys/resource.h>

#include <filesystem>
#include <set>

namespace {
namespace fs = std::filesystem;
using Cloud = pcl::PointCloud<pcl::PointXYZRGBA>;

struct Dataset {
  std::vector<Cloud::Ptr> frames;
  std::vector<Eigen::Vector3f> centres;  // each frame's workspace centre, found once
};

Dataset load(const std::string& name) {
  Dataset d;
  if (name == "synthetic") {
    finst::sim::ScenarioConfig c;
    c.seed = 3;
    const finst::sim::Scenario s(c);
    for (int k = 100; k < 300; k += 20) {
      const auto f = s.render_frame(k);
      Cloud::Ptr cloud(new Cloud);
      pcl::copyPointCloud(f, *cloud);
      d.frames.push_back(cloud);
    }
  } else {
    fs::path dir = fs::path(FINST_SHARED_DATA) / "mosd" / "learn";
    if (const char* env = std::getenv("FINST_DATA_DIR")) dir = fs::path(env) / "mosd" / "learn";
    if (!fs::is_directory(dir)) return d;
    const finst::io::PcdSequence seq(dir);
    for (std::size_t i = 0; i < seq.size(); ++i) d.frames.push_back(seq.read<pcl::PointXYZRGBA>(i).cloud);
  }
  for (const auto& f : d.frames) {
    finst::LocationFrontEnd fe;
    fe.process(*f);
    d.centres.push_back(fe.workspace_centre().value_or(Eigen::Vector3f(0, 0, 1)));
  }
  return d;
}

const Dataset& dataset(int which) {
  static const Dataset synthetic = load("synthetic");
  static const Dataset mosd = load("mosd");
  return which == 0 ? synthetic : mosd;
}

const char* dataset_name(int which) { return which == 0 ? "synthetic stacking" : "mOSD learn"; }

// The same work as the PCL chain: the table-band recovery (which PCL's chain
// does not do) is measured apart, by BM_Finst_FrontEnd_WithBand.
finst::FrontEndParams params_for(const Eigen::Vector3f& centre, bool band = false) {
  finst::FrontEndParams p;
  p.workspace.centre = centre;
  p.band.enabled = band;
  return p;
}

// ---- the stock PCL chain, stage by stage (of PointXYZ, or of the input's
// points for the LCCP chain)
template <typename PointT = pcl::PointXYZ>
typename pcl::PointCloud<PointT>::Ptr pcl_crop(const Cloud& in, const Eigen::Vector3f& c, float r) {
  typename pcl::PointCloud<PointT>::Ptr out(new pcl::PointCloud<PointT>);
  out->reserve(in.size());
  for (const auto& p : in) {
    const Eigen::Vector3f q = p.getVector3fMap();
    if ((q - c).squaredNorm() > r * r) continue;
    if constexpr (std::is_same_v<PointT, pcl::PointXYZ>)
      out->push_back(pcl::PointXYZ(p.x, p.y, p.z));
    else
      out->push_back(p);
  }
  return out;
}

template <typename PointT>
typename pcl::PointCloud<PointT>::Ptr pcl_voxels(const std::shared_ptr<pcl::PointCloud<PointT>>& in) {
  pcl::VoxelGrid<PointT> vg;
  vg.setInputCloud(in);
  vg.setLeafSize(0.01f, 0.01f, 0.01f);
  typename pcl::PointCloud<PointT>::Ptr out(new pcl::PointCloud<PointT>);
  vg.filter(*out);
  return out;
}

template <typename PointT>
typename pcl::PointCloud<PointT>::Ptr pcl_remove_table(const std::shared_ptr<pcl::PointCloud<PointT>>& in) {
  pcl::SACSegmentation<PointT> seg;
  seg.setOptimizeCoefficients(true);
  seg.setModelType(pcl::SACMODEL_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setDistanceThreshold(0.01);
  seg.setMaxIterations(200);
  seg.setInputCloud(in);
  pcl::ModelCoefficients m;
  pcl::PointIndices inliers;
  seg.segment(inliers, m);
  typename pcl::PointCloud<PointT>::Ptr out(new pcl::PointCloud<PointT>);
  if (m.values.size() != 4) return in;
  Eigen::Vector4f plane(m.values[0], m.values[1], m.values[2], m.values[3]);
  plane /= plane.head<3>().norm();
  if (plane[3] < 0) plane = -plane;  // the camera's side is positive
  for (const auto& p : *in)
    if (plane.head<3>().dot(p.getVector3fMap()) + plane[3] > 0.01f) out->push_back(p);
  return out;
}

std::vector<pcl::PointIndices> pcl_clusters(const pcl::PointCloud<pcl::PointXYZ>::Ptr& in) {
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(in);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(0.02);
  ec.setMinClusterSize(30);
  ec.setSearchMethod(tree);
  ec.setInputCloud(in);
  std::vector<pcl::PointIndices> out;
  ec.extract(out);
  return out;
}

// Page faults of this process so far (minor and major).
double page_faults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_minflt + u.ru_majflt);
}

bool skip_if_empty(benchmark::State& state, const Dataset& d) {
  if (!d.frames.empty()) return false;
  state.SkipWithError("no frames (the mOSD data is not in ../shared/data; set FINST_DATA_DIR)");
  return true;
}

// Whole chain, cold: every frame on its own, as a fresh stream whose
// workspace centre is known (so the plane is found by RANSAC every time).
void BM_Pcl_Chain(benchmark::State& state) {
  const Dataset& d = dataset(static_cast<int>(state.range(0)));
  if (skip_if_empty(state, d)) return;
  std::size_t k = 0, clusters = 0;
  for (auto _ : state) {
    const auto c = pcl_clusters(pcl_remove_table(pcl_voxels(pcl_crop(*d.frames[k], d.centres[k], 0.5f))));
    clusters += c.size();
    k = (k + 1) % d.frames.size();
  }
  state.counters["clusters"] = static_cast<double>(clusters) / static_cast<double>(state.iterations());
  state.SetLabel(dataset_name(static_cast<int>(state.range(0))));
}

void BM_Finst_FrontEnd(benchmark::State& state) {
  const Dataset& d = dataset(static_cast<int>(state.range(0)));
  if (skip_if_empty(state, d)) return;
  std::size_t k = 0, clusters = 0;
  for (auto _ : state) {
    finst::LocationFrontEnd fe(params_for(d.centres[k]));
    clusters += fe.process(*d.frames[k]).segments.size();
    k = (k + 1) % d.frames.size();
  }
  // Same clusters as PCL on every frame?
  bool identical = true;
  for (std::size_t i = 0; i < d.frames.size(); ++i) {
    finst::LocationFrontEnd fe(params_for(d.centres[i]));
    const auto f = fe.process(*d.frames[i]);
    std::vector<Eigen::Vector3f> objects;
    for (const int v : f.object_voxels) objects.push_back(f.voxels.centroids[static_cast<std::size_t>(v)]);
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
    for (const auto& p : objects) cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
    std::set<std::vector<int>> theirs, ours;
    for (auto& c : pcl_clusters(cloud)) {
      std::sort(c.indices.begin(), c.indices.end());
      theirs.insert(c.indices);
    }
    for (const auto& s : f.segments) {
      std::vector<int> local;
      for (const int v : s.voxels)
        local.push_back(static_cast<int>(std::lower_bound(f.object_voxels.begin(), f.object_voxels.end(), v) - f.object_voxels.begin()));
      std::sort(local.begin(), local.end());
      ours.insert(local);
    }
    identical = identical && ours == theirs;
  }
  state.counters["clusters"] = static_cast<double>(clusters) / static_cast<double>(state.iterations());
  state.counters["identical"] = identical ? 1 : 0;
  state.SetLabel(dataset_name(static_cast<int>(state.range(0))));
}

void BM_Finst_FrontEnd_WithBand(benchmark::State& state) {
  const Dataset& d = dataset(static_cast<int>(state.range(0)));
  if (skip_if_empty(state, d)) return;
  std::size_t k = 0;
  for (auto _ : state) {
    finst::LocationFrontEnd fe(params_for(d.centres[k], true));
    benchmark::DoNotOptimize(fe.process(*d.frames[k]).segments.size());
    k = (k + 1) % d.frames.size();
  }
  state.SetLabel(dataset_name(static_cast<int>(state.range(0))));
}

// 30 consecutive synthetic frames of the stacking scenario (seed 3, frames
// 120–149, the hand at work): the streams below.
const std::vector<Cloud::Ptr>& synthetic_stream() {
  static const std::vector<Cloud::Ptr> frames = [] {
    finst::sim::ScenarioConfig c;
    c.seed = 3;
    const finst::sim::Scenario s(c);
    std::vector<Cloud::Ptr> out;
    for (int k = 120; k < 150; ++k) {
      Cloud::Ptr cloud(new Cloud);
      pcl::copyPointCloud(s.render_frame(k), *cloud);
      out.push_back(cloud);
    }
    return out;
  }();
  return frames;
}

// finst in a stream: consecutive synthetic frames, the table plane reused;
// range(0): 0 Euclidean, 1 convex segmentation.
void BM_Finst_FrontEnd_Stream(benchmark::State& state) {
  const std::vector<Cloud::Ptr>& frames = synthetic_stream();
  finst::FrontEndParams params;
  params.segmentation = state.range(0) == 0 ? finst::Segmentation::euclidean : finst::Segmentation::convex;
  finst::LocationFrontEnd fe(params);
  finst::FrontEndFrame f;  // reused, as the Individuator reuses it
  fe.process(*frames[0], f);
  std::size_t k = 0;
  double ws = 0, vox = 0, plane = 0, cl = 0, seg = 0;
  const double faults0 = page_faults();
  for (auto _ : state) {
    fe.process(*frames[k], f);
    ws += f.timings.workspace_ms, vox += f.timings.voxel_ms, plane += f.timings.plane_ms;
    cl += f.timings.cluster_ms, seg += f.timings.segment_ms;
    k = (k + 1) % frames.size();
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["faults"] = (page_faults() - faults0) / n;
  state.counters["centre_ms"] = ws / n;
  state.counters["crop_voxel_ms"] = vox / n;
  state.counters["plane_ms"] = plane / n;
  state.counters["cluster_ms"] = cl / n;
  state.counters["segment_ms"] = seg / n;
  state.SetLabel(finst::to_string(params.segmentation));
}

// Segmentation by shape on the real frames, band recovery on (the defaults):
// range(0) = 0 finst Euclidean, 1 finst convex, 2 PCL's supervoxels + LCCP
// on the points finst's Euclidean front end keeps (tests/lccp_baseline.hpp:
// that front end's time plus LCCP's), 3 the LCCP chain as a PCL user builds
// it: crop, pcl::VoxelGrid, pcl::SACSegmentation's plane, then supervoxels +
// LCCP on the voxels above it; range(1) = 0 a fresh front end per frame, 1
// one front end through all frames (LCCP has no state to keep: fresh only).
void BM_Shape(benchmark::State& state) {
  const Dataset& d = dataset(1);
  if (skip_if_empty(state, d)) return;
  const int method = static_cast<int>(state.range(0));
  const bool stream = state.range(1) == 1;
  finst::FrontEndParams params;
  params.segmentation = method == 1 ? finst::Segmentation::convex : finst::Segmentation::euclidean;
  finst::LocationFrontEnd kept(params);
  std::size_t k = 0, segments = 0;
  double centre = 0, vox = 0, plane = 0, seg = 0, rest = 0;  // finst's stages
  for (auto _ : state) {
    if (stream) {
      const auto& f = kept.process(*d.frames[k]);
      centre += f.timings.workspace_ms, vox += f.timings.voxel_ms, plane += f.timings.plane_ms;
      seg += f.timings.cluster_ms, rest += f.timings.segment_ms;
      segments += f.segments.size();
    } else if (method == 3) {
      const auto objects = pcl_remove_table(pcl_voxels(pcl_crop<pcl::PointXYZRGBA>(*d.frames[k], d.centres[k], 0.5f)));
      const auto labels = finst::testing::lccp_segments<pcl::PointXYZRGBA>(objects);
      segments += std::set<std::uint32_t>(labels.begin(), labels.end()).size();
    } else {
      finst::LocationFrontEnd fe(params);
      const auto f = fe.process(*d.frames[k]);
      centre += f.timings.workspace_ms, vox += f.timings.voxel_ms, plane += f.timings.plane_ms;
      seg += f.timings.cluster_ms, rest += f.timings.segment_ms;
      if (method == 2) {
        const auto labels = finst::testing::lccp_labels(*d.frames[k], f);
        segments += std::set<std::uint32_t>(labels.begin(), labels.end()).size() - 1;
      } else {
        segments += f.segments.size();
      }
    }
    k = (k + 1) % d.frames.size();
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["segments"] = static_cast<double>(segments) / n;
  if (method < 2) {
    state.counters["centre_ms"] = centre / n;
    state.counters["crop_voxel_ms"] = vox / n;
    state.counters["plane_ms"] = plane / n;
    state.counters["cluster_ms"] = seg / n;
    state.counters["segment_ms"] = rest / n;
  }
  static const char* names[] = {"finst euclidean", "finst convex", "pcl lccp on finst's front end", "pcl voxel grid + plane + lccp"};
  state.SetLabel(std::string(names[method]) + (stream ? " in-stream" : " fresh"));
}

// The convex front end's cost over the Euclidean one in a stream, both fed
// the same frame in turn within each iteration (so that the machine's
// drifts fall on both): range(0) = 0 the synthetic stream of
// BM_Finst_FrontEnd_Stream, 1 the mOSD learn frames; range(1) = 0 against
// the Euclidean front end, 1 against the convex front end without its
// occlusion join (what that step costs). Counters: each front end's mean
// time per frame from its own timings, and their difference.
void BM_Shape_Pair(benchmark::State& state) {
  if (state.range(0) == 1 && skip_if_empty(state, dataset(1))) return;
  const std::vector<Cloud::Ptr>& frames = state.range(0) == 0 ? synthetic_stream() : dataset(1).frames;
  const bool join_only = state.range(1) == 1;
  finst::FrontEndParams pe, pc;
  pc.segmentation = finst::Segmentation::convex;
  if (join_only) pe = pc, pe.occlusion.enabled = false;
  finst::LocationFrontEnd base(pe), convex(pc);
  finst::FrontEndFrame fe, fc;
  double te = 0, tc = 0;
  std::size_t k = 0;
  for (auto _ : state) {
    const bool convex_first = k % 2 == 1;  // neither always runs on the other's warm cache
    if (convex_first) convex.process(*frames[k], fc);
    base.process(*frames[k], fe);
    if (!convex_first) convex.process(*frames[k], fc);
    te += fe.timings.total_ms, tc += fc.timings.total_ms;
    k = (k + 1) % frames.size();
  }
  const double n = static_cast<double>(state.iterations());
  state.counters[join_only ? "without_join_ms" : "euclidean_ms"] = te / n;
  state.counters["convex_ms"] = tc / n;
  state.counters["difference_ms"] = (tc - te) / n;
  state.SetLabel(std::string(state.range(0) == 0 ? "synthetic stream" : "mOSD learn in a stream") +
                 (join_only ? ", convex without its occlusion join" : ", Euclidean"));
}

// ---- stage by stage, on the same inputs
void BM_Stage_Crop(benchmark::State& state) {
  const Dataset& d = dataset(static_cast<int>(state.range(1)));
  if (skip_if_empty(state, d)) return;
  std::size_t k = 0;
  for (auto _ : state) {
    if (state.range(0) == 0) {
      benchmark::DoNotOptimize(pcl_crop(*d.frames[k], d.centres[k], 0.5f));
    } else {
      finst::Workspace ws;
      ws.centre = d.centres[k];
      benchmark::DoNotOptimize(finst::crop_to_workspace(*d.frames[k], ws));
    }
    k = (k + 1) % d.frames.size();
  }
  state.SetLabel(std::string(state.range(0) == 0 ? "pcl " : "finst ") + dataset_name(static_cast<int>(state.range(1))));
}

void BM_Stage_Voxel(benchmark::State& state) {
  const Dataset& d = dataset(static_cast<int>(state.range(1)));
  if (skip_if_empty(state, d)) return;
  std::vector<pcl::PointCloud<pcl::PointXYZ>::Ptr> cropped;
  std::vector<std::vector<int>> kept;
  for (std::size_t i = 0; i < d.frames.size(); ++i) {
    cropped.push_back(pcl_crop(*d.frames[i], d.centres[i], 0.5f));
    finst::Workspace ws;
    ws.centre = d.centres[i];
    kept.push_back(finst::crop_to_workspace(*d.frames[i], ws));
  }
  std::size_t k = 0;
  for (auto _ : state) {
    if (state.range(0) == 0)
      benchmark::DoNotOptimize(pcl_voxels(cropped[k]));
    else
      benchmark::DoNotOptimize(finst::voxelize(*d.frames[k], kept[k], 0.01f));
    k = (k + 1) % d.frames.size();
  }
  state.SetLabel(std::string(state.range(0) == 0 ? "pcl " : "finst ") + dataset_name(static_cast<int>(state.range(1))));
}

// Crop + voxel grid as the front end runs them, on the frames as they come:
// range(0) = 0 PCL (crop into a new cloud, pcl::VoxelGrid), 1 finst with a
// fresh stream per frame (new buffers every frame), 2 finst in a stream (the
// scratch and the output grid kept from frame to frame, as the Individuator
// keeps them), 3 one read pass over every point's x, y, z (the least any crop
// does: this machine's memory speed, for scale); range(1) = dataset.
// Counters per frame: s_per_point (time over every point of the frame),
// faults (page faults), kept (points in the workspace), voxels, bytes (what
// the pass reads and writes: the frame's points, and per kept point and
// voxel the bytes of the arrays that finst's pass writes and reads again).
void BM_Stage_CropVoxel(benchmark::State& state) {
  const Dataset& d = dataset(static_cast<int>(state.range(1)));
  if (skip_if_empty(state, d)) return;
  const int mode = static_cast<int>(state.range(0));
  finst::detail::VoxelScratch kept_scratch;
  finst::VoxelGrid kept_grid;
  std::size_t k = 0;
  double points = 0, bytes = 0, kept = 0, voxels = 0;
  const auto count = [&](const finst::VoxelGrid& g) {
    kept += static_cast<double>(g.points.size());
    voxels += static_cast<double>(g.size());
    // per kept point: its voxel and index written, read, and written to the grid (6 ints);
    // per voxel: its table entry's cache line, sums, order and grid entries (~128 bytes)
    bytes += static_cast<double>(g.points.size() * 24 + g.size() * 128);
  };
  const double faults0 = page_faults();
  for (auto _ : state) {
    const Cloud& cloud = *d.frames[k];
    finst::Workspace ws;
    ws.centre = d.centres[k];
    if (mode == 0) {
      const auto v = pcl_voxels(pcl_crop(cloud, d.centres[k], 0.5f));
      benchmark::DoNotOptimize(v->size());
    } else if (mode == 1) {
      finst::detail::VoxelScratch scratch;
      const auto g = finst::voxelize_workspace(cloud, ws, 0.01f, scratch);
      benchmark::DoNotOptimize(g.size());
      count(g);
    } else if (mode == 2) {
      finst::voxelize_workspace(cloud, ws, 0.01f, kept_scratch, kept_grid);
      benchmark::DoNotOptimize(kept_grid.size());
      count(kept_grid);
    } else {
      float sum = 0;
      for (const auto& p : cloud) sum += p.x + p.y + p.z;  // NaN and all
      benchmark::DoNotOptimize(sum);
    }
    points += static_cast<double>(cloud.size());
    bytes += static_cast<double>(cloud.size() * sizeof(Cloud::PointType));
    k = (k + 1) % d.frames.size();
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["faults"] = (page_faults() - faults0) / n;
  state.counters["s_per_point"] = benchmark::Counter(points, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["bytes"] = bytes / n;
  if (mode == 1 || mode == 2) {
    state.counters["kept"] = kept / n;
    state.counters["voxels"] = voxels / n;
  }
  static const char* names[] = {"pcl", "finst fresh", "finst in-stream", "read pass"};
  state.SetLabel(std::string(names[mode]) + " " + dataset_name(static_cast<int>(state.range(1))));
}

void BM_Stage_Plane(benchmark::State& state) {
  const Dataset& d = dataset(static_cast<int>(state.range(1)));
  if (skip_if_empty(state, d)) return;
  std::vector<pcl::PointCloud<pcl::PointXYZ>::Ptr> voxels;
  std::vector<std::vector<Eigen::Vector3f>> centroids;
  for (std::size_t i = 0; i < d.frames.size(); ++i) {
    voxels.push_back(pcl_voxels(pcl_crop(*d.frames[i], d.centres[i], 0.5f)));
    centroids.emplace_back();
    for (const auto& p : *voxels.back()) centroids.back().push_back(p.getVector3fMap());
  }
  std::size_t k = 0;
  finst::PlaneParams params;
  for (auto _ : state) {
    if (state.range(0) == 0)
      benchmark::DoNotOptimize(pcl_remove_table(voxels[k]));
    else
      benchmark::DoNotOptimize(finst::find_plane(centroids[k], params));
    k = (k + 1) % d.frames.size();
  }
  state.SetLabel(std::string(state.range(0) == 0 ? "pcl " : "finst ") + dataset_name(static_cast<int>(state.range(1))));
}

void BM_Stage_Cluster(benchmark::State& state) {
  const Dataset& d = dataset(static_cast<int>(state.range(1)));
  if (skip_if_empty(state, d)) return;
  std::vector<pcl::PointCloud<pcl::PointXYZ>::Ptr> objects;
  std::vector<std::vector<Eigen::Vector3f>> points;
  for (std::size_t i = 0; i < d.frames.size(); ++i) {
    objects.push_back(pcl_remove_table(pcl_voxels(pcl_crop(*d.frames[i], d.centres[i], 0.5f))));
    points.emplace_back();
    for (const auto& p : *objects.back()) points.back().push_back(p.getVector3fMap());
  }
  std::size_t k = 0;
  finst::ClusteringParams params;
  for (auto _ : state) {
    if (state.range(0) == 0)
      benchmark::DoNotOptimize(pcl_clusters(objects[k]));
    else
      benchmark::DoNotOptimize(finst::euclidean_clusters(points[k], params));
    k = (k + 1) % d.frames.size();
  }
  state.SetLabel(std::string(state.range(0) == 0 ? "pcl " : "finst ") + dataset_name(static_cast<int>(state.range(1))));
}

BENCHMARK(BM_Pcl_Chain)->DenseRange(0, 1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Finst_FrontEnd)->DenseRange(0, 1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Finst_FrontEnd_WithBand)->DenseRange(0, 1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Finst_FrontEnd_Stream)->DenseRange(0, 1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Shape)->Args({0, 0})->Args({1, 0})->Args({2, 0})->Args({3, 0})->Args({0, 1})->Args({1, 1})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Shape_Pair)->ArgsProduct({{0, 1}, {0, 1}})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Stage_Crop)->ArgsProduct({{0, 1}, {0, 1}})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Stage_Voxel)->ArgsProduct({{0, 1}, {0, 1}})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Stage_CropVoxel)->ArgsProduct({{0, 1, 2, 3}, {0, 1}})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Stage_Plane)->ArgsProduct({{0, 1}, {0, 1}})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Stage_Cluster)->ArgsProduct({{0, 1}, {0, 1}})->Unit(benchmark::kMillisecond);

}  // namespace
