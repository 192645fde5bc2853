#include "tools/synth/objects.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "agronav/classes.hpp"
#include "tools/synth/noise.hpp"

namespace agronav::synth {
namespace {

constexpr double kRadPerDeg = 0.017453292519943295;
constexpr double kNearM = 0.3;  // polygons closer than this to the camera are skipped

struct Vec3 {
  double x, y, z;
};

// One filled polygon in world coordinates, drawn in order of depth.
struct Face {
  std::vector<Vec3> corners;
  cv::Scalar colour;
  std::uint8_t label;
  double depth = 0;
  int order = 0;  // ties: insertion order
};

class FaceList {
 public:
  explicit FaceList(const PinholeCamera& camera) : camera_(camera) {}

  void Add(std::vector<Vec3> corners, cv::Scalar colour, std::uint8_t label) {
    double depth = 0;
    for (const Vec3& c : corners) depth += camera_.Depth(c.x, c.y, c.z);
    faces_.push_back({std::move(corners), colour, label, depth / corners.size(), static_cast<int>(faces_.size())});
  }

  // A vertical quad facing the camera: `u` sideways (metres) and `z` heights.
  void Billboard(double x, double y, double u0, double u1, double z0, double z1, cv::Scalar colour, std::uint8_t label) {
    const double* cam = camera_.position();
    double sx = y - cam[1], sy = -(x - cam[0]);
    const double n = std::hypot(sx, sy);
    if (n < 1e-9) return;
    sx /= n;
    sy /= n;
    Add({{x + u0 * sx, y + u0 * sy, z0}, {x + u1 * sx, y + u1 * sy, z0}, {x + u1 * sx, y + u1 * sy, z1},
         {x + u0 * sx, y + u0 * sy, z1}},
        colour, label);
  }

  // A box with the given centre on the ground, size and heading; only the
  // faces turned towards the camera.
  void Box(double x, double y, double yaw_deg, double along0, double along1, double half_width, double z0, double z1,
           cv::Scalar colour, std::uint8_t label, double side_shade = 0.8) {
    const double yaw = yaw_deg * kRadPerDeg;
    const double fx = std::sin(yaw), fy = std::cos(yaw), rx = std::cos(yaw), ry = -std::sin(yaw);
    auto corner = [&](double a, double r, double z) { return Vec3{x + a * fx + r * rx, y + a * fy + r * ry, z}; };
    const double* cam = camera_.position();
    struct Side {
      double a, r;  // outward normal in (along, right)
    };
    for (const Side side : {Side{1, 0}, Side{-1, 0}, Side{0, 1}, Side{0, -1}}) {
      const double a = side.a > 0 ? along1 : side.a < 0 ? along0 : 0.5 * (along0 + along1);
      const double r = side.r * half_width;
      const Vec3 centre = corner(a, r, 0.5 * (z0 + z1));
      const double nx = side.a * fx + side.r * rx, ny = side.a * fy + side.r * ry;
      if ((cam[0] - centre.x) * nx + (cam[1] - centre.y) * ny <= 0) continue;
      // Made in one expression: assigning a brace list to an empty vector
      // draws a false -Wnonnull from GCC 12.
      std::vector<Vec3> quad =
          side.a != 0 ? std::vector<Vec3>{corner(a, -half_width, z0), corner(a, half_width, z0),
                                          corner(a, half_width, z1), corner(a, -half_width, z1)}
                      : std::vector<Vec3>{corner(along0, r, z0), corner(along1, r, z0), corner(along1, r, z1),
                                          corner(along0, r, z1)};
      Add(std::move(quad), colour * side_shade, label);
    }
    if (cam[2] > z1)
      Add({corner(along0, -half_width, z1), corner(along1, -half_width, z1), corner(along1, half_width, z1),
           corner(along0, half_width, z1)},
          colour, label);
  }

  // A vertical disc (a wheel) in the plane of the heading.
  void Disc(double x, double y, double yaw_deg, double radius, cv::Scalar colour, std::uint8_t label) {
    const double yaw = yaw_deg * kRadPerDeg;
    std::vector<Vec3> ring;
    for (int i = 0; i < 16; ++i) {
      const double t = 2 * 3.141592653589793 * i / 16;
      ring.push_back({x + radius * std::cos(t) * std::sin(yaw), y + radius * std::cos(t) * std::cos(yaw),
                      radius + radius * std::sin(t)});
    }
    Add(ring, colour, label);
  }

  void Draw(cv::Mat& image, cv::Mat& labels) {
    std::sort(faces_.begin(), faces_.end(),
              [](const Face& a, const Face& b) { return a.depth != b.depth ? a.depth > b.depth : a.order < b.order; });
    for (const Face& face : faces_) {
      std::vector<cv::Point> pixels;
      bool visible = true;
      for (const Vec3& c : face.corners) {
        if (camera_.Depth(c.x, c.y, c.z) < kNearM) {
          visible = false;
          break;
        }
        const auto p = camera_.Project(c.x, c.y, c.z);
        // Fixed point (4 fractional bits) for sub-pixel accurate edges.
        pixels.emplace_back(static_cast<int>(std::lround(p->x * 16)), static_cast<int>(std::lround(p->y * 16)));
      }
      if (!visible) continue;
      cv::fillPoly(image, std::vector<std::vector<cv::Point>>{pixels}, face.colour, cv::LINE_8, 4);
      cv::fillPoly(labels, std::vector<std::vector<cv::Point>>{pixels}, cv::Scalar(face.label), cv::LINE_8, 4);
    }
  }

 private:
  const PinholeCamera& camera_;
  std::vector<Face> faces_;
};

cv::Scalar Colour(std::uint32_t seed, int which, const std::vector<cv::Scalar>& choices) {
  return choices[static_cast<size_t>(Hash(seed, which, 77) * choices.size()) % choices.size()];
}

void AddHuman(FaceList& faces, const SceneObject& o) {
  const cv::Scalar shirt = Colour(o.colour_seed, 1, {{40, 40, 200}, {200, 120, 40}, {60, 160, 230}, {240, 240, 240}, {50, 50, 50}});
  const cv::Scalar trousers = Colour(o.colour_seed, 2, {{90, 60, 40}, {40, 40, 40}, {120, 110, 100}});
  const cv::Scalar skin = Colour(o.colour_seed, 3, {{150, 180, 225}, {90, 120, 170}, {60, 80, 120}});
  const std::uint8_t label = agroscapes::kHuman;
  faces.Billboard(o.x, o.y, -0.15, -0.02, 0.0, 0.88, trousers, label);
  faces.Billboard(o.x, o.y, 0.02, 0.15, 0.0, 0.88, trousers, label);
  faces.Billboard(o.x, o.y, -0.21, 0.21, 0.86, 1.46, shirt, label);
  faces.Billboard(o.x, o.y, -0.29, -0.21, 0.9, 1.44, shirt * 0.85, label);
  faces.Billboard(o.x, o.y, 0.21, 0.29, 0.9, 1.44, shirt * 0.85, label);
  faces.Billboard(o.x, o.y, -0.06, 0.06, 1.44, 1.52, skin, label);   // neck
  faces.Billboard(o.x, o.y, -0.11, 0.11, 1.5, 1.74, skin, label);    // head
}

void AddVehicle(FaceList& faces, const SceneObject& o) {
  const cv::Scalar body = Colour(o.colour_seed, 1, {{40, 140, 40}, {30, 30, 190}, {170, 90, 30}, {40, 170, 210}});
  const std::uint8_t label = agroscapes::kVehicle;
  const double yaw = o.yaw_deg * kRadPerDeg;
  const double fx = std::sin(yaw), fy = std::cos(yaw), rx = std::cos(yaw), ry = -std::sin(yaw);
  faces.Box(o.x, o.y, o.yaw_deg, -1.4, 1.5, 0.55, 0.55, 1.35, body, label);            // bonnet and body
  faces.Box(o.x, o.y, o.yaw_deg, -1.4, -0.2, 0.6, 1.35, 2.6, cv::Scalar(60, 50, 40), label, 0.9);  // cab glass
  for (const double side : {-1.0, 1.0}) {
    faces.Disc(o.x - 0.8 * fx + side * 0.85 * rx, o.y - 0.8 * fy + side * 0.85 * ry, o.yaw_deg, 0.75,
               cv::Scalar(25, 25, 25), label);
    faces.Disc(o.x + 0.95 * fx + side * 0.75 * rx, o.y + 0.95 * fy + side * 0.75 * ry, o.yaw_deg, 0.45,
               cv::Scalar(25, 25, 25), label);
  }
}

void AddBuilding(FaceList& faces, const SceneObject& o) {
  const cv::Scalar wall = Colour(o.colour_seed, 1, {{180, 200, 215}, {150, 150, 150}, {90, 110, 150}, {200, 200, 200}});
  const cv::Scalar roof = Colour(o.colour_seed, 2, {{40, 50, 140}, {70, 70, 70}, {60, 80, 110}});
  const std::uint8_t label = agroscapes::kBuilding;
  faces.Box(o.x, o.y, o.yaw_deg, -6, 6, 4, 0, 4.5, wall, label);
  // A pitched roof: two slopes over the long sides.
  const double yaw = o.yaw_deg * kRadPerDeg;
  const double fx = std::sin(yaw), fy = std::cos(yaw), rx = std::cos(yaw), ry = -std::sin(yaw);
  auto at = [&](double a, double r, double z) { return Vec3{o.x + a * fx + r * rx, o.y + a * fy + r * ry, z}; };
  faces.Add({at(-6.3, -4.3, 4.3), at(6.3, -4.3, 4.3), at(6.3, 0, 7.0), at(-6.3, 0, 7.0)}, roof, label);
  faces.Add({at(-6.3, 4.3, 4.3), at(6.3, 4.3, 4.3), at(6.3, 0, 7.0), at(-6.3, 0, 7.0)}, roof * 0.8, label);
  faces.Add({at(-6, -4, 4.5), at(-6, 4, 4.5), at(-6, 0, 7.0)}, wall * 0.9, label);
  faces.Add({at(6, -4, 4.5), at(6, 4, 4.5), at(6, 0, 7.0)}, wall * 0.9, label);
}

void AddFence(FaceList& faces, const SceneObject& o) {
  const cv::Scalar wood = Colour(o.colour_seed, 1, {{60, 90, 120}, {110, 110, 110}, {40, 60, 90}});
  const std::uint8_t label = agroscapes::kFence;
  const double yaw = o.yaw_deg * kRadPerDeg;
  const double dx = std::sin(yaw), dy = std::cos(yaw);
  const double length = o.length_m > 0 ? o.length_m : 20.0;
  const int posts = std::max(2, static_cast<int>(length / 2.5) + 1);
  for (int i = 0; i < posts; ++i) {
    const double t = length * i / (posts - 1);
    faces.Billboard(o.x + t * dx, o.y + t * dy, -0.05, 0.05, 0, 1.25, wood, label);
  }
  auto at = [&](double t, double z) { return Vec3{o.x + t * dx, o.y + t * dy, z}; };
  for (const double z : {0.45, 0.95}) {
    for (int i = 0; i + 1 < posts; ++i) {
      const double t0 = length * i / (posts - 1), t1 = length * (i + 1) / (posts - 1);
      faces.Add({at(t0, z), at(t1, z), at(t1, z + 0.09), at(t0, z + 0.09)}, wood * 0.9, label);
    }
  }
}

}  // namespace

void DrawObjects(const FieldScene& scene, const PinholeCamera& camera, cv::Mat& image, cv::Mat& labels) {
  FaceList faces(camera);
  for (const SceneObject& o : scene.objects) {
    switch (o.kind) {
      case ObjectKind::kHuman: AddHuman(faces, o); break;
      case ObjectKind::kVehicle: AddVehicle(faces, o); break;
      case ObjectKind::kBuilding: AddBuilding(faces, o); break;
      case ObjectKind::kFence: AddFence(faces, o); break;
    }
  }
  faces.Draw(image, labels);
}

}  // namespace agronav::synth
