// finst — analytic ray casting of table-top scenes with depth-camera noise.
// SPDX-License-Identifier: BSD-3-Clause
#include "finst/sim/scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace finst::sim {

Primitive Primitive::box(const Eigen::Vector3d& centre, const Eigen::Matrix3d& rotation, const Eigen::Vector3d& size,
                         std::uint32_t label, Colour colour) {
  Primitive p;
  p.shape = Shape::box;
  p.centre = centre;
  p.rotation = rotation;
  p.half = size / 2;
  p.label = label;
  p.colour = colour;
  return p;
}

Primitive Primitive::cylinder(const Eigen::Vector3d& centre, const Eigen::Matrix3d& rotation, double radius,
                              double height, std::uint32_t label, Colour colour) {
  Primitive p;
  p.shape = Shape::cylinder;
  p.centre = centre;
  p.rotation = rotation;
  p.half = Eigen::Vector3d(radius, radius, height / 2);
  p.label = label;
  p.colour = colour;
  return p;
}

Primitive Primitive::capsule(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius, std::uint32_t label,
                             Colour colour) {
  Primitive p;
  p.shape = Shape::capsule;
  p.a = a;
  p.b = b;
  p.centre = (a + b) / 2;
  p.radius = radius;
  p.label = label;
  p.colour = colour;
  return p;
}

Camera Camera::looking_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  Camera c;
  const Eigen::Vector3d forward = (target - eye).normalized();
  Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ());
  if (right.norm() < 1e-9) right = Eigen::Vector3d::UnitX();  // looking straight down
  right.normalize();
  const Eigen::Vector3d down = forward.cross(right);
  Eigen::Matrix3d r;
  r.col(0) = right;
  r.col(1) = down;
  r.col(2) = forward;
  c.pose = Eigen::Isometry3d::Identity();
  c.pose.linear() = r;
  c.pose.translation() = eye;
  return c;
}

namespace {

// Boxes and cylinders are intersected in their own frame: lo, ld are the ray's
// origin and direction there; the normal is returned in that frame too.
bool intersect_box_local(const Primitive& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& ld, double t_min,
                         double& t, Eigen::Vector3d& normal) {
  double t0 = -std::numeric_limits<double>::infinity(), t1 = std::numeric_limits<double>::infinity();
  int axis0 = -1, axis1 = -1;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(ld[k]) < 1e-15) {
      if (std::abs(lo[k]) > p.half[k]) return false;
      continue;
    }
    double a = (-p.half[k] - lo[k]) / ld[k];
    double b = (p.half[k] - lo[k]) / ld[k];
    if (a > b) std::swap(a, b);
    if (a > t0) t0 = a, axis0 = k;
    if (b < t1) t1 = b, axis1 = k;
    if (t0 > t1) return false;
  }
  int axis;
  if (t0 > t_min) {
    t = t0, axis = axis0;
  } else if (t1 > t_min) {
    t = t1, axis = axis1;
  } else {
    return false;
  }
  if (axis < 0) return false;
  normal.setZero();
  normal[axis] = (lo[axis] + t * ld[axis]) > 0 ? 1.0 : -1.0;
  return true;
}

bool intersect_cylinder_local(const Primitive& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& ld, double t_min,
                              double& t, Eigen::Vector3d& normal) {
  const double r = p.half.x(), h = p.half.z();
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector3d best_n = Eigen::Vector3d::Zero();
  // The side: (lo.x + t ld.x)² + (lo.y + t ld.y)² = r².
  const double a = ld.x() * ld.x() + ld.y() * ld.y();
  if (a > 1e-18) {
    const double b = lo.x() * ld.x() + lo.y() * ld.y();
    const double c = lo.x() * lo.x() + lo.y() * lo.y() - r * r;
    const double disc = b * b - a * c;
    if (disc >= 0) {
      const double s = std::sqrt(disc);
      for (const double cand : {(-b - s) / a, (-b + s) / a}) {
        if (cand <= t_min || cand >= best) continue;
        const Eigen::Vector3d q = lo + cand * ld;
        if (std::abs(q.z()) <= h) {
          best = cand;
          best_n = Eigen::Vector3d(q.x(), q.y(), 0).normalized();
        }
      }
    }
  }
  // The caps z = ±h.
  if (std::abs(ld.z()) > 1e-15) {
    for (const double zc : {-h, h}) {
      const double cand = (zc - lo.z()) / ld.z();
      if (cand <= t_min || cand >= best) continue;
      const Eigen::Vector3d q = lo + cand * ld;
      if (q.x() * q.x() + q.y() * q.y() <= r * r) {
        best = cand;
        best_n = Eigen::Vector3d(0, 0, zc > 0 ? 1 : -1);
      }
    }
  }
  if (!std::isfinite(best)) return false;
  t = best;
  normal = best_n;
  return true;
}

bool intersect_sphere(const Eigen::Vector3d& c, double r, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                      double t_min, double& t) {
  const Eigen::Vector3d oc = o - c;
  const double a = d.squaredNorm();
  const double b = oc.dot(d);
  const double cc = oc.squaredNorm() - r * r;
  const double disc = b * b - a * cc;
  if (disc < 0) return false;
  const double s = std::sqrt(disc);
  for (const double cand : {(-b - s) / a, (-b + s) / a})
    if (cand > t_min) {
      t = cand;
      return true;
    }
  return false;
}

bool intersect_capsule(const Primitive& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min,
                       double& t, Eigen::Vector3d& normal) {
  const Eigen::Vector3d axis = p.b - p.a;
  const double len = axis.norm();
  double best = std::numeric_limits<double>::infinity();
  if (len > 1e-12) {
    // The cylindrical part, in a frame with the axis along z.
    const Eigen::Vector3d u = axis / len;
    const Eigen::Vector3d oa = o - p.a;
    const Eigen::Vector3d dp = d - d.dot(u) * u;
    const Eigen::Vector3d op = oa - oa.dot(u) * u;
    const double a = dp.squaredNorm();
    if (a > 1e-18) {
      const double b = op.dot(dp);
      const double c = op.squaredNorm() - p.radius * p.radius;
      const double disc = b * b - a * c;
      if (disc >= 0) {
        const double s = std::sqrt(disc);
        for (const double cand : {(-b - s) / a, (-b + s) / a}) {
          if (cand <= t_min || cand >= best) continue;
          const double along = (oa + cand * d).dot(u);
          if (along >= 0 && along <= len) best = cand;
        }
      }
    }
  }
  for (const Eigen::Vector3d* c : {&p.a, &p.b}) {
    double cand;
    if (intersect_sphere(*c, p.radius, o, d, t_min, cand) && cand < best) best = cand;
  }
  if (!std::isfinite(best)) return false;
  t = best;
  const Eigen::Vector3d q = o + t * d;
  const double along = len > 1e-12 ? std::clamp((q - p.a).dot(axis) / (len * len), 0.0, 1.0) : 0.0;
  normal = (q - (p.a + along * axis)).normalized();
  return true;
}

// Conservative image rectangle of a primitive's bounding sphere; the whole
// image when the sphere reaches behind the camera.
struct Rect {
  int u0, u1, v0, v1;
};

Rect image_rect(const Primitive& p, const Camera& cam) {
  double r = p.radius;
  if (p.shape == Shape::box) r = p.half.norm();
  if (p.shape == Shape::cylinder) r = std::hypot(p.half.x(), p.half.z());
  if (p.shape == Shape::capsule) r = (p.b - p.a).norm() / 2 + p.radius;
  const Eigen::Vector3d c = cam.pose.inverse() * p.centre;
  if (c.z() - r < 0.02) return {0, cam.width - 1, 0, cam.height - 1};
  const auto span = [&](double x, double f, double centre, int size) {
    const double near = c.z() - r, far = c.z() + r;
    const double lo = std::min((x - r) / near, (x - r) / far);
    const double hi = std::max((x + r) / near, (x + r) / far);
    const int a = static_cast<int>(std::floor(centre + f * lo)) - 1;
    const int b = static_cast<int>(std::ceil(centre + f * hi)) + 1;
    return std::pair<int, int>(std::max(a, 0), std::min(b, size - 1));
  };
  const auto [u0, u1] = span(c.x(), cam.fx, cam.cx, cam.width);
  const auto [v0, v1] = span(c.y(), cam.fy, cam.cy, cam.height);
  return {u0, u1, v0, v1};
}

std::uint8_t shaded(std::uint8_t c, double shade) { return static_cast<std::uint8_t>(c * shade + 0.5); }

}  // namespace

bool intersect(const Primitive& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min, double& t,
               Eigen::Vector3d& normal) {
  if (p.shape == Shape::capsule) return intersect_capsule(p, o, d, t_min, t, normal);
  const Eigen::Vector3d lo = p.rotation.transpose() * (o - p.centre);
  const Eigen::Vector3d ld = p.rotation.transpose() * d;
  const bool hit = p.shape == Shape::box ? intersect_box_local(p, lo, ld, t_min, t, normal)
                                         : intersect_cylinder_local(p, lo, ld, t_min, t, normal);
  if (hit) normal = p.rotation * normal;
  return hit;
}

void Renderer::render(const Scene& scene, const Camera& cam, const DepthNoise& noise, Rng& rng,
                      pcl::PointCloud<pcl::PointXYZRGBL>& cloud) {
  const int w = cam.width, h = cam.height;
  const double inf = std::numeric_limits<double>::infinity();
  hits_.assign(static_cast<std::size_t>(w) * h, Hit{inf, Eigen::Vector3f::Zero(), 0, {0, 0, 0}});
  const Eigen::Matrix3d r = cam.pose.linear();
  const Eigen::Vector3d o = cam.pose.translation();
  // Rays p(t) = o + t·R·K⁻¹(u, v, 1): t is the camera depth z of the hit.
  // K⁻¹(u, v, 1) is affine in u and v, so every ray is a base plus steps.
  Eigen::Matrix3d k_inv;
  k_inv << 1 / cam.fx, 0, -cam.cx / cam.fx, 0, 1 / cam.fy, -cam.cy / cam.fy, 0, 0, 1;
  const Eigen::Matrix3d world_rays = r * k_inv;  // world direction = world_rays · (u, v, 1)

  // Table and floor: planes z = 0 (within the rectangle) and z = floor_z.
  const Table& tb = scene.table;
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const Eigen::Vector3d d = world_rays * Eigen::Vector3d(u, v, 1);
      if (d.z() >= 0) continue;
      Hit& hit = hits_[static_cast<std::size_t>(v) * w + u];
      const double t_table = -o.z() / d.z();
      const double qx = o.x() + t_table * d.x(), qy = o.y() + t_table * d.y();
      if (t_table > 0 && qx >= tb.x_min && qx <= tb.x_max && qy >= tb.y_min && qy <= tb.y_max) {
        hit = {t_table, Eigen::Vector3f::UnitZ(), 0, tb.colour};
      } else {
        const double t_floor = (tb.floor_z - o.z()) / d.z();
        if (t_floor > 0) hit = {t_floor, Eigen::Vector3f::UnitZ(), 0, tb.floor_colour};
      }
    }
  for (const auto& p : scene.primitives) {
    const Rect rect = image_rect(p, cam);
    const bool local = p.shape != Shape::capsule;
    const Eigen::Matrix3d local_rays = p.rotation.transpose() * world_rays;
    const Eigen::Vector3d lo = p.rotation.transpose() * (o - p.centre);
    for (int v = rect.v0; v <= rect.v1; ++v)
      for (int u = rect.u0; u <= rect.u1; ++u) {
        Hit& hit = hits_[static_cast<std::size_t>(v) * w + u];
        double t;
        Eigen::Vector3d n;
        const Eigen::Vector3d uv1(u, v, 1);
        bool found;
        if (local) {
          const Eigen::Vector3d ld = local_rays * uv1;
          found = p.shape == Shape::box ? intersect_box_local(p, lo, ld, 1e-6, t, n)
                                        : intersect_cylinder_local(p, lo, ld, 1e-6, t, n);
          if (found && t < hit.depth) n = p.rotation * n;
        } else {
          found = intersect_capsule(p, o, world_rays * uv1, 1e-6, t, n);
        }
        if (found && t < hit.depth) hit = {t, n.cast<float>(), p.label, p.colour};
      }
  }

  cloud.resize(hits_.size());
  cloud.width = static_cast<std::uint32_t>(w);
  cloud.height = static_cast<std::uint32_t>(h);
  cloud.is_dense = false;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const double cos_grazing = std::cos(noise.grazing_deg * 3.14159265358979323846 / 180.0);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * w + u;
      const Hit& hit = hits_[i];
      auto& pt = cloud[i];
      pt.x = pt.y = pt.z = nan;
      pt.rgba = 0xff000000u;
      pt.label = 0;
      if (!std::isfinite(hit.depth)) continue;
      const Eigen::Vector3d d = world_rays * Eigen::Vector3d(u, v, 1);
      const double cos_view = std::abs(hit.normal.cast<double>().dot(d)) / d.norm();
      double z = hit.depth;
      if (noise.enabled) {
        // Draw every random number whatever the branch, so that one pixel's
        // fate does not shift the noise of all later pixels.
        const double drop = rng.uniform();
        const double gauss = rng.normal();
        if (cos_view < cos_grazing) continue;
        bool edge = false;
        for (const auto& [du, dv] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
          const int nu = u + du, nv = v + dv;
          if (nu < 0 || nv < 0 || nu >= w || nv >= h) continue;
          const double nd = hits_[static_cast<std::size_t>(nv) * w + nu].depth;
          if (!(std::abs(nd - z) <= noise.edge_jump)) edge = true;  // also when the neighbour has no depth
        }
        if (edge && drop < noise.edge_drop) continue;
        z += (noise.sigma_at_0_4m + noise.quadratic * (z - 0.4) * (z - 0.4)) * gauss;
        const double disparity = cam.fx * noise.baseline / z;
        const double quantised = std::round(disparity / noise.disparity_step) * noise.disparity_step;
        if (quantised <= 0) continue;
        z = cam.fx * noise.baseline / quantised;
      }
      pt.x = static_cast<float>((u - cam.cx) / cam.fx * z);
      pt.y = static_cast<float>((v - cam.cy) / cam.fy * z);
      pt.z = static_cast<float>(z);
      const double shade = 0.35 + 0.65 * cos_view;
      pt.r = shaded(hit.colour[0], shade);
      pt.g = shaded(hit.colour[1], shade);
      pt.b = shaded(hit.colour[2], shade);
      pt.label = hit.label;
    }
}

pcl::PointCloud<pcl::PointXYZRGBL> render(const Scene& scene, const Camera& cam, const DepthNoise& noise, Rng& rng) {
  pcl::PointCloud<pcl::PointXYZRGBL> cloud;
  Renderer().render(scene, cam, noise, rng, cloud);
  return cloud;
}

}  // namespace finst::sim
