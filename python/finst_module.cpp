// finst — the Python module: `import finst`.
// SPDX-License-Identifier: BSD-3-Clause
//
// finst.Individuator over numpy arrays (N×3 or H×W×3 x y z, optional colours
// of the same shape), the PCD reader and the PMOTA of a result folder. The
// clouds are PointXYZRGBA, colour 0 where none is given: the point type of
// `finst run`, so that both give the same labels for the same frames.
#include "config_json.hpp"
#include "scoring.hpp"

#include "finst/io/error.hpp"
#include "finst/io/pcd_sequence.hpp"
#include "finst/pcl/individuator.hpp"
#include "finst/version.hpp"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <string>
#include <vector>

namespace py = pybind11;

namespace {

using Point = pcl::PointXYZRGBA;

finst::IndividuatorConfig config_of(const py::object& config) {
  if (config.is_none()) return {};
  if (py::isinstance<py::str>(config)) return finst::cli::read_config_file(config.cast<std::string>());
  if (py::isinstance<py::dict>(config)) {
    const std::string text = py::module_::import("json").attr("dumps")(config).cast<std::string>();
    return finst::cli::config_from_json(nlohmann::json::parse(text), "config");
  }
  throw py::type_error("finst.Individuator: config must be None, a dict or the path of a JSON file");
}

// The shape of a cloud array: (N, 3) → {N, 1}, (H, W, 3) → {W, H}.
std::pair<std::size_t, std::size_t> cloud_shape(const py::array& a, const char* what) {
  if (a.ndim() == 2 && a.shape(1) == 3) return {static_cast<std::size_t>(a.shape(0)), 1};
  if (a.ndim() == 3 && a.shape(2) == 3) return {static_cast<std::size_t>(a.shape(1)), static_cast<std::size_t>(a.shape(0))};
  throw py::value_error(std::string("finst: ") + what + " must be an N×3 or H×W×3 array");
}

// The label array of a cloud of `shape`.
py::array_t<std::uint32_t> label_array(const std::vector<std::uint32_t>& labels, const py::array& like) {
  std::vector<py::ssize_t> shape(like.shape(), like.shape() + like.ndim() - 1);
  py::array_t<std::uint32_t> out(shape);
  std::copy(labels.begin(), labels.end(), out.mutable_data());
  return out;
}

py::array_t<double> matrix(const Eigen::Matrix3d& m) {
  py::array_t<double> out({static_cast<py::ssize_t>(m.rows()), static_cast<py::ssize_t>(m.cols())});
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c) out.mutable_at(r, c) = m(r, c);
  return out;
}

class PyIndividuator {
 public:
  PyIndividuator(const std::string& method, const py::object& config, const py::object& sequence)
      : individuator_(make(method, config, sequence)) {}

  py::tuple process(const py::array& xyz_in, const py::object& rgb_in) {
    const auto [width, height] = cloud_shape(xyz_in, "xyz");
    const auto xyz = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(xyz_in);
    if (!xyz) throw py::value_error("finst: xyz must be an array of numbers");
    std::optional<py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>> rgb;
    if (!rgb_in.is_none()) {
      const py::array r = py::array::ensure(rgb_in);
      if (!r || r.ndim() != xyz_in.ndim() || !std::equal(r.shape(), r.shape() + r.ndim(), xyz_in.shape()))
        throw py::value_error("finst: rgb must have the shape of xyz");
      rgb = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>::ensure(r);
      if (!*rgb) throw py::value_error("finst: rgb must be an array of numbers 0–255");
    }
    const std::size_t n = width * height;
    cloud_.resize(n);
    cloud_.width = static_cast<std::uint32_t>(width);
    cloud_.height = static_cast<std::uint32_t>(height);
    cloud_.is_dense = false;
    const float* p = xyz.data();
    const std::uint8_t* c = rgb ? rgb->data() : nullptr;
    for (std::size_t i = 0; i < n; ++i) {
      Point& q = cloud_[i];
      q.x = p[3 * i], q.y = p[3 * i + 1], q.z = p[3 * i + 2];
      q.r = c ? c[3 * i] : 0, q.g = c ? c[3 * i + 1] : 0, q.b = c ? c[3 * i + 2] : 0, q.a = c ? 255 : 0;
    }
    finst::FrameResult r;
    {
      py::gil_scoped_release release;  // other Python threads run meanwhile (one Individuator per thread)
      r = individuator_.process(cloud_);
    }
    py::list objects;
    for (const auto& o : r.objects) {
      py::dict d;
      d["id"] = o.id;
      py::array_t<double> centroid(3);
      std::copy(o.gaussian.mean().data(), o.gaussian.mean().data() + 3, centroid.mutable_data());
      d["centroid"] = centroid;
      d["covariance"] = matrix(o.gaussian.covariance());
      py::array_t<std::int64_t> points(static_cast<py::ssize_t>(o.points.size()));
      std::copy(o.points.begin(), o.points.end(), points.mutable_data());
      d["points"] = points;
      d["state"] = finst::to_string(o.state);
      d["rectified"] = finst::to_string(o.rectified);
      objects.append(d);
    }
    return py::make_tuple(label_array(r.labels, xyz_in), objects);
  }

  py::dict state() const {
    const finst::IndividuatorState s = individuator_.state();
    py::dict d;
    d["window_observations"] = s.window_observations;
    d["remembered_objects"] = s.remembered_objects;
    d["remembered_voxels"] = s.remembered_voxels;
    d["model_components"] = s.model_components;
    d["pose_hypotheses"] = s.pose_hypotheses;
    return d;
  }

  void reset() { individuator_.reset(); }
  std::string method() const { return finst::to_string(individuator_.config().method); }

 private:
  static finst::IndividuatorConfig make(const std::string& method, const py::object& config, const py::object& sequence) {
    finst::IndividuatorConfig c = config_of(config);
    if (!method.empty()) c.method = finst::parse_method(method);
    if (!sequence.is_none()) finst::cli::apply_sequence_workspace(c, py::str(sequence).cast<std::string>());
    return c;
  }
  finst::Individuator<Point> individuator_;
  pcl::PointCloud<Point> cloud_;  // the frame's cloud, its storage reused
};

py::dict read_pcd(const std::string& path) {
  const finst::io::PcdInfo info = finst::io::read_pcd_info(path);
  const auto frame = finst::io::read_frame<Point>(path);
  const pcl::PointCloud<Point>& cloud = *frame.cloud;
  const bool organized = cloud.height > 1;
  std::vector<py::ssize_t> shape = organized ? std::vector<py::ssize_t>{cloud.height, cloud.width}
                                             : std::vector<py::ssize_t>{static_cast<py::ssize_t>(cloud.size())};
  std::vector<py::ssize_t> shape3 = shape;
  shape3.push_back(3);
  py::array_t<float> xyz(shape3);
  float* x = xyz.mutable_data();
  for (std::size_t i = 0; i < cloud.size(); ++i) x[3 * i] = cloud[i].x, x[3 * i + 1] = cloud[i].y, x[3 * i + 2] = cloud[i].z;
  py::dict d;
  d["xyz"] = xyz;
  d["width"] = cloud.width;
  d["height"] = cloud.height;
  if (info.has_field("rgb") || info.has_field("rgba")) {
    py::array_t<std::uint8_t> rgb(shape3);
    std::uint8_t* c = rgb.mutable_data();
    for (std::size_t i = 0; i < cloud.size(); ++i) c[3 * i] = cloud[i].r, c[3 * i + 1] = cloud[i].g, c[3 * i + 2] = cloud[i].b;
    d["rgb"] = rgb;
  } else {
    d["rgb"] = py::none();
  }
  if (frame.has_truth) {
    py::array_t<std::uint32_t> label(shape);
    std::copy(frame.truth.begin(), frame.truth.end(), label.mutable_data());
    d["label"] = label;
  } else {
    d["label"] = py::none();
  }
  return d;
}

py::dict pmota(const std::string& truth_dir, const std::string& result_dir, bool ignore_hand) {
  finst::eval::PmotaOptions options;
  if (ignore_hand) options.ignore_labels.push_back(finst::cli::hand_label_of(truth_dir));
  finst::eval::PmotaSummary s;
  {
    py::gil_scoped_release release;
    s = finst::cli::score_folders(truth_dir, result_dir, options);
  }
  py::dict d;
  d["mean"] = s.pmota_mean;
  d["std"] = s.pmota_std;
  d["pooled"] = s.pmota_pooled;
  d["frames"] = s.frames;
  d["frames_scored"] = s.frames_scored;
  std::vector<double> per_frame;
  for (const auto& f : s.per_frame) per_frame.push_back(f.pmota);
  d["per_frame"] = per_frame;
  d["misses"] = s.totals.misses;
  d["false_positives"] = s.totals.false_positives;
  d["mismatches"] = s.totals.mismatches;
  d["id_switches"] = s.totals.id_switches;
  return d;
}

}  // namespace

PYBIND11_MODULE(finst, m) {
  m.doc() = "finst: unsupervised object individuation and tracking in RGB-D point-cloud sequences";
  m.attr("__version__") = FINST_VERSION_STRING;
  py::register_exception<finst::io::Error>(m, "Error", PyExc_RuntimeError);

  py::class_<PyIndividuator>(m, "Individuator",
                             "One camera stream: feed it one frame after another; objects keep their IDs.")
      .def(py::init<const std::string&, const py::object&, const py::object&>(), py::arg("method") = "",
           py::arg("config") = py::none(), py::arg("sequence") = py::none(),
           "method: 'proposed', 'location' or 'feature' (empty: the config's, by default proposed).\n"
           "config: None, a dict of parameters (the JSON of `finst run --config`) or the path of such a JSON file.\n"
           "sequence: a folder of frames whose sequence.json names the workspace (finst sim writes it), taken\n"
           "unless the config names one — as `finst run --input folder` does.")
      .def("process", &PyIndividuator::process, py::arg("xyz"), py::arg("rgb") = py::none(),
           "xyz: N×3 or H×W×3 float array (NaN: no depth); rgb: uint8 array of the same shape, or None.\n"
           "Returns (labels, objects): a uint32 array of xyz's shape without its last axis (0 = background,\n"
           "else the object's ID) and per object a dict: id, centroid, covariance, points (flat indices),\n"
           "state ('new', 'tracked', 'reappeared', 'glimpsed'), rectified.")
      .def("state", &PyIndividuator::state, "What the instance holds between frames.")
      .def("reset", &PyIndividuator::reset, "Starts a new sequence: IDs start again at 1.")
      .def_property_readonly("method", &PyIndividuator::method);

  m.def("read_pcd", &read_pcd, py::arg("path"),
        "Reads a PCD file: a dict of xyz (float32, H×W×3 for an organized cloud, else N×3), rgb (uint8 or None),\n"
        "label (uint32 or None), width, height.");
  m.def("pmota", &pmota, py::arg("truth_dir"), py::arg("result_dir"), py::arg("ignore_hand") = false,
        "PMOTA of a result folder (finst run's) against a truth folder (finst sim's), as `finst eval`.");
}
