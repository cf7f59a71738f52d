// finst — the scripted stacking, unstacking and occluding scenarios.
// SPDX-License-Identifier: BSD-3-Clause
#include "finst/sim/scenario.hpp"

#include "finst/preprocess.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace finst::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
const Eigen::Vector3d kUp = Eigen::Vector3d::UnitZ();
constexpr Colour kSkin{222, 170, 130};
const Eigen::Vector3d kLookAt(0, 0.05, 0);  // where the optical axis meets the table: the workspace's centre

Eigen::Matrix3d yaw_rotation(double yaw) { return Eigen::AngleAxisd(yaw, kUp).toRotationMatrix(); }

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

// A saturated colour from a hue in [0, 1).
Colour hue_colour(double hue, double value) {
  const double h6 = hue * 6;
  const int sector = static_cast<int>(h6) % 6;
  const double f = h6 - std::floor(h6);
  double r = 0, g = 0, b = 0;
  switch (sector) {
    case 0: r = 1, g = f, b = 0.15; break;
    case 1: r = 1 - f, g = 1, b = 0.15; break;
    case 2: r = 0.15, g = 1, b = f; break;
    case 3: r = 0.15, g = 1 - f, b = 1; break;
    case 4: r = f, g = 0.15, b = 1; break;
    default: r = 1, g = 0.15, b = 1 - f; break;
  }
  const auto c = [&](double x) { return static_cast<std::uint8_t>(std::lround(255 * value * std::clamp(x, 0.0, 1.0))); };
  return {c(r), c(g), c(b)};
}

// Half the footprint of an object along the unit horizontal direction `dir`.
double half_extent_along(const ObjectSpec& o, double yaw, const Eigen::Vector3d& dir) {
  if (o.shape == Shape::cylinder) return o.size.x() / 2;
  const Eigen::Matrix3d r = yaw_rotation(yaw);
  return std::abs(r.col(0).dot(dir)) * o.size.x() / 2 + std::abs(r.col(1).dot(dir)) * o.size.y() / 2;
}

double footprint_radius(const ObjectSpec& o) {
  return o.shape == Shape::cylinder ? o.size.x() / 2 : std::hypot(o.size.x(), o.size.y()) / 2;
}

ObjectSpec random_object(Rng& rng, std::uint32_t label, double min_xy, double max_xy, double min_z, double max_z) {
  ObjectSpec o;
  o.label = label;
  o.shape = rng.chance(0.65) ? Shape::box : Shape::cylinder;
  if (o.shape == Shape::box) {
    o.size = Eigen::Vector3d(rng.uniform(min_xy, max_xy), rng.uniform(min_xy, max_xy), rng.uniform(min_z, max_z));
  } else {
    const double d = rng.uniform(std::max(min_xy, 0.04), max_xy);
    o.size = Eigen::Vector3d(d, d, rng.uniform(min_z, max_z));
  }
  o.colour = hue_colour(rng.uniform(), rng.uniform(0.6, 1.0));
  return o;
}

ObjectSpec random_box(Rng& rng, std::uint32_t label, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  ObjectSpec o;
  o.label = label;
  o.shape = Shape::box;
  o.size = Eigen::Vector3d(rng.uniform(lo.x(), hi.x()), rng.uniform(lo.y(), hi.y()), rng.uniform(lo.z(), hi.z()));
  o.colour = hue_colour(rng.uniform(), rng.uniform(0.6, 1.0));
  return o;
}

// Places `o` on the table away from every object placed so far (footprints
// ≥ `gap` apart) and outside the `keep_out` discs; rejection sampling.
struct Disc {
  Eigen::Vector2d centre;
  double radius;
};
Eigen::Vector2d place(Rng& rng, const ObjectSpec& o, const std::vector<Disc>& taken, double gap, double x0, double x1,
                      double y0, double y1) {
  const double r = footprint_radius(o);
  for (int attempt = 0; attempt < 2000; ++attempt) {
    const Eigen::Vector2d c(rng.uniform(x0 + r, x1 - r), rng.uniform(y0 + r, y1 - r));
    bool ok = true;
    for (const auto& d : taken) ok = ok && (c - d.centre).norm() >= d.radius + r + gap;
    if (ok) return c;
  }
  throw std::invalid_argument("finst::sim::Scenario: cannot place that many objects on the table; use fewer objects");
}

Eigen::Vector3d finger_direction(double yaw) { return yaw_rotation(yaw) * Eigen::Vector3d(-1, 0, 0); }

// Where objects stand on the table, and where the hand enters.
constexpr double kX0 = -0.24, kX1 = 0.24, kY0 = -0.12, kY1 = 0.24;
constexpr double kEntryX = 0.85;

// A scenario's script as it is written: the objects placed and the hand's
// keys, into the Scenario's members.
struct Script {
  const ScenarioConfig& config;
  Rng& rng;
  double F;  // the last frame
  std::vector<ObjectSpec>& objects;
  std::vector<ObjectPose>& initial;
  std::vector<ObjectPose>& drift;
  std::vector<Scenario::HandKey>& keys;
  std::vector<Scenario::Carry>& carries;
  const Camera& camera;
  std::vector<Disc> taken;

  void add(ObjectSpec o, const Eigen::Vector2d& c, double yaw, const std::string& role) {
    o.role = role;
    objects.push_back(o);
    initial.push_back({Eigen::Vector3d(c.x(), c.y(), 0), yaw});
    taken.push_back({c, footprint_radius(o)});
  }
  std::uint32_t label() const { return static_cast<std::uint32_t>(objects.size() + 1); }
  void key(double frac, const Eigen::Vector3d& palm, double yaw, double grip, double point, double w) {
    keys.push_back({frac * F, palm, yaw, grip, point, w});
  }
};

void script_stacking(Script& s) {
  double tallest = 0;
  // B is the base; A is grasped, lifted onto B and let go: they touch from
  // then on, so location-only clustering merges them.
  ObjectSpec b = random_box(s.rng, s.label(), {0.07, 0.07, 0.04}, {0.12, 0.12, 0.09});
  s.add(b, place(s.rng, b, s.taken, 0.08, kX0, kX1, kY0, kY1), s.rng.uniform(-0.4, 0.4), "base");
  ObjectSpec a = random_object(s.rng, s.label(), 0.04, 0.07, 0.04, 0.08);
  s.add(a, place(s.rng, a, s.taken, 0.08, kX0, kX1, kY0, kY1), s.rng.uniform(-0.3, 0.3), "carried");
  for (int i = 2; i < s.config.objects; ++i) {
    ObjectSpec o = random_object(s.rng, s.label(), 0.03, 0.10, 0.03, 0.12);
    s.add(o, place(s.rng, o, s.taken, 0.06, kX0, kX1, kY0, kY1), s.rng.uniform(-kPi, kPi), "bystander");
  }
  for (const auto& o : s.objects) tallest = std::max(tallest, o.size.z());
  const ObjectPose pa = s.initial[1], pb = s.initial[0];
  const double ha = a.size.z(), hb = b.size.z();
  const double wa = half_extent_along(a, pa.yaw, finger_direction(0));
  const double turn = s.rng.uniform(-0.45, 0.45);
  const Eigen::Vector3d over_a(pa.base.x(), pa.base.y(), ha + 0.03);
  const Eigen::Vector2d offset(s.rng.uniform(-0.15, 0.15) * b.size.x(), s.rng.uniform(-0.15, 0.15) * b.size.y());
  const Eigen::Vector3d over_b(pb.base.x() + offset.x(), pb.base.y() + offset.y(), hb + ha + 0.03);
  const double lift = tallest + 0.07 + ha + 0.03;
  s.key(0.00, {kEntryX, pa.base.y(), 0.30}, 0, 0, 0, wa);
  s.key(0.08, {kEntryX, pa.base.y(), 0.30}, 0, 0, 0, wa);
  s.key(0.28, over_a + 0.12 * kUp, 0, 0, 0, wa);
  s.key(0.34, over_a, 0, 0.3, 0, wa);
  s.key(0.40, over_a, 0, 1, 0, wa);
  s.key(0.47, {over_a.x(), over_a.y(), lift}, 0, 1, 0, wa);
  s.key(0.54, {over_b.x(), over_b.y(), lift}, turn, 1, 0, wa);
  s.key(0.60, over_b, turn, 1, 0, wa);
  s.key(0.66, over_b, turn, 0, 0, wa);
  s.key(0.72, over_b + 0.12 * kUp, turn, 0, 0, wa);
  s.key(0.88, {kEntryX, pb.base.y(), 0.30}, 0, 0, 0, wa);
  s.key(1.00, {kEntryX, pb.base.y(), 0.30}, 0, 0, 0, wa);
  s.carries.push_back({1, 0.40 * s.F, 0.60 * s.F});
}

void script_unstacking(Script& s) {
  double tallest = 0;
  // A pile of three (A at the bottom, B, C on top), taken apart one by one.
  ObjectSpec pa = random_box(s.rng, s.label(), {0.09, 0.09, 0.03}, {0.12, 0.12, 0.06});
  const Eigen::Vector2d pile = place(s.rng, pa, s.taken, 0.10, -0.08, 0.08, -0.02, 0.14);
  const double yaw = s.rng.uniform(-0.3, 0.3);
  s.add(pa, pile, yaw, "pile");
  ObjectSpec pb = random_box(s.rng, s.label(), {0.06, 0.06, 0.03}, {0.09, 0.09, 0.06});
  s.objects.push_back(pb), s.objects.back().role = "pile";
  ObjectSpec pc = random_object(s.rng, s.label(), 0.04, 0.065, 0.03, 0.06);
  s.objects.push_back(pc), s.objects.back().role = "pile";
  s.initial.push_back({Eigen::Vector3d(pile.x(), pile.y(), pa.size.z()), yaw + s.rng.uniform(-0.2, 0.2)});
  s.initial.push_back({Eigen::Vector3d(pile.x(), pile.y(), pa.size.z() + pb.size.z()), yaw + s.rng.uniform(-0.2, 0.2)});
  // Where the two will be put down, then the bystanders.
  std::vector<Eigen::Vector2d> spots;
  for (const ObjectSpec* o : {&pc, &pb}) {
    spots.push_back(place(s.rng, *o, s.taken, 0.07, kX0, kX1, kY0, kY1));
    s.taken.push_back({spots.back(), footprint_radius(*o)});
  }
  for (int i = 3; i < s.config.objects; ++i) {
    ObjectSpec o = random_object(s.rng, s.label(), 0.03, 0.10, 0.03, 0.12);
    s.add(o, place(s.rng, o, s.taken, 0.06, kX0, kX1, kY0, kY1), s.rng.uniform(-kPi, kPi), "bystander");
  }
  const double pile_top = pa.size.z() + pb.size.z() + pc.size.z();
  for (const auto& o : s.objects) tallest = std::max(tallest, o.size.z());
  const double clear = std::max(pile_top, tallest) + 0.07;
  s.key(0.00, {kEntryX, pile.y(), 0.32}, 0, 0, 0, 0.03);
  s.key(0.04, {kEntryX, pile.y(), 0.32}, 0, 0, 0, 0.03);
  double t = 0.04;
  for (int cycle = 0; cycle < 2; ++cycle) {
    const std::size_t obj = cycle == 0 ? 2 : 1;
    const ObjectSpec& o = s.objects[obj];
    const ObjectPose start = s.initial[obj];
    const double w = half_extent_along(o, start.yaw, finger_direction(0));
    const double top = start.base.z() + o.size.z();
    const Eigen::Vector3d grasp(start.base.x(), start.base.y(), top + 0.03);
    const Eigen::Vector3d drop(spots[static_cast<std::size_t>(cycle)].x(), spots[static_cast<std::size_t>(cycle)].y(),
                               o.size.z() + 0.03);
    const double span = 0.43;
    const auto at = [&](double f) { return t + f * span; };
    s.key(at(0.22), grasp + 0.10 * kUp, 0, 0, 0, w);
    s.key(at(0.32), grasp, 0, 0.3, 0, w);
    s.key(at(0.42), grasp, 0, 1, 0, w);
    s.key(at(0.52), {grasp.x(), grasp.y(), clear + o.size.z() + 0.03}, 0, 1, 0, w);
    s.key(at(0.70), {drop.x(), drop.y(), clear + o.size.z() + 0.03}, 0, 1, 0, w);
    s.key(at(0.80), drop, 0, 1, 0, w);
    s.key(at(0.88), drop, 0, 0, 0, w);
    s.key(at(0.97), drop + 0.12 * kUp, 0, 0, 0, w);
    s.carries.push_back({obj, at(0.42) * s.F, at(0.80) * s.F});
    t = at(1.0);
  }
  s.key(0.97, {kEntryX, pile.y(), 0.32}, 0, 0, 0, 0.03);
  s.key(1.00, {kEntryX, pile.y(), 0.32}, 0, 0, 0, 0.03);
}

void script_apart(Script& s) {
  // Objects slide 4–8 cm and turn up to 0.5 rad over the sequence, in
  // directions drawn so that their footprints stay ≥ 6 cm apart at every
  // moment; the hand stays out of view.
  for (int attempt = 0;; ++attempt) {
    if (attempt == 200) throw std::invalid_argument("finst::sim::Scenario: cannot keep that many objects apart; use fewer");
    s.objects.clear(), s.initial.clear(), s.drift.clear(), s.taken.clear();
    bool ok = true;
    for (int i = 0; i < s.config.objects && ok; ++i) {
      ObjectSpec o = random_object(s.rng, s.label(), 0.04, 0.09, 0.03, 0.08);
      try {
        s.add(o, place(s.rng, o, s.taken, 0.10, kX0, kX1, kY0, kY1), s.rng.uniform(-kPi, kPi), "sliding");
      } catch (const std::invalid_argument&) {
        ok = false;  // no room left: draw the whole set again
        break;
      }
      const double dir = s.rng.uniform(-kPi, kPi), len = s.rng.uniform(0.04, 0.08);
      s.drift.push_back({Eigen::Vector3d(len * std::cos(dir), len * std::sin(dir), 0), s.rng.uniform(-0.5, 0.5)});
    }
    for (int step = 0; step <= 20 && ok; ++step)
      for (std::size_t a = 0; a < s.objects.size() && ok; ++a)
        for (std::size_t b = a + 1; b < s.objects.size() && ok; ++b) {
          const Eigen::Vector3d pa = s.initial[a].base + step / 20.0 * s.drift[a].base;
          const Eigen::Vector3d pb = s.initial[b].base + step / 20.0 * s.drift[b].base;
          ok = (pa - pb).head<2>().norm() >= footprint_radius(s.objects[a]) + footprint_radius(s.objects[b]) + 0.06 &&
               pa.x() > kX0 && pa.x() < kX1 && pa.y() > kY0 && pa.y() < kY1;
        }
    if (ok) break;
  }
  s.key(0.0, {kEntryX + 0.5, 0, 0.4}, 0, 0, 0, 0.03);
  s.key(1.0, {kEntryX + 0.5, 0, 0.4}, 0, 0, 0, 0.03);
}

void script_occluding(Script& s) {
  // The hand passes over the objects: it hovers over a small one, hiding it
  // completely, then lays a finger across a long one, cutting it in two.
  ObjectSpec lng = random_box(s.rng, s.label(), {0.055, 0.105, 0.04}, {0.07, 0.12, 0.06});
  const Eigen::Vector2d lc = place(s.rng, lng, s.taken, 0.08, -0.20, 0.08, kY0, kY1);
  s.add(lng, lc, s.rng.uniform(-0.08, 0.08), "split");
  // Keep the finger's and palm's corridor beside the long box clear.
  s.taken.push_back({lc + Eigen::Vector2d(0.12, 0), 0.08});
  ObjectSpec small = random_box(s.rng, s.label(), {0.03, 0.03, 0.03}, {0.045, 0.045, 0.045});
  s.add(small, place(s.rng, small, s.taken, 0.08, kX0, kX1, kY0, kY1), s.rng.uniform(-kPi, kPi), "hidden");
  for (int i = 2; i < s.config.objects; ++i) {
    ObjectSpec o = random_object(s.rng, s.label(), 0.03, 0.10, 0.03, 0.10);
    s.add(o, place(s.rng, o, s.taken, 0.06, kX0, kX1, kY0, kY1), s.rng.uniform(-kPi, kPi), "bystander");
  }
  const Eigen::Vector3d eye = s.camera.pose.translation();
  // A point at height z on the ray from the eye to `target`.
  const auto on_ray = [&](const Eigen::Vector3d& target, double z) {
    const double s = (eye.z() - z) / (eye.z() - target.z());
    return Eigen::Vector3d(eye + s * (target - eye));
  };
  const ObjectPose ps = s.initial[1];
  const double hover_z = 0.17;
  // The palm and spread fingers cover about 0.035 m ahead of the palm centre.
  const Eigen::Vector3d hide =
      on_ray(ps.base + 0.5 * small.size.z() * kUp, hover_z) - 0.035 * finger_direction(0);
  const ObjectPose pl = s.initial[0];
  const double finger_z = lng.size.z() + 0.05;
  const Eigen::Vector3d cross = on_ray(pl.base + lng.size.z() * kUp, finger_z);
  // Index finger (from 0.03 to 0.115 ahead of the palm) centred over the box.
  const Eigen::Vector3d point_palm = cross - 0.0725 * finger_direction(0) - Eigen::Vector3d(0, 0.009, 0);
  const double jitter = 0.003;
  s.key(0.00, {kEntryX, hide.y(), 0.30}, 0, 0, 0, 0.03);
  s.key(0.08, {kEntryX, hide.y(), 0.30}, 0, 0, 0, 0.03);
  s.key(0.28, hide, 0, 0, 0, 0.03);
  s.key(0.35, hide + Eigen::Vector3d(jitter, -jitter, 0), 0, 0, 0, 0.03);
  s.key(0.42, hide, 0, 0, 0, 0.03);
  s.key(0.50, point_palm + 0.05 * kUp, 0, 0, 1, 0.03);
  s.key(0.54, point_palm, 0, 0, 1, 0.03);
  s.key(0.60, point_palm + Eigen::Vector3d(0, jitter, 0), 0, 0, 1, 0.03);
  s.key(0.67, point_palm, 0, 0, 1, 0.03);
  s.key(0.72, point_palm + 0.10 * kUp, 0, 0, 0, 0.03);
  s.key(0.88, {kEntryX, point_palm.y(), 0.30}, 0, 0, 0, 0.03);
  s.key(1.00, {kEntryX, point_palm.y(), 0.30}, 0, 0, 0, 0.03);
}

}  // namespace

ScenarioKind parse_scenario_kind(const std::string& name) {
  if (name == "stacking") return ScenarioKind::stacking;
  if (name == "unstacking") return ScenarioKind::unstacking;
  if (name == "occluding") return ScenarioKind::occluding;
  if (name == "apart") return ScenarioKind::apart;
  throw std::invalid_argument("unknown scenario '" + name + "' (stacking, unstacking, occluding or apart)");
}

const char* to_string(ScenarioKind kind) {
  switch (kind) {
    case ScenarioKind::stacking: return "stacking";
    case ScenarioKind::unstacking: return "unstacking";
    case ScenarioKind::occluding: return "occluding";
    case ScenarioKind::apart: return "apart";
  }
  return "?";
}

Scenario::Scenario(const ScenarioConfig& config) : config_(config) {
  if (config.frames < 30 || config.frames > 100000)
    throw std::invalid_argument("finst::sim::Scenario: frames must be in [30, 100000]");
  if (!(config.frame_rate > 0) || !std::isfinite(config.frame_rate))
    throw std::invalid_argument("finst::sim::Scenario: frame_rate must be > 0");
  if (config.objects < min_objects(config.kind) || config.objects > 8)
    throw std::invalid_argument(std::string("finst::sim::Scenario: the ") + to_string(config.kind) + " scenario needs " +
                                std::to_string(min_objects(config.kind)) + " to 8 objects");
  camera_ = Camera::looking_at(Eigen::Vector3d(0, -0.5, 0.9), kLookAt);
  Rng rng(config.seed * 0x2545f4914f6cdd1dull + static_cast<std::uint64_t>(config.kind) + 1);
  Script script{config, rng, static_cast<double>(config.frames - 1), objects_, initial_, drift_, keys_, carries_, camera_, {}};
  switch (config.kind) {
    case ScenarioKind::stacking: script_stacking(script); break;
    case ScenarioKind::unstacking: script_unstacking(script); break;
    case ScenarioKind::apart: script_apart(script); break;
    default: script_occluding(script); break;
  }
}

Scenario::HandKey Scenario::hand_at(double frame) const {
  if (frame <= keys_.front().frame) return keys_.front();
  if (frame >= keys_.back().frame) return keys_.back();
  std::size_t i = 1;
  while (keys_[i].frame < frame) ++i;
  const HandKey& k0 = keys_[i - 1];
  const HandKey& k1 = keys_[i];
  const double s = smoothstep((frame - k0.frame) / std::max(k1.frame - k0.frame, 1e-9));
  HandKey k;
  k.frame = frame;
  k.palm = k0.palm + s * (k1.palm - k0.palm);
  k.yaw = k0.yaw + s * (k1.yaw - k0.yaw);
  k.grip = k0.grip + s * (k1.grip - k0.grip);
  k.point = k0.point + s * (k1.point - k0.point);
  k.half_width = k0.half_width + s * (k1.half_width - k0.half_width);
  return k;
}

ObjectPose Scenario::pose_at(std::size_t object, int frame) const {
  ObjectPose pose = initial_.at(object);
  if (!drift_.empty()) {
    const double s = static_cast<double>(frame) / std::max(config_.frames - 1, 1);
    pose.base += s * drift_[object].base;
    pose.yaw += s * drift_[object].yaw;
  }
  for (const Carry& c : carries_) {
    if (c.object != object || frame <= c.start) continue;
    const HandKey grab = hand_at(c.start);
    const Eigen::Vector3d offset = yaw_rotation(-grab.yaw) * (pose.base - grab.palm);
    const double yaw_offset = pose.yaw - grab.yaw;
    const HandKey now = hand_at(std::min<double>(frame, c.end));
    pose.base = now.palm + yaw_rotation(now.yaw) * offset;
    pose.yaw = now.yaw + yaw_offset;
  }
  return pose;
}

std::vector<Primitive> Scenario::hand_primitives(const HandKey& k) const {
  const std::uint32_t id = hand_label();
  const Eigen::Vector3d f = finger_direction(k.yaw);
  const Eigen::Vector3d s = kUp.cross(f);
  const Eigen::Vector3d& p = k.palm;
  std::vector<Primitive> out;
  out.push_back(Primitive::capsule(p - 0.025 * s, p + 0.025 * s, 0.03, id, kSkin));
  const Eigen::Vector3d wrist = p - 0.045 * f + 0.01 * kUp;
  out.push_back(Primitive::capsule(wrist, wrist - 0.26 * f + 0.10 * kUp, 0.03, id, kSkin));
  const double side[4] = {-0.027, -0.009, 0.009, 0.027};
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d base_flat = p + 0.03 * f + side[i] * s;
    const Eigen::Vector3d base_grasp = p + (k.half_width + 0.0105) * f + side[i] * s;
    const Eigen::Vector3d dir_flat = 0.075 * f - 0.005 * kUp;
    const Eigen::Vector3d dir_grasp = -0.065 * kUp;
    const Eigen::Vector3d dir_point = i == 1 ? Eigen::Vector3d(0.085 * f) : Eigen::Vector3d(0.018 * f - 0.012 * kUp);
    const Eigen::Vector3d base = base_flat + k.grip * (base_grasp - base_flat);
    Eigen::Vector3d dir = dir_flat + k.grip * (dir_grasp - dir_flat);
    dir += k.point * (dir_point - dir);
    out.push_back(Primitive::capsule(base, base + dir, 0.0085, id, kSkin));
  }
  const Eigen::Vector3d thumb_flat = p + 0.04 * s - 0.01 * f;
  const Eigen::Vector3d thumb_grasp = p - (k.half_width + 0.011) * f;
  const Eigen::Vector3d thumb_dir_flat = 0.035 * f + 0.025 * s;
  const Eigen::Vector3d thumb_dir_grasp = -0.055 * kUp;
  const Eigen::Vector3d thumb = thumb_flat + k.grip * (thumb_grasp - thumb_flat);
  const Eigen::Vector3d thumb_dir = thumb_dir_flat + k.grip * (thumb_dir_grasp - thumb_dir_flat);
  out.push_back(Primitive::capsule(thumb, thumb + thumb_dir, 0.01, id, kSkin));
  return out;
}

Scene Scenario::scene_at(int frame) const {
  Scene scene = base_scene_;
  for (std::size_t i = 0; i < objects_.size(); ++i) {
    const ObjectSpec& o = objects_[i];
    const ObjectPose pose = pose_at(i, frame);
    const Eigen::Matrix3d r = yaw_rotation(pose.yaw);
    const Eigen::Vector3d centre = pose.base + 0.5 * o.size.z() * kUp;
    if (o.shape == Shape::box)
      scene.primitives.push_back(Primitive::box(centre, r, o.size, o.label, o.colour));
    else
      scene.primitives.push_back(Primitive::cylinder(centre, r, o.size.x() / 2, o.size.z(), o.label, o.colour));
  }
  for (auto& p : hand_primitives(hand_at(frame))) scene.primitives.push_back(std::move(p));
  return scene;
}

void Scenario::render_frame(int frame, Renderer& renderer, pcl::PointCloud<pcl::PointXYZRGBL>& out) const {
  DepthNoise noise;
  noise.enabled = config_.noise;
  Rng rng(config_.seed * 0x9e3779b97f4a7c15ull ^ (static_cast<std::uint64_t>(frame) + 1) * 0xd1b54a32d192ed03ull);
  renderer.render(scene_at(frame), camera_, noise, rng, out);
  // The truth of a point outside the workspace is none, as the crop sees it.
  Workspace ws;
  ws.centre = workspace_centre().cast<float>();
  ws.radius = static_cast<float>(kWorkspaceRadius);
  std::vector<char> inside(out.size(), 0);
  for (const int i : crop_to_workspace(out, ws)) inside[static_cast<std::size_t>(i)] = 1;
  for (std::size_t i = 0; i < out.size(); ++i)
    if (!inside[i]) out[i].label = 0;
}

Eigen::Vector3d Scenario::workspace_centre() const { return camera_.pose.inverse() * kLookAt; }

pcl::PointCloud<pcl::PointXYZRGBL> Scenario::render_frame(int frame) const {
  Renderer renderer;
  pcl::PointCloud<pcl::PointXYZRGBL> out;
  render_frame(frame, renderer, out);
  return out;
}

}  // namespace finst::sim
