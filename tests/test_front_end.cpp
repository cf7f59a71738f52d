// Individuation by location against PCL as the oracle: the same voxel
// centroids as pcl::VoxelGrid, the same plane as pcl::SACSegmentation (within
// tolerance), the same clusters as pcl::EuclideanClusterExtraction — on
// synthetic frames and on the real mOSD Kinect frames — and a defined result
// for every degenerate cloud.
#include "lccp_baseline.hpp"

#include "finst/eval/segmentation_score.hpp"
#include "finst/io/pcd_sequence.hpp"
#include "finst/pcl/front_end.hpp"
#include "finst/sim/scenario.hpp"

#include <gtest/gtest.h>

#include <pcl/filters/voxel_grid.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <filesystem>
#include <set>

namespace {
namespace fs = std::filesystem;

fs::path shared_data() {
  if (const char* env = std::getenv("FINST_DATA_DIR")) return env;
  return FINST_SHARED_DATA;
}

pcl::PointCloud<pcl::PointXYZ>::Ptr to_pcl(const std::vector<Eigen::Vector3f>& pts) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr c(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& p : pts) c->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  return c;
}

// Runs the front end on `cloud` and checks every step against PCL.
template <typename PointT>
void check_against_pcl(const pcl::PointCloud<PointT>& cloud, const std::string& what) {
  SCOPED_TRACE(what);
  finst::LocationFrontEnd fe;
  const finst::FrontEndFrame f = fe.process(cloud);
  ASSERT_TRUE(fe.workspace_centre().has_value());

  // 1. Voxel grid of the cropped points.
  finst::Workspace ws = fe.params().workspace;
  ws.centre = fe.workspace_centre();
  const std::vector<int> kept = finst::crop_to_workspace(cloud, ws);
  pcl::PointCloud<pcl::PointXYZ>::Ptr cropped(new pcl::PointCloud<pcl::PointXYZ>);
  for (const int i : kept) cropped->push_back(pcl::PointXYZ(cloud[i].x, cloud[i].y, cloud[i].z));
  pcl::VoxelGrid<pcl::PointXYZ> vg;
  vg.setInputCloud(cropped);
  vg.setLeafSize(0.01f, 0.01f, 0.01f);
  pcl::PointCloud<pcl::PointXYZ> voxels;
  vg.filter(voxels);
  ASSERT_EQ(voxels.size(), f.voxels.size());
  float worst = 0;
  for (std::size_t v = 0; v < voxels.size(); ++v)
    worst = std::max(worst, (voxels[v].getVector3fMap() - f.voxels.centroids[v]).cwiseAbs().maxCoeff());
  EXPECT_LT(worst, 2e-6f) << "largest centroid difference";
  std::size_t members = 0;
  for (std::size_t v = 0; v < f.voxels.size(); ++v) members += f.voxels.count(v);
  EXPECT_EQ(members, kept.size());
  // Every input point maps to the voxel whose cell contains it.
  const auto per_voxel = f.voxels.members();
  for (std::size_t v = 0; v < f.voxels.size(); v += 97)
    for (const int i : per_voxel[v]) {
      const Eigen::Vector3f p(cloud[i].x, cloud[i].y, cloud[i].z);
      ASSERT_EQ((p * (1.0f / 0.01f)).array().floor().cast<int>().matrix(), f.voxels.cells[v]);
    }

  // 2. The table plane.
  ASSERT_TRUE(f.table.has_value());
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setOptimizeCoefficients(true);
  seg.setModelType(pcl::SACMODEL_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setDistanceThreshold(0.01);
  seg.setMaxIterations(1000);
  seg.setInputCloud(to_pcl(f.voxels.centroids));
  pcl::ModelCoefficients coefficients;
  pcl::PointIndices inliers;
  seg.segment(inliers, coefficients);
  ASSERT_EQ(coefficients.values.size(), 4u);
  Eigen::Vector3f n(coefficients.values[0], coefficients.values[1], coefficients.values[2]);
  float d = coefficients.values[3] / n.norm();
  n.normalize();
  if (d < 0) n = -n, d = -d;
  EXPECT_GT(n.dot(f.table->normal), std::cos(2.0f * 3.14159265f / 180));
  EXPECT_NEAR(d, f.table->d, 0.005f);

  // 3. Clusters of the voxels above the table.
  std::vector<Eigen::Vector3f> objects;
  for (const int v : f.object_voxels) objects.push_back(f.voxels.centroids[static_cast<std::size_t>(v)]);
  const auto object_cloud = to_pcl(objects);
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(object_cloud);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(0.02);
  ec.setMinClusterSize(30);
  ec.setSearchMethod(tree);
  ec.setInputCloud(object_cloud);
  std::vector<pcl::PointIndices> reference;
  ec.extract(reference);
  std::set<std::vector<int>> theirs, ours;
  for (auto& r : reference) {
    std::sort(r.indices.begin(), r.indices.end());
    theirs.insert(r.indices);
  }
  for (const auto& s : f.segments) {
    std::vector<int> local;  // voxel ids → positions in object_voxels
    for (const int v : s.voxels)
      local.push_back(static_cast<int>(std::lower_bound(f.object_voxels.begin(), f.object_voxels.end(), v) -
                                       f.object_voxels.begin()));
    std::sort(local.begin(), local.end());
    ours.insert(local);
  }
  EXPECT_EQ(ours.size(), f.segments.size());
  EXPECT_TRUE(ours == theirs) << "finst " << ours.size() << " clusters, PCL " << theirs.size();
  EXPECT_GE(f.segments.size(), 1u);

  // 4. Labels reach exactly the segments' input points.
  std::size_t labelled = 0, in_segments = 0;
  for (const auto l : f.labels) labelled += l != 0;
  for (const auto& s : f.segments) in_segments += s.points.size();
  EXPECT_EQ(labelled, in_segments);
  for (std::size_t c = 0; c < f.segments.size(); ++c)
    for (const int i : f.segments[c].points) ASSERT_EQ(f.labels[static_cast<std::size_t>(i)], c + 1);
}

TEST(FrontEnd, EqualsPclOnSyntheticFrames) {
  for (const auto kind : {finst::sim::ScenarioKind::stacking, finst::sim::ScenarioKind::occluding}) {
    finst::sim::ScenarioConfig c;
    c.kind = kind;
    c.seed = 31;
    const finst::sim::Scenario s(c);
    for (const int k : {0, 170, 299}) check_against_pcl(s.render_frame(k), std::string(to_string(kind)) + " " + std::to_string(k));
  }
}

TEST(FrontEnd, EqualsPclOnRealKinectFrames) {
  const fs::path dir = shared_data() / "mosd" / "learn";
  if (!fs::is_directory(dir)) GTEST_SKIP() << "no mOSD frames in " << dir << " (set FINST_DATA_DIR)";
  const finst::io::PcdSequence seq(dir);
  for (std::size_t i = 0; i < seq.size(); ++i) {
    const auto frame = seq.read<pcl::PointXYZRGBA>(i);
    check_against_pcl(*frame.cloud, seq.path(i).filename().string());
  }
}

// Calls `visit(cloud, object)` for each mOSD learn frame numbered `first`
// to `last` (its cloud, and per point its truth object, 0: none); returns
// how many frames there were, or −1 where the data is absent.
template <typename Visit>
int for_each_learn_frame(int first, int last, Visit&& visit) {
  const fs::path dir = shared_data() / "mosd" / "learn";
  if (!fs::is_directory(dir)) return -1;
  const finst::io::PcdSequence seq(dir);
  int frames = 0;
  for (std::size_t i = 0; i < seq.size(); ++i) {
    const std::string name = seq.path(i).stem().string();
    const int number = name.rfind("learn", 0) == 0 ? std::atoi(name.c_str() + 5) : -1;
    if (number < first || number > last) continue;
    ++frames;
    const auto frame = seq.read<pcl::PointXYZRGBA>(i);
    EXPECT_TRUE(frame.has_truth) << name;
    std::vector<std::uint32_t> object(frame.truth.size());
    for (std::size_t k = 0; k < object.size(); ++k) object[k] = frame.truth[k] / 10 >= 2 ? frame.truth[k] / 10 : 0;
    visit(*frame.cloud, object);
  }
  return frames;
}

finst::FrontEndParams by_shape_params(bool occlusion = true) {
  finst::FrontEndParams p;
  p.segmentation = finst::Segmentation::convex;
  p.occlusion.enabled = occlusion;
  return p;
}

// The convex front end against PCL's supervoxels + LCCP (as a new user sets
// it up) on the eight stacked-boxes frames of the mOSD learn set, by the
// truth labels: at least as many objects correct as LCCP, and more than
// Euclidean clustering (which merges every stack).
TEST(FrontEnd, ConvexSegmentationIsNoWorseThanPclLccpOnStackedBoxes) {
#ifdef FINST_SANITIZED
  GTEST_SKIP() << "PCL's precompiled SupervoxelClustering frees memory the sanitized build allocated (tests/CMakeLists.txt)";
#endif
  int euclidean = 0, convex = 0, lccp = 0;
  const int frames = for_each_learn_frame(17, 24, [&](const auto& cloud, const std::vector<std::uint32_t>& object) {
    finst::LocationFrontEnd by_location;
    const auto located = by_location.process(cloud);
    euclidean += finst::eval::score_segmentation(object, located.labels).correct;
    lccp += finst::eval::score_segmentation(object, finst::testing::lccp_labels(cloud, located)).correct;
    finst::LocationFrontEnd by_shape(by_shape_params());
    convex += finst::eval::score_segmentation(object, by_shape.process(cloud).labels).correct;
  });
  if (frames < 0) GTEST_SKIP() << "no mOSD frames in " << shared_data() << " (set FINST_DATA_DIR)";
  ASSERT_EQ(frames, 8);
  EXPECT_GE(convex, lccp) << "of 20 stacked boxes: convex " << convex << ", LCCP " << lccp;
  EXPECT_GT(convex, euclidean);
}

// The eight "occluded" frames of the mOSD learn set: boxes seen on both sides
// of a nearer object. Joining regions across the occluder
// (occlusion_bridges.hpp) gets more of them correct than the convex front
// end without it, and merges no two truth objects more.
TEST(FrontEnd, ConvexSegmentationJoinsAnObjectSeenOnBothSidesOfAnOccluder) {
  finst::eval::SegmentationScore with, without;
  const int frames = for_each_learn_frame(25, 32, [&](const auto& cloud, const std::vector<std::uint32_t>& object) {
    finst::LocationFrontEnd joined(by_shape_params(true)), apart(by_shape_params(false));
    with += finst::eval::score_segmentation(object, joined.process(cloud).labels);
    without += finst::eval::score_segmentation(object, apart.process(cloud).labels);
  });
  if (frames < 0) GTEST_SKIP() << "no mOSD frames in " << shared_data() << " (set FINST_DATA_DIR)";
  ASSERT_EQ(frames, 8);
  EXPECT_GT(with.correct, without.correct) << "of " << with.objects << " objects";
  EXPECT_LE(with.merged, without.merged);
  EXPECT_LT(with.split, without.split);
}

// mOSD learn0 and learn1: printed boxes whose print ends beside a box edge.
// The voxels on the print's border hold two colours (colour.mixed_chroma);
// at the edge their blended normals make steps with the faces, not concave
// creases. By the truth labels, every object comes out correct when only
// concave connections count against the band (the default), and a box is
// cut along its print when steps count too (one of each frame at
// mixed_chroma 30, one of the two at 20).
TEST(FrontEnd, APrintBesideABoxEdgeDoesNotCutTheBox) {
  finst::eval::SegmentationScore concave, steps;
  const int frames = for_each_learn_frame(0, 1, [&](const auto& cloud, const std::vector<std::uint32_t>& object) {
    finst::FrontEndParams with_steps = by_shape_params();
    with_steps.convex.colour.mixed_steps = true;
    finst::LocationFrontEnd by_default(by_shape_params()), counting_steps(with_steps);
    concave += finst::eval::score_segmentation(object, by_default.process(cloud).labels);
    steps += finst::eval::score_segmentation(object, counting_steps.process(cloud).labels);
  });
  if (frames < 0) GTEST_SKIP() << "no mOSD frames in " << shared_data() << " (set FINST_DATA_DIR)";
  ASSERT_EQ(frames, 2);
  EXPECT_EQ(concave.correct, concave.objects);
  EXPECT_EQ(steps.split, 1);
}

TEST(FrontEnd, ReusesTheTablePlaneOnTheNextFrame) {
  finst::sim::ScenarioConfig c;
  c.seed = 32;
  const finst::sim::Scenario s(c);
  finst::LocationFrontEnd fe;
  const auto first = fe.process(s.render_frame(0));
  const auto second = fe.process(s.render_frame(1));
  ASSERT_TRUE(first.table && second.table);
  EXPECT_TRUE(second.table_reused);
  EXPECT_GT(first.table->normal.dot(second.table->normal), 0.9999f);
  fe.reset();
  EXPECT_FALSE(fe.process(s.render_frame(2)).table_reused);
}

pcl::PointCloud<pcl::PointXYZ> organized(std::uint32_t w, std::uint32_t h, float value) {
  pcl::PointCloud<pcl::PointXYZ> c;
  c.resize(w * h);
  c.width = w;
  c.height = h;
  for (auto& p : c) p.x = p.y = p.z = value;
  return c;
}

void check_degenerate_clouds(finst::Segmentation segmentation) {
  SCOPED_TRACE(finst::to_string(segmentation));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  finst::FrontEndParams params;
  params.segmentation = segmentation;
  {  // empty
    finst::LocationFrontEnd fe(params);
    const auto f = fe.process(pcl::PointCloud<pcl::PointXYZ>());
    EXPECT_TRUE(f.labels.empty());
    EXPECT_TRUE(f.segments.empty());
  }
  {  // organized, all NaN: one background label per point, no centre yet
    finst::LocationFrontEnd fe(params);
    const auto f = fe.process(organized(64, 48, nan));
    EXPECT_EQ(f.labels.size(), 64u * 48);
    EXPECT_TRUE(f.segments.empty());
    EXPECT_FALSE(fe.workspace_centre().has_value());
  }
  {  // one point; then all points in one voxel
    finst::LocationFrontEnd fe(params);
    pcl::PointCloud<pcl::PointXYZ> one;
    one.push_back(pcl::PointXYZ(0.01f, 0.02f, 1.0f));
    EXPECT_TRUE(fe.process(one).segments.empty());
    auto same = organized(10, 10, 0.0005f);
    for (auto& p : same) p.z = 1.0005f;
    const auto f = fe.process(same);
    EXPECT_EQ(f.voxels.size(), 1u);
    EXPECT_EQ(f.voxels.count(0), 100u);
    EXPECT_TRUE(f.segments.empty());
  }
  {  // only a table: no segment
    finst::sim::Scene scene;
    const auto cam = finst::sim::Camera::looking_at(Eigen::Vector3d(0, -0.5, 0.9), Eigen::Vector3d(0, 0.05, 0));
    finst::Rng rng(1);
    finst::LocationFrontEnd fe(params);
    const auto f = fe.process(finst::sim::render(scene, cam, finst::sim::DepthNoise{}, rng));
    ASSERT_TRUE(f.table.has_value());
    EXPECT_TRUE(f.segments.empty());
    EXPECT_NEAR((*fe.workspace_centre() - Eigen::Vector3f(0, 0, 1.0548f)).norm(), 0, 0.02);
  }
  {  // no table: two separate blobs in free space become two segments
    pcl::PointCloud<pcl::PointXYZ> blobs;
    finst::Rng rng(3);
    for (int b = 0; b < 2; ++b)
      for (int i = 0; i < 3000; ++i)
        blobs.push_back(pcl::PointXYZ(static_cast<float>(-0.1 + 0.2 * b + 0.02 * rng.normal()),
                                      static_cast<float>(0.02 * rng.normal()), static_cast<float>(1.0 + 0.02 * rng.normal())));
    finst::FrontEndParams p = params;
    p.workspace.centre = Eigen::Vector3f(0, 0, 1);
    finst::LocationFrontEnd fe(p);
    const auto f = fe.process(blobs);
    EXPECT_FALSE(f.table.has_value());
    EXPECT_EQ(f.segments.size(), 2u);
  }
}


// The same for both segmentations: convex segmentation only cuts segments
// that are there, so a degenerate cloud gives what it gives by location.
TEST(FrontEnd, DegenerateCloudsGiveDefinedResults) {
  for (const auto segmentation : {finst::Segmentation::euclidean, finst::Segmentation::convex})
    check_degenerate_clouds(segmentation);
}


TEST(FrontEnd, AbsurdParametersAreRejected) {
  finst::FrontEndParams p;
  p.leaf = -0.01f;
  EXPECT_THROW(finst::LocationFrontEnd{p}, std::invalid_argument);
  p = {};
  p.workspace.radius = 0;
  EXPECT_THROW(finst::LocationFrontEnd{p}, std::invalid_argument);
  p = {};
  p.clustering.tolerance = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(finst::LocationFrontEnd{p}, std::invalid_argument);
  p = {};
  p.clustering.min_size = 10;
  p.clustering.max_size = 5;
  EXPECT_THROW(finst::LocationFrontEnd{p}, std::invalid_argument);
  p = {};
  p.plane.threshold = 0;
  EXPECT_THROW(finst::LocationFrontEnd{p}, std::invalid_argument);
  p = {};
  p.workspace.box_min = Eigen::Vector3f(0, 0, 0);
  p.workspace.box_max = Eigen::Vector3f(1, -1, 1);
  EXPECT_THROW(finst::LocationFrontEnd{p}, std::invalid_argument);
}

TEST(FrontEnd, HugeCoordinatesAreAClearError) {
  pcl::PointCloud<pcl::PointXYZ> far;
  for (int i = 0; i < 100; ++i) far.push_back(pcl::PointXYZ(1e6f + i, 0, 1e6f));
  finst::FrontEndParams p;
  p.workspace.box_min = Eigen::Vector3f(-1e7f, -1e7f, -1e7f);
  p.workspace.box_max = Eigen::Vector3f(1e7f, 1e7f, 1e7f);
  finst::LocationFrontEnd fe(p);
  EXPECT_THROW(fe.process(far), std::invalid_argument);
}

}  // namespace
