#include "sim/renderer.hpp"

#include <algorithm>
#include <cmath>

#include "sim/errors.hpp"
#include "sim/triangle_mesh.hpp"

namespace gpsplace::sim {
namespace {

// Light direction (towards the light) in the base frame, from above and in front of the arm.
const Eigen::Vector3d kLight = Eigen::Vector3d(-0.4, -0.5, 1.0).normalized();

uint8_t to_byte(double c) {
  const double v = std::min(1.0, std::max(0.0, c)) * 255.0 + 0.5;
  return static_cast<uint8_t>(v);
}

struct Raster {
  const Camera* cam;
  std::vector<double>* depth;  // 1/z per pixel; 0 = empty
  Image* image;

  // Rasterises one triangle whose vertices are in front of the near plane.
  void triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                const uint8_t rgb[3]) {
    const Camera& k = *cam;
    const double wa = 1.0 / a.z();
    double wb = 1.0 / b.z(), wc = 1.0 / c.z();
    const double ax = k.fx * a.x() * wa + k.cx, ay = k.fy * a.y() * wa + k.cy;
    double bx = k.fx * b.x() * wb + k.cx, by = k.fy * b.y() * wb + k.cy;
    double cx = k.fx * c.x() * wc + k.cx, cy = k.fy * c.y() * wc + k.cy;
    double area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
    if (area < 0.0) {  // order the vertices so that the edge functions are positive inside
      std::swap(bx, cx);
      std::swap(by, cy);
      std::swap(wb, wc);
      area = -area;
    }
    if (!(area > 0.0)) return;  // degenerate (edge-on)
    const double inv_area = 1.0 / area;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({ax, bx, cx}))));
    const int x1 = std::min(k.width - 1, static_cast<int>(std::floor(std::max({ax, bx, cx}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({ay, by, cy}))));
    const int y1 = std::min(k.height - 1, static_cast<int>(std::floor(std::max({ay, by, cy}))));
    if (x0 > x1 || y0 > y1) return;
    // Edge functions e_i(x, y) = (x − p)·n_i, linear in x: step by the x coefficient.
    const double e0x = -(cy - by), e0y = (cx - bx);  // edge b->c, weight of a
    const double e1x = -(ay - cy), e1y = (ax - cx);  // edge c->a, weight of b
    const double e2x = -(by - ay), e2y = (bx - ax);  // edge a->b, weight of c
    std::vector<double>& zbuf = *depth;
    for (int y = y0; y <= y1; ++y) {
      const double py = y + 0.5, px = x0 + 0.5;
      double e0 = (px - bx) * e0x + (py - by) * e0y;
      double e1 = (px - cx) * e1x + (py - cy) * e1y;
      double e2 = (px - ax) * e2x + (py - ay) * e2y;
      for (int x = x0; x <= x1; ++x, e0 += e0x, e1 += e1x, e2 += e2x) {
        if (e0 < 0.0 || e1 < 0.0 || e2 < 0.0) continue;
        const double w = (e0 * wa + e1 * wb + e2 * wc) * inv_area;
        const size_t i = static_cast<size_t>(y) * static_cast<size_t>(k.width) + static_cast<size_t>(x);
        if (w <= zbuf[i]) continue;
        zbuf[i] = w;
        uint8_t* px_out = &image->rgb[3 * i];
        px_out[0] = rgb[0];
        px_out[1] = rgb[1];
        px_out[2] = rgb[2];
      }
    }
  }

  // Clips against z = near (Sutherland–Hodgman on one plane) and fans the result.
  void clipped(const Eigen::Vector3d v[3], const uint8_t rgb[3]) {
    const double n = cam->near_clip;
    Eigen::Vector3d poly[4];
    int count = 0;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d& p = v[i];
      const Eigen::Vector3d& q = v[(i + 1) % 3];
      const bool pin = p.z() >= n, qin = q.z() >= n;
      if (pin) poly[count++] = p;
      if (pin != qin) {
        const double t = (n - p.z()) / (q.z() - p.z());
        poly[count++] = p + t * (q - p);
      }
    }
    for (int i = 1; i + 1 < count; ++i) triangle(poly[0], poly[i], poly[i + 1], rgb);
  }
};

}  // namespace

Camera make_camera(const CameraConfig& config, const Eigen::Vector3d& default_look_at) {
  Camera cam;
  cam.width = config.width;
  cam.height = config.height;
  cam.fx = config.fx;
  cam.fy = config.fy;
  cam.cx = config.cx;
  cam.cy = config.cy;
  cam.near_clip = config.near_clip;
  cam.supersampling = config.supersampling;
  const Eigen::Vector3d look_at = config.look_at.value_or(default_look_at);
  cam.position = config.position.value_or(look_at + config.default_offset);
  const Eigen::Vector3d forward = look_at - cam.position;
  if (!(forward.norm() > 1e-9)) throw ConfigError("camera: position and look_at coincide");
  const Eigen::Vector3d z = forward / std::sqrt(forward.squaredNorm());
  const Eigen::Vector3d right = z.cross(config.up);
  if (!(right.norm() > 1e-9 * config.up.norm()) || !(config.up.norm() > 0.0)) {
    throw ConfigError("camera: 'up' is zero or parallel to the viewing direction");
  }
  const Eigen::Vector3d x = right / std::sqrt(right.squaredNorm());
  const Eigen::Vector3d y = z.cross(x);
  cam.camera_from_base.row(0) = x.transpose();
  cam.camera_from_base.row(1) = y.transpose();
  cam.camera_from_base.row(2) = z.transpose();
  return cam;
}

bool project(const Camera& camera, const Eigen::Vector3d& base_point, double* u, double* v) {
  const Eigen::Vector3d p = camera.camera_from_base * (base_point - camera.position);
  if (p.z() < camera.near_clip) return false;
  *u = camera.fx * p.x() / p.z() + camera.cx;
  *v = camera.fy * p.y() / p.z() + camera.cy;
  return true;
}

namespace {

// One sample at each pixel centre: the aliased image render_scene returns for supersampling 1.
void rasterise(const Camera& camera, const std::vector<ColouredShape>& shapes, Image* out) {
  out->width = camera.width;
  out->height = camera.height;
  const size_t pixels = static_cast<size_t>(camera.width) * static_cast<size_t>(camera.height);
  out->rgb.assign(3 * pixels, 0);
  for (size_t i = 0; i < pixels; ++i) {
    out->rgb[3 * i] = 40;
    out->rgb[3 * i + 1] = 42;
    out->rgb[3 * i + 2] = 48;
  }
  thread_local std::vector<double> depth;
  thread_local std::vector<Triangle> triangles;
  depth.assign(pixels, 0.0);
  Raster raster{&camera, &depth, out};
  const Eigen::Vector3d light_cam = camera.camera_from_base * kLight;
  for (const ColouredShape& s : shapes) {
    triangles.clear();
    append_triangles(s.shape, s.colour, &triangles);
    for (const Triangle& t : triangles) {
      Eigen::Vector3d v[3];
      bool any_in_front = false;
      for (int i = 0; i < 3; ++i) {
        v[i] = camera.camera_from_base * (t.v[i] - camera.position);
        any_in_front = any_in_front || v[i].z() >= camera.near_clip;
      }
      if (!any_in_front) continue;
      const Eigen::Vector3d normal = (v[1] - v[0]).cross(v[2] - v[0]);
      if (normal.dot(v[0]) >= 0.0) continue;  // facing away from the camera
      const double length = std::sqrt(normal.squaredNorm());
      if (!(length > 0.0)) continue;
      const double diffuse = std::abs(normal.dot(light_cam)) / length;
      const double shade = 0.35 + 0.65 * diffuse;
      const uint8_t rgb[3] = {to_byte(t.colour.r * shade), to_byte(t.colour.g * shade),
                              to_byte(t.colour.b * shade)};
      raster.clipped(v, rgb);
    }
  }
}

}  // namespace

void render_scene(const Camera& camera, const std::vector<ColouredShape>& shapes, Image* out) {
  const int s = camera.supersampling;
  if (s <= 1) {
    rasterise(camera, shapes, out);
    return;
  }
  // The same pinhole at s times the resolution: pixel (i, j) of the output covers the s × s
  // fine pixels (s·i + a, s·j + b), each sampled at its own centre; the output is their mean,
  // rounded half up in integers (so it stays bit-identical everywhere).
  Camera fine = camera;
  fine.supersampling = 1;
  fine.width = camera.width * s;
  fine.height = camera.height * s;
  fine.fx = camera.fx * s;
  fine.fy = camera.fy * s;
  fine.cx = camera.cx * s;
  fine.cy = camera.cy * s;
  thread_local Image fine_image;
  rasterise(fine, shapes, &fine_image);
  out->width = camera.width;
  out->height = camera.height;
  out->rgb.assign(static_cast<size_t>(camera.width) * static_cast<size_t>(camera.height) * 3, 0);
  const unsigned count = static_cast<unsigned>(s * s);
  const size_t fine_row = static_cast<size_t>(fine.width) * 3;
  for (int j = 0; j < camera.height; ++j) {
    for (int i = 0; i < camera.width; ++i) {
      for (int c = 0; c < 3; ++c) {
        unsigned sum = 0;
        for (int b = 0; b < s; ++b) {
          const uint8_t* row = fine_image.rgb.data() + static_cast<size_t>(j * s + b) * fine_row;
          for (int a = 0; a < s; ++a) sum += row[static_cast<size_t>(i * s + a) * 3 + static_cast<size_t>(c)];
        }
        out->rgb[(static_cast<size_t>(j) * static_cast<size_t>(camera.width) + static_cast<size_t>(i)) * 3 +
                 static_cast<size_t>(c)] = static_cast<uint8_t>((sum + count / 2) / count);
      }
    }
  }
}

}  // namespace gpsplace::sim
