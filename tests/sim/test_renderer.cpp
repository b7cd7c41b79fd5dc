// The camera: deterministic images (hash), the object and the fixture are visible, PNG output.
#include <cstdint>
#include <cstdlib>
#include <cstdio>
#include <fstream>

#include <gtest/gtest.h>

#include "sim/plant.hpp"
#include "sim/png_writer.hpp"
#include "sim/renderer.hpp"
#include "sim/triangle_mesh.hpp"

namespace gpsplace::sim {
namespace {

uint64_t fnv1a(const std::vector<uint8_t>& bytes) {
  uint64_t h = 1469598103934665603ull;
  for (uint8_t b : bytes) {
    h ^= b;
    h *= 1099511628211ull;
  }
  return h;
}

// Pixels whose colour is exactly one of the shades a flat-shaded colour can take (any shade
// factor in [0.35, 1]), i.e. that show a surface of that colour.
int count_pixels_of(const Image& image, const Colour& c) {
  int count = 0;
  for (size_t i = 0; i + 2 < image.rgb.size(); i += 3) {
    const double r = image.rgb[i], g = image.rgb[i + 1], b = image.rgb[i + 2];
    const double s = (r + g + b) / (255.0 * (c.r + c.g + c.b));
    if (s < 0.3 || s > 1.05) continue;
    if (std::abs(r - 255.0 * c.r * s) < 3.0 && std::abs(g - 255.0 * c.g * s) < 3.0 &&
        std::abs(b - 255.0 * c.b * s) < 3.0) {
      ++count;
    }
  }
  return count;
}

TEST(Renderer, ImagesAreDeterministic) {
  Plant a(PlantConfig{}, make_default_task_config(TaskKind::kPeg));
  Plant b(PlantConfig{}, make_default_task_config(TaskKind::kPeg));
  a.reset(1, 3);
  b.reset(1, 3);
  Image ia, ib, ia2;
  a.render(ia);
  b.render(ib);
  a.render(ia2);
  ASSERT_EQ(ia.width, 200);
  ASSERT_EQ(ia.height, 200);
  ASSERT_EQ(ia.rgb.size(), 200u * 200u * 3u);
  EXPECT_EQ(fnv1a(ia.rgb), fnv1a(ib.rgb));
  EXPECT_EQ(fnv1a(ia.rgb), fnv1a(ia2.rgb));
  a.reset(2, 3);
  Image other;
  a.render(other);
  EXPECT_NE(fnv1a(ia.rgb), fnv1a(other.rgb));  // the block moved
}

TEST(Renderer, RenderAtTheCurrentJointsShowsTheSameScene) {
  Plant plant(PlantConfig{}, make_default_task_config(TaskKind::kPeg));
  plant.reset(0, 2);
  Eigen::VectorXd cmd = plant.start_pose();
  cmd[0] += 0.05;
  plant.step(cmd);
  Image physics, kinematic;
  plant.render(physics);
  plant.render_at(plant.observe().q, kinematic);
  ASSERT_EQ(physics.rgb.size(), kinematic.rgb.size());
  // Forward kinematics and ODE's bodies agree to ~1e-6 m; what differs is where two of the
  // arm's shapes are coplanar and the nearer one flips (measured: 112 of 40 000 pixels, all in
  // one 26 x 10 patch at the shoulder).
  const auto differing_pixels = [](const Image& a, const Image& b) {
    size_t count = 0;
    for (size_t i = 0; i + 2 < a.rgb.size(); i += 3) {
      count += a.rgb[i] != b.rgb[i] || a.rgb[i + 1] != b.rgb[i + 1] || a.rgb[i + 2] != b.rgb[i + 2];
    }
    return count;
  };
  const size_t pixels = physics.rgb.size() / 3;
  EXPECT_LT(differing_pixels(physics, kinematic), pixels / 200);
  // Another pose moves the arm and the peg in the image; the fixture stays.
  Eigen::VectorXd q = plant.observe().q;
  q[0] += 0.1;
  Image moved;
  plant.render_at(q, moved);
  EXPECT_GT(differing_pixels(physics, moved), pixels / 50);
  const Colour fixture = plant.task().fixture(plant.condition(0))[0].colour;
  EXPECT_GT(count_pixels_of(moved, fixture), 100);
  EXPECT_THROW(plant.render_at(q.head(2), moved), std::invalid_argument);
}

TEST(Renderer, ObjectAndFixtureAreVisibleInEveryTask) {
  for (TaskKind kind : {TaskKind::kPeg, TaskKind::kBook, TaskKind::kHanger}) {
    Plant plant(PlantConfig{}, make_default_task_config(kind));
    for (int c = 0; c < plant.num_conditions(); ++c) {
      plant.reset(c, 0);
      Image image;
      plant.render(image);
      const Colour object = plant.task().object_parts()[0].colour;
      const Colour fixture = plant.task().fixture(plant.condition(c))[0].colour;
      EXPECT_GT(count_pixels_of(image, object), 30) << task_name(kind) << " condition " << c;
      EXPECT_GT(count_pixels_of(image, fixture), 100) << task_name(kind) << " condition " << c;
    }
  }
}

TEST(Renderer, ProjectsTheTargetsInsideTheImage) {
  TaskConfig cnn = make_default_task_config(TaskKind::kPeg);
  cnn.layout = TargetLayout::kCnnSquare;
  Plant square(PlantConfig{}, cnn);
  EXPECT_EQ(square.num_conditions(), 4);
  // Render with a known camera and check a bright test sphere at the target lands where
  // project() says.
  CameraConfig cc;
  cc.look_at = Eigen::Vector3d(-0.7, -0.16, 0.2);
  const Camera cam = make_camera(cc, Eigen::Vector3d::Zero());
  Eigen::Isometry3d at = Eigen::Isometry3d::Identity();
  at.translation() = Eigen::Vector3d(-0.65, -0.10, 0.25);
  Image image;
  render_scene(cam, {{make_sphere(0.02, at), Colour{1.0, 1.0, 0.0}}}, &image);
  double u = 0, v = 0;
  ASSERT_TRUE(project(cam, at.translation(), &u, &v));
  ASSERT_GT(u, 0); ASSERT_LT(u, 200); ASSERT_GT(v, 0); ASSERT_LT(v, 200);
  const size_t i = 3 * (static_cast<size_t>(v) * 200 + static_cast<size_t>(u));
  EXPECT_GT(image.rgb[i], 80);    // yellow-ish: red and green high, blue zero
  EXPECT_GT(image.rgb[i + 1], 80);
  EXPECT_EQ(image.rgb[i + 2], 0);
  EXPECT_GT(count_pixels_of(image, Colour{1.0, 1.0, 0.0}), 20);
}

// Supersampling s: each pixel is the rounded mean of the s × s pixels of the same camera at s
// times the resolution, and the image of a box moving by a fraction of a pixel moves by a
// fraction too (at one sample per pixel it moves in whole-pixel jumps).
Camera small_camera(int supersampling) {
  CameraConfig cc;
  cc.width = 32;
  cc.height = 24;
  cc.fx = cc.fy = 40.0;
  cc.cx = 16.0;
  cc.cy = 12.0;
  cc.position = Eigen::Vector3d(0.0, 0.0, 1.0);
  cc.look_at = Eigen::Vector3d::Zero();
  cc.up = Eigen::Vector3d(0.0, 1.0, 0.0);
  cc.supersampling = supersampling;
  return make_camera(cc, Eigen::Vector3d::Zero());
}

std::vector<ColouredShape> white_box_at(double x) {
  Eigen::Isometry3d at = Eigen::Isometry3d::Identity();
  at.translation() = Eigen::Vector3d(x, 0.0, 0.0);
  return {{make_box(Eigen::Vector3d(0.2, 0.2, 0.01), at), Colour{1.0, 1.0, 1.0}}};
}

// Column of the red channel's centroid above the background (pixels).
double red_centroid_u(const Image& image) {
  double sum = 0.0, weighted = 0.0;
  for (int j = 0; j < image.height; ++j) {
    for (int i = 0; i < image.width; ++i) {
      const double r = image.rgb[3 * (static_cast<size_t>(j) * image.width + i)] - 40.0;
      sum += r;
      weighted += r * (i + 0.5);
    }
  }
  return weighted / sum;
}

TEST(Renderer, SupersamplingAveragesTheFineImage) {
  for (int s : {2, 3, 4}) {
    Camera fine = small_camera(1);
    fine.width *= s;
    fine.height *= s;
    fine.fx *= s;
    fine.fy *= s;
    fine.cx *= s;
    fine.cy *= s;
    Image reference, image;
    render_scene(fine, white_box_at(0.013), &reference);
    render_scene(small_camera(s), white_box_at(0.013), &image);
    ASSERT_EQ(image.width, 32);
    ASSERT_EQ(image.height, 24);
    ASSERT_EQ(image.rgb.size(), 32u * 24u * 3u);
    for (int j = 0; j < 24; ++j) {
      for (int i = 0; i < 32; ++i) {
        for (int c = 0; c < 3; ++c) {
          unsigned sum = 0;
          for (int b = 0; b < s; ++b) {
            for (int a = 0; a < s; ++a) {
              sum += reference.rgb[3 * (static_cast<size_t>(j * s + b) * fine.width + (i * s + a)) + c];
            }
          }
          const unsigned n = static_cast<unsigned>(s * s);
          ASSERT_EQ(image.rgb[3 * (static_cast<size_t>(j) * 32 + i) + c], (sum + n / 2) / n)
              << "s " << s << " pixel " << i << "," << j << " channel " << c;
        }
      }
    }
  }
}

TEST(Renderer, SupersampledImagesFollowSubPixelMotion) {
  // 40 px/m at 1 m: a 2.5 mm step is a tenth of a pixel.
  double previous_aliased = 0.0, previous_smooth = 0.0;
  int aliased_changes = 0;
  for (int k = 0; k <= 10; ++k) {
    const double x = 0.0025 * k;
    Image aliased, smooth;
    render_scene(small_camera(1), white_box_at(x), &aliased);
    render_scene(small_camera(8), white_box_at(x), &smooth);
    const double ua = red_centroid_u(aliased), us = red_centroid_u(smooth);
    // The box's centre is at u = 16 + 40 x; the supersampled centroid tracks it within 1/16 px.
    EXPECT_NEAR(us, 16.0 + 40.0 * x, 1.0 / 16.0) << "x " << x;
    if (k > 0) {
      EXPECT_GT(us, previous_smooth) << "x " << x;  // every tenth of a pixel shows
      if (ua != previous_aliased) ++aliased_changes;
    }
    previous_aliased = ua;
    previous_smooth = us;
  }
  EXPECT_LE(aliased_changes, 2);  // one sample a pixel: the edges cross a pixel centre once over the pixel
}

TEST(Renderer, CircleDirectionsAreUnitAndEvenlySpaced) {
  double c[kCircleSegments], s[kCircleSegments];
  circle_directions(c, s);
  for (int k = 0; k < kCircleSegments; ++k) {
    EXPECT_NEAR(c[k] * c[k] + s[k] * s[k], 1.0, 1e-15);
    EXPECT_NEAR(c[k], std::cos(k * 3.14159265358979323846 / 8.0), 1e-15);
    EXPECT_NEAR(s[k], std::sin(k * 3.14159265358979323846 / 8.0), 1e-15);
  }
}

TEST(Renderer, WritesAPng) {
  Plant plant(PlantConfig{}, make_default_task_config(TaskKind::kBook));
  Image image;
  plant.render(image);
  const std::string path = ::testing::TempDir() + "/book.png";
  std::string error;
  ASSERT_TRUE(write_png(image, path, &error)) << error;
  std::ifstream in(path, std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  EXPECT_FALSE(write_png(image, "/nonexistent/dir/x.png", &error));
  EXPECT_NE(error.find("/nonexistent/dir/x.png"), std::string::npos);
}

}  // namespace
}  // namespace gpsplace::sim
