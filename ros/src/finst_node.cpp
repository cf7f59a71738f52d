// finst_node — finst in a ROS 1 graph: sensor_msgs/PointCloud2 in (~input),
// the labelled cloud (~output), markers (~markers), a label image
// (~label_image) and the object list as JSON (~objects) out. docs/ros.md.
// SPDX-License-Identifier: BSD-3-Clause
#include "cloud_message.hpp"

#include "config_json.hpp"
#include "series.hpp"
#include "finst/pcl/individuator.hpp"

#include <nlohmann/json.hpp>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/String.h>
#include <visualization_msgs/MarkerArray.h>

#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

namespace finst_ros {
namespace {

// A ROS parameter (from a launch file's <rosparam> or `rosparam set`) as JSON.
nlohmann::json json_of(XmlRpc::XmlRpcValue& v) {
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean: return static_cast<bool>(v);
    case XmlRpc::XmlRpcValue::TypeInt: return static_cast<int>(v);
    case XmlRpc::XmlRpcValue::TypeDouble: return static_cast<double>(v);
    case XmlRpc::XmlRpcValue::TypeString: return static_cast<std::string>(v);
    case XmlRpc::XmlRpcValue::TypeArray: {
      nlohmann::json a = nlohmann::json::array();
      for (int i = 0; i < v.size(); ++i) a.push_back(json_of(v[i]));
      return a;
    }
    case XmlRpc::XmlRpcValue::TypeStruct: {
      nlohmann::json o = nlohmann::json::object();
      for (auto& [key, value] : v) o[key] = json_of(value);
      return o;
    }
    default: throw std::invalid_argument("~config holds a value of a type JSON has no word for");
  }
}

// The configuration from the private parameters: ~config (a dictionary, JSON
// text, or the path of a JSON file as `finst run --config` takes), then
// ~method, ~segmentation and ~sequence as `finst run`'s flags.
finst::IndividuatorConfig config_of(ros::NodeHandle& pnh) {
  finst::IndividuatorConfig config;
  XmlRpc::XmlRpcValue value;
  if (pnh.getParam("config", value)) {
    if (value.getType() == XmlRpc::XmlRpcValue::TypeStruct) {
      config = finst::cli::config_from_json(json_of(value), "~config");
    } else if (value.getType() == XmlRpc::XmlRpcValue::TypeString) {
      const std::string text = value;
      const auto first = text.find_first_not_of(" \t\r\n");
      if (first != std::string::npos && text[first] == '{')
        config = finst::cli::config_from_json(nlohmann::json::parse(text), "~config");
      else if (first != std::string::npos)
        config = finst::cli::read_config_file(text);
    } else {
      throw std::invalid_argument("~config must be a dictionary, JSON text or the path of a JSON file");
    }
  }
  finst::cli::apply_run_options(config, pnh.param<std::string>("method", ""), pnh.param<std::string>("segmentation", ""),
                                pnh.param<std::string>("sequence", ""));
  return config;  // validated by the Individuator
}

// The frame's objects as the outputs tell them.
FrameReport report_of(const finst::FrameResult& r) {
  FrameReport f;
  for (const auto& o : r.objects)
    f.objects.push_back({o.id, &o.points, o.gaussian.mean(), o.gaussian.covariance(), finst::to_string(o.state),
                         finst::to_string(o.rectified)});
  f.occluded = r.occluded;
  return f;
}

class FinstNode {
 public:
  FinstNode() : pnh_("~"), individuator_(config_of(pnh_)) {
    queue_size_ = pnh_.param("queue_size", 1);
    lazy_ = pnh_.param("lazy", false);
    jump_back_s_ = pnh_.param("jump_back_reset", 1.0);
    if (queue_size_ < 1 || queue_size_ > 10000)
      throw std::invalid_argument("~queue_size must be in [1, 10000], not " + std::to_string(queue_size_));
    if (!(jump_back_s_ >= 0) || !std::isfinite(jump_back_s_))
      throw std::invalid_argument("~jump_back_reset must be a finite number of seconds >= 0 (0: never)");
    const auto watch = [this](const ros::SingleSubscriberPublisher&) { update_subscription(); };
    // Outgoing frames queue as incoming ones do: 1, the newest wins for a slow subscriber too.
    const auto q = static_cast<std::uint32_t>(queue_size_);
    output_ = pnh_.advertise<sensor_msgs::PointCloud2>("output", q, watch, watch);
    markers_ = pnh_.advertise<visualization_msgs::MarkerArray>("markers", q, watch, watch);
    image_ = pnh_.advertise<sensor_msgs::Image>("label_image", q, watch, watch);
    objects_ = pnh_.advertise<std_msgs::String>("objects", q, watch, watch);
    update_subscription();
    ROS_INFO("finst: method %s, %s front end; listening on %s (queue %d%s)",
             finst::to_string(individuator_.config().method),
             finst::to_string(individuator_.config().front_end.segmentation), pnh_.resolveName("input").c_str(),
             queue_size_, lazy_ ? ", only while someone subscribes" : "");
  }

  void summarize() const {
    if (individuated_ == 0) {
      std::printf("finst: %zu frames received, none individuated\n", received_);
      std::fflush(stdout);
      return;
    }
    const finst::cli::Series recent{recent_ms_};
    std::printf("finst: %zu frames received, %zu individuated, %zu skipped (unreadable or of another size), "
                "%zu late (stamp not after the previous frame's), %zu dropped (gaps in header.seq), "
                "%zu restarts (stamps jumping back); "
                "per frame in the node %.2f ms mean, %.2f ms max, %.2f ms p50 and %.2f ms p99 of the last %zu\n",
                received_, individuated_, skipped_, late_, dropped_, resets_, total_ms_ / static_cast<double>(individuated_),
                max_ms_, recent.quantile(0.5), recent.quantile(0.99), recent_ms_.size());
    std::fflush(stdout);
  }

 private:
  std::size_t listeners() const {
    return output_.getNumSubscribers() + markers_.getNumSubscribers() + image_.getNumSubscribers() +
           objects_.getNumSubscribers();
  }

  void update_subscription() {
    const bool want = !lazy_ || listeners() > 0;
    if (want && !input_) {
      input_ = pnh_.subscribe("input", static_cast<std::uint32_t>(queue_size_), &FinstNode::on_cloud, this);
    } else if (!want && input_) {
      input_.shutdown();
    }
  }

  void on_cloud(const sensor_msgs::PointCloud2ConstPtr& msg) {
    const auto start = std::chrono::steady_clock::now();
    ++received_;
    const std_msgs::Header& h = msg->header;
    if (received_ > 1 && h.seq > last_seq_ + 1) dropped_ += h.seq - last_seq_ - 1;
    last_seq_ = h.seq;
    if (!h.stamp.isZero() && !last_stamp_.isZero() && jump_back_s_ > 0 &&
        (last_stamp_ - h.stamp).toSec() > jump_back_s_) {
      // A bag played again (rosbag play -l) or a new recording: a new stream, as tf clears its buffer.
      ROS_WARN("finst: the stamps jumped back by %.3f s: a new stream, IDs start again at 1",
               (last_stamp_ - h.stamp).toSec());
      individuator_.reset();
      ++resets_;
      have_layout_ = false;
      last_stamp_ = ros::Time();
    }
    if (!h.stamp.isZero() && !last_stamp_.isZero() && h.stamp <= last_stamp_) {
      ++late_;
      ROS_WARN_THROTTLE(5, "finst: frame %u skipped: its stamp %.6f is not after the previous frame's (%.6f)", h.seq,
                        h.stamp.toSec(), last_stamp_.toSec());
      return;
    }
    if (have_layout_ && (msg->width != width_ || msg->height != height_)) {
      ++skipped_;
      ROS_WARN_THROTTLE(5, "finst: frame %u skipped: %u x %u points, the stream's frames have %u x %u", h.seq,
                        msg->width, msg->height, width_, height_);
      return;
    }
    finst::FrameResult r;
    try {
      cloud_from_message(*msg, cloud_);
      r = individuator_.process(cloud_);
    } catch (const std::exception& e) {
      ++skipped_;
      ROS_WARN_THROTTLE(5, "finst: frame %u skipped: %s", h.seq, e.what());
      return;
    }
    if (!have_layout_) have_layout_ = true, width_ = msg->width, height_ = msg->height;
    last_stamp_ = h.stamp;

    if (output_.getNumSubscribers() > 0) {
      sensor_msgs::PointCloud2Ptr out(new sensor_msgs::PointCloud2);
      labelled_message(*msg, r.labels, *out);
      output_.publish(out);
    }
    if (image_.getNumSubscribers() > 0 && msg->height > 1) {
      sensor_msgs::ImagePtr image(new sensor_msgs::Image);
      label_image(h, msg->width, msg->height, r.labels, *image);
      image_.publish(image);
    }
    if (markers_.getNumSubscribers() > 0 || objects_.getNumSubscribers() > 0) {
      const FrameReport report = report_of(r);
      if (markers_.getNumSubscribers() > 0) {
        visualization_msgs::MarkerArrayPtr markers(new visualization_msgs::MarkerArray);
        object_markers(h, cloud_, report, *markers);
        markers_.publish(markers);
      }
      if (objects_.getNumSubscribers() > 0) {
        std_msgs::StringPtr objects(new std_msgs::String);
        objects->data = objects_json(h, cloud_, report);
        objects_.publish(objects);
      }
    }
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    ++individuated_;
    total_ms_ += ms;
    max_ms_ = std::max(max_ms_, ms);
    if (recent_ms_.size() < kRecent) recent_ms_.push_back(ms);
    else recent_ms_[individuated_ % kRecent] = ms;  // bounded: the last kRecent frames
    ROS_DEBUG("finst: frame %u: %zu objects, %.2f ms in the node (%.2f ms in finst), %.1f ms after its stamp", h.seq,
              r.objects.size(), ms, r.timings.total_ms, (ros::Time::now() - h.stamp).toSec() * 1e3);
  }

  ros::NodeHandle pnh_;
  finst::Individuator<Point> individuator_;
  pcl::PointCloud<Point> cloud_;  // the frame's cloud, its storage reused
  ros::Subscriber input_;
  ros::Publisher output_, markers_, image_, objects_;
  int queue_size_ = 1;
  bool lazy_ = false;
  double jump_back_s_ = 1.0;
  bool have_layout_ = false;
  std::uint32_t width_ = 0, height_ = 0, last_seq_ = 0;
  ros::Time last_stamp_;
  std::size_t received_ = 0, skipped_ = 0, late_ = 0, dropped_ = 0, resets_ = 0;
  static constexpr std::size_t kRecent = 10000;
  std::size_t individuated_ = 0;
  double total_ms_ = 0, max_ms_ = 0;
  std::vector<double> recent_ms_;  // the node's time of the last kRecent frames
};

}  // namespace
}  // namespace finst_ros

int main(int argc, char** argv) {
  // Every frame's outputs are new buffers of megabytes (a 640 x 480 labelled cloud is 6 MB, its
  // serialized copy as much again). glibc maps blocks that large afresh and unmaps them when
  // freed, so each frame paid for ~4 000 new pages: 29 ms of page faults per frame with all four
  // outputs subscribed, against 4 ms of copying and writing (docs/ros.md). Kept in the heap, the
  // freed blocks serve the next frame.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's largest
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  ros::init(argc, argv, "finst");
  try {
    finst_ros::FinstNode node;
    ros::spin();
    node.summarize();
  } catch (const std::exception& e) {
    // Not ROS_FATAL: the node's handles are gone by now, and with the last of them ROS shut its
    // console down.
    std::fprintf(stderr, "finst_node: %s\n", e.what());
    return 1;
  }
  return 0;
}
