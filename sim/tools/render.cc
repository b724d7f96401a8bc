#include "sim/tools/render.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>

#include "SimTKcommon.h"
#include "engine/core/check.h"

namespace im3hrl::sim::tools {
namespace {

using SimTK::Mat33;
using SimTK::Vec3;

struct Color {
  double r, g, b;
};

struct Box {
  Vec3 center;
  Mat33 axes;  // columns
  Vec3 half;
  Color color;
};

const Color kFetchBlue = {22, 129, 196};
const Color kFetchWhite = {225, 225, 230};
const Color kGripperGrey = {85, 88, 94};
const Color kCubeColors[] = {{245, 130, 20}, {40, 95, 230}, {140, 60, 190}, {140, 60, 190}};

Mat33 Identity() { return Mat33(1, 0, 0, 0, 1, 0, 0, 0, 1); }

Mat33 ToMat(const std::array<double, 9>& r) {
  return Mat33(r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8]);
}

// A box in a body frame, moved to Ground.
Box OnBody(const arm::BodyPose& pose, const Vec3& center, const Vec3& half, const Color& color) {
  const Mat33 r = ToMat(pose.rotation);
  const Vec3 p(pose.position_m[0], pose.position_m[1], pose.position_m[2]);
  return {p + r * center, r, half, color};
}

class Rasterizer {
 public:
  Rasterizer(const RenderOptions& o)
      : width_(o.width * o.supersample),
        height_(o.height * o.supersample),
        eye_(o.eye_m[0], o.eye_m[1], o.eye_m[2]),
        color_(static_cast<size_t>(width_) * height_ * 3),
        inverse_depth_(static_cast<size_t>(width_) * height_, 0.0) {
    forward_ = (Vec3(o.target_m[0], o.target_m[1], o.target_m[2]) - eye_).normalize();
    right_ = (forward_ % Vec3(0, 0, 1)).normalize();
    up_ = right_ % forward_;
    focal_ = 0.5 * height_ / std::tan(0.5 * o.field_of_view_deg * M_PI / 180);
    // A soft sky-to-ground gradient behind the scene.
    for (int y = 0; y < height_; ++y) {
      const double t = double(y) / height_;
      for (int x = 0; x < width_; ++x) {
        double* c = &color_[(static_cast<size_t>(y) * width_ + x) * 3];
        c[0] = 200 - 50 * t;
        c[1] = 215 - 50 * t;
        c[2] = 235 - 45 * t;
      }
    }
  }

  void Draw(const Box& box) {
    const Vec3 light = Vec3(0.35, -0.45, 0.82).normalize();
    for (int axis = 0; axis < 3; ++axis) {
      for (double sign : {-1.0, 1.0}) {
        const Vec3 normal = Vec3(box.axes.col(axis)) * sign;
        const Vec3 face_center = box.center + normal * box.half[axis];
        if (SimTK::dot(normal, face_center - eye_) >= 0) continue;  // back face
        const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
        const Vec3 e1 = Vec3(box.axes.col(a1)) * box.half[a1];
        const Vec3 e2 = Vec3(box.axes.col(a2)) * box.half[a2];
        const Vec3 corners[4] = {face_center - e1 - e2, face_center + e1 - e2,
                                 face_center + e1 + e2, face_center - e1 + e2};
        const double shade = 0.42 + 0.58 * std::max(0.0, SimTK::dot(normal, light));
        const Color c = {box.color.r * shade, box.color.g * shade, box.color.b * shade};
        Triangle(corners[0], corners[1], corners[2], c);
        Triangle(corners[0], corners[2], corners[3], c);
      }
    }
  }

  // Box-filtered down to the output size.
  RgbImage Resolve(int supersample) const {
    const int w = width_ / supersample, h = height_ / supersample;
    RgbImage out(w, h);
    const double n = supersample * supersample;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        double sum[3] = {0, 0, 0};
        for (int dy = 0; dy < supersample; ++dy) {
          for (int dx = 0; dx < supersample; ++dx) {
            const double* c = &color_[(static_cast<size_t>(y * supersample + dy) * width_ +
                                       x * supersample + dx) *
                                      3];
            for (int k = 0; k < 3; ++k) sum[k] += c[k];
          }
        }
        for (int k = 0; k < 3; ++k) {
          out.rgb[(static_cast<size_t>(y) * w + x) * 3 + k] =
              static_cast<uint8_t>(std::clamp(sum[k] / n, 0.0, 255.0));
        }
      }
    }
    return out;
  }

 private:
  struct Projected {
    double x, y, inverse_depth;
  };

  bool Project(const Vec3& p, Projected& out) const {
    const Vec3 d = p - eye_;
    const double z = SimTK::dot(d, forward_);
    if (z < 0.05) return false;
    out = {0.5 * width_ + focal_ * SimTK::dot(d, right_) / z,
           0.5 * height_ - focal_ * SimTK::dot(d, up_) / z, 1.0 / z};
    return true;
  }

  void Triangle(const Vec3& a, const Vec3& b, const Vec3& c, const Color& color) {
    Projected p[3];
    if (!Project(a, p[0]) || !Project(b, p[1]) || !Project(c, p[2])) return;
    const double area =
        (p[1].x - p[0].x) * (p[2].y - p[0].y) - (p[2].x - p[0].x) * (p[1].y - p[0].y);
    if (std::abs(area) < 1e-12) return;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({p[0].x, p[1].x, p[2].x}))));
    const int x1 =
        std::min(width_ - 1, static_cast<int>(std::ceil(std::max({p[0].x, p[1].x, p[2].x}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({p[0].y, p[1].y, p[2].y}))));
    const int y1 =
        std::min(height_ - 1, static_cast<int>(std::ceil(std::max({p[0].y, p[1].y, p[2].y}))));
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const double px = x + 0.5, py = y + 0.5;
        // Barycentric weights; 1/z interpolates linearly in screen space.
        const double w0 = ((p[1].x - px) * (p[2].y - py) - (p[2].x - px) * (p[1].y - py)) / area;
        const double w1 = ((p[2].x - px) * (p[0].y - py) - (p[0].x - px) * (p[2].y - py)) / area;
        const double w2 = 1 - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const double inverse_depth =
            w0 * p[0].inverse_depth + w1 * p[1].inverse_depth + w2 * p[2].inverse_depth;
        const size_t i = static_cast<size_t>(y) * width_ + x;
        if (inverse_depth <= inverse_depth_[i]) continue;
        inverse_depth_[i] = inverse_depth;
        color_[3 * i] = color.r;
        color_[3 * i + 1] = color.g;
        color_[3 * i + 2] = color.b;
      }
    }
  }

  int width_, height_;
  Vec3 eye_, forward_, right_, up_;
  double focal_ = 1;
  std::vector<double> color_;
  std::vector<double> inverse_depth_;
};

// The boxes of the whole scene at `state`.
std::vector<Box> SceneBoxes(arm::FetchArm& arm, const arm::ArmState& state) {
  std::vector<arm::BodyPose> robot, cubes;
  arm.BodyPoses(state, robot, cubes);
  std::vector<Box> boxes;
  const arm::TableConfig& t = arm.config().table;
  boxes.push_back({Vec3(1.1, 0.75, -0.01), Identity(), Vec3(1.5, 1.0, 0.01), {110, 112, 118}});
  boxes.push_back({Vec3(t.center_m[0], t.center_m[1], t.center_m[2]),
                   Identity(),
                   Vec3(t.half_extent_m[0], t.half_extent_m[1], t.half_extent_m[2]),
                   {228, 222, 210}});
  // Base, torso and head: fixed in this model; drawn only so the arm has something to hang on.
  boxes.push_back({Vec3(0.69, 0.744, 0.19), Identity(), Vec3(0.28, 0.28, 0.19), kFetchWhite});
  boxes.push_back({Vec3(0.60, 0.744, 0.60), Identity(), Vec3(0.10, 0.15, 0.24), kFetchWhite});
  boxes.push_back({Vec3(0.72, 0.744, 1.03), Identity(), Vec3(0.09, 0.14, 0.07), kFetchBlue});
  // Links: a box from each joint origin to the next, alternating Fetch's blue and white.
  const arm::BodyGeometry& geometry = arm::FetchArm::Geometry();
  const auto vec = [](const arm::Vec3d& v) { return Vec3(v[0], v[1], v[2]); };
  const int joints = static_cast<int>(geometry.joint_offsets_m.size());
  const double radius[] = {0.06, 0.055, 0.055, 0.05, 0.05, 0.045, 0.04};
  IM3HRL_DEMAND(joints == static_cast<int>(std::size(radius)), "a link radius per arm joint");
  for (int j = 0; j + 1 < joints; ++j) {
    const Vec3 next = vec(geometry.joint_offsets_m[j + 1]);
    const Vec3 half(0.5 * std::abs(next[0]) + 0.6 * radius[j], radius[j],
                    radius[j] + 0.5 * std::abs(next[2]));
    boxes.push_back(OnBody(robot[j], next * 0.5, half, j % 2 == 0 ? kFetchBlue : kFetchWhite));
  }
  const arm::BodyPose& gripper = robot[geometry.gripper_body];
  boxes.push_back(OnBody(gripper, Vec3(0.04, 0, 0), Vec3(0.045, 0.045, 0.045), kFetchWhite));
  boxes.push_back(
      OnBody(gripper, vec(geometry.palm_center_m), vec(geometry.palm_half_extent_m), kGripperGrey));
  for (int i = 0; i < 2; ++i) {
    boxes.push_back(OnBody(robot[geometry.finger_bodies[i]], vec(geometry.pad_centers_m[i]),
                           vec(geometry.pad_half_extent_m), {60, 62, 66}));
  }
  const double h = arm.config().cube_half_size_m;
  for (size_t c = 0; c < cubes.size(); ++c) {
    boxes.push_back(OnBody(cubes[c], Vec3(0), Vec3(h), kCubeColors[std::min<size_t>(c, 3)]));
  }
  // Straight-down shadows of the cubes and the gripper on the table top, so that a picture
  // shows how high things are.
  const double top = t.center_m[2] + t.half_extent_m[2];
  const Color shadow = {150, 146, 138};
  auto drop_shadow = [&](const Box& b, double half_x, double half_y) {
    const double yaw = std::atan2(b.axes(1, 0), b.axes(0, 0));
    const Mat33 r(std::cos(yaw), -std::sin(yaw), 0, std::sin(yaw), std::cos(yaw), 0, 0, 0, 1);
    if (std::abs(b.center[0] - t.center_m[0]) > t.half_extent_m[0] ||
        std::abs(b.center[1] - t.center_m[1]) > t.half_extent_m[1]) {
      return;
    }
    boxes.push_back(
        {Vec3(b.center[0], b.center[1], top + 0.0005), r, Vec3(half_x, half_y, 0.0004), shadow});
  };
  const size_t first_cube = boxes.size() - cubes.size();
  for (size_t c = 0; c < cubes.size(); ++c) drop_shadow(boxes[first_cube + c], h, h);
  drop_shadow(OnBody(gripper, vec(geometry.palm_center_m), Vec3(0), shadow), 0.035, 0.06);
  return boxes;
}

}  // namespace

RgbImage RenderFrame(arm::FetchArm& arm, const arm::ArmState& state, const RenderOptions& options) {
  IM3HRL_DEMAND(options.width > 0 && options.height > 0 && options.supersample >= 1,
                "bad render size " << options.width << "x" << options.height);
  Rasterizer raster(options);
  for (const Box& box : SceneBoxes(arm, state)) raster.Draw(box);
  return raster.Resolve(options.supersample);
}

RgbImage ContactSheet(const std::vector<RgbImage>& frames, int columns) {
  IM3HRL_DEMAND(!frames.empty() && columns >= 1, "empty contact sheet");
  const int w = frames[0].width, h = frames[0].height, gap = 2;
  const int cols = std::min<int>(columns, frames.size());
  const int rows = (static_cast<int>(frames.size()) + cols - 1) / cols;
  RgbImage sheet(cols * w + (cols - 1) * gap, rows * h + (rows - 1) * gap);
  for (size_t i = 0; i < frames.size(); ++i) {
    sheet.Paste(frames[i], (i % cols) * (w + gap), (i / cols) * (h + gap));
  }
  return sheet;
}

}  // namespace im3hrl::sim::tools
