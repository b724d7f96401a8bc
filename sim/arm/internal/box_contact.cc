#include "sim/arm/internal/box_contact.h"

#include <algorithm>
#include <cmath>

namespace im3hrl::sim::arm::internal {
namespace {

using SimTK::Mat33;
using SimTK::Vec3;

// Accumulated effect of one side's sample points, in the other box's frame.
struct SideWrench {
  Vec3 force_on_sampler{0};
  Vec3 torque_on_sampler{0};  // about the sampler's centre
  Vec3 torque_on_other{0};    // about the other box's centre
  int active_points = 0;
};

inline double Ramp(double inside_m, double inverse_width) {
  return std::clamp(inside_m * inverse_width + 0.5, 0.0, 1.0);
}

inline void Unstick(ContactPairState& state, int slot) {
  if (state.stuck[slot]) {
    state.stuck[slot] = 0;
    state.anchor_m[slot] = {0, 0, 0};
  }
}

// Pushes the lattice points of `sampler` out of the face of `other` whose outward normal is
// closest to `toward_sampler` (a unit vector in other's frame). Depth is measured against that
// real face, not along a support-function normal: that keeps tilted flush stacks from rocking
// (docs/physics.md).
void SampleOnto(const BoxFrame& sampler, const BoxFrame& other, const Vec3& toward_sampler,
                const ContactMaterial& material, const ContactTuning& tuning,
                ContactPairState& state, int side, SideWrench& out) {
  int k = 0;
  for (int i = 1; i < 3; ++i) {
    if (std::abs(toward_sampler[i]) > std::abs(toward_sampler[k])) k = i;
  }
  const double s = toward_sampler[k] >= 0 ? 1.0 : -1.0;
  const int j1 = (k + 1) % 3;
  const int j2 = (k + 2) % 3;
  const int first_slot = side * kLatticePoints;
  const std::array<int, 3>& n = sampler.lattice;

  // Anchors are stored in coordinates tangent to one face; a new face invalidates them.
  const int8_t face = static_cast<int8_t>(2 * k + (s > 0));
  if (state.face[side] != face) {
    for (int i = 0; i < kLatticePoints; ++i) Unstick(state, first_slot + i);
    state.face[side] = face;
  }

  const Mat33 other_t = ~other.rotation;
  const Mat33 relative = other_t * sampler.rotation;
  const Vec3 offset = other_t * (sampler.center - other.center);
  const Vec3 column[3] = {relative.col(0) * sampler.half_extent[0],
                          relative.col(1) * sampler.half_extent[1],
                          relative.col(2) * sampler.half_extent[2]};
  const Vec3 w_sampler = other_t * sampler.angular_velocity;
  const Vec3 w_other = other_t * other.angular_velocity;
  const Vec3 v_sampler = other_t * sampler.velocity;
  const Vec3 v_other = other_t * other.velocity;

  // Per-point gains: the points of the sampler's face toward the other box share the
  // material's per-face numbers (9 points on a cube face, 15 on a pad's long face).
  const Vec3 normal_in_sampler = ~sampler.rotation * (other.rotation * toward_sampler);
  int ks = 0;
  for (int i = 1; i < 3; ++i) {
    if (std::abs(normal_in_sampler[i]) > std::abs(normal_in_sampler[ks])) ks = i;
  }
  const double face_points = n[(ks + 1) % 3] * n[(ks + 2) % 3];
  const double kn = material.stiffness_n_per_m / face_points;
  const double cn = material.damping_ns_per_m / face_points;
  const double kt = material.tangential_stiffness_n_per_m / face_points;
  const double ct = material.tangential_damping_ns_per_m / face_points;
  const double mu = material.friction;
  const Vec3& h = other.half_extent;
  const double inverse_ramp = 1.0 / tuning.edge_ramp_m;

  int slot = first_slot;
  for (int ix = 0; ix < n[0]; ++ix) {
    const double sx = -1 + 2.0 * ix / (n[0] - 1);
    const bool edge_x = ix == 0 || ix == n[0] - 1;
    for (int iy = 0; iy < n[1]; ++iy) {
      const double sy = -1 + 2.0 * iy / (n[1] - 1);
      const bool edge_xy = edge_x || iy == 0 || iy == n[1] - 1;
      for (int iz = 0; iz < n[2]; ++iz) {
        if (!edge_xy && iz != 0 && iz != n[2] - 1) continue;  // interior point
        const double sz = -1 + 2.0 * iz / (n[2] - 1);
        const int this_slot = slot++;
        const Vec3 p = offset + column[0] * sx + column[1] * sy + column[2] * sz;
        const double depth = h[k] - s * p[k];
        // Points past the other box's mid-plane belong to its opposite face.
        if (depth <= 0 || depth > h[k]) {
          Unstick(state, this_slot);
          continue;
        }
        // Linear weight across ±ramp/2 of the face's edges: flush equal faces put sample
        // points exactly on the boundary, where a hard in/out test would flicker (pitfall 3).
        const double w = Ramp(h[j1] - std::abs(p[j1]), inverse_ramp) *
                         Ramp(h[j2] - std::abs(p[j2]), inverse_ramp);
        if (w <= 0) {
          Unstick(state, this_slot);
          continue;
        }
        const Vec3 p_sampler = p - offset;  // from the sampler's centre
        const Vec3 v_rel = v_sampler + w_sampler % p_sampler - v_other - w_other % p;
        const double separating_mps = s * v_rel[k];
        const double fn = std::max(0.0, w * (kn * depth - cn * separating_mps));

        // Elasto-plastic friction: a spring to the anchor, capped at mu·fn; on slip the
        // anchor is dragged so that the spring alone holds the capped force.
        std::array<double, 3>& anchor = state.anchor_m[this_slot];
        if (!state.stuck[this_slot]) {
          state.stuck[this_slot] = 1;
          anchor = {p[0], p[1], p[2]};
        }
        Vec3 ft(0);
        ft[j1] = -w * (kt * (p[j1] - anchor[j1]) + ct * v_rel[j1]);
        ft[j2] = -w * (kt * (p[j2] - anchor[j2]) + ct * v_rel[j2]);
        const double cap = mu * fn;
        const double ft_sq = ft[j1] * ft[j1] + ft[j2] * ft[j2];
        if (ft_sq > cap * cap) {
          const double scale = cap / std::sqrt(ft_sq);
          ft[j1] *= scale;
          ft[j2] *= scale;
          const double inverse_spring = 1.0 / (w * kt);
          anchor[j1] = p[j1] + ft[j1] * inverse_spring;
          anchor[j2] = p[j2] + ft[j2] * inverse_spring;
        }

        Vec3 f = ft;
        f[k] = s * fn;
        out.force_on_sampler += f;
        out.torque_on_sampler += p_sampler % f;
        out.torque_on_other -= p % f;
        ++out.active_points;
      }
    }
  }
  // Back to ground.
  out.force_on_sampler = other.rotation * out.force_on_sampler;
  out.torque_on_sampler = other.rotation * out.torque_on_sampler;
  out.torque_on_other = other.rotation * out.torque_on_other;
}

}  // namespace

void BoxBoxContact(const BoxFrame& a, const BoxFrame& b, const ContactMaterial& material,
                   const ContactTuning& tuning, ContactPairState& state, PairWrench& out) {
  out = PairWrench{};
  const Vec3 d = b.center - a.center;
  const double reach = a.bounding_radius + b.bounding_radius;
  if (d.normSqr() > reach * reach) {
    if (state.axis >= 0) state.Clear();
    return;
  }

  // Separating-axis test over the 6 face axes; the least overlap names the contact axis.
  const Mat33 c = ~a.rotation * b.rotation;  // c(i, j) = a_i · b_j
  const Vec3 d_a = ~a.rotation * d;
  const Vec3 d_b = ~b.rotation * d;
  double overlap[6];
  for (int i = 0; i < 3; ++i) {
    double r_b = 0;
    double r_a = 0;
    for (int j = 0; j < 3; ++j) {
      r_b += b.half_extent[j] * std::abs(c(i, j));
      r_a += a.half_extent[j] * std::abs(c(j, i));
    }
    overlap[i] = a.half_extent[i] + r_b - std::abs(d_a[i]);
    overlap[3 + i] = r_a + b.half_extent[i] - std::abs(d_b[i]);
  }
  int best = 0;
  for (int i = 1; i < 6; ++i) {
    if (overlap[i] < overlap[best]) best = i;
  }
  if (overlap[best] < 0) {
    if (state.axis >= 0) state.Clear();
    return;
  }
  // Hysteresis: near-parallel faces would otherwise swap the normal back and forth.
  if (state.axis >= 0 && state.axis != best &&
      overlap[best] >=
          (overlap[state.axis] - tuning.axis_hysteresis_m) / tuning.axis_hysteresis_ratio) {
    best = state.axis;
  }
  state.axis = static_cast<int8_t>(best);
  Vec3 n = best < 3 ? Vec3(a.rotation.col(best)) : Vec3(b.rotation.col(best - 3));
  if (SimTK::dot(n, d) < 0) n = -n;  // from A toward B

  if (a.samples) {
    SideWrench side;
    SampleOnto(a, b, ~b.rotation * Vec3(-n), material, tuning, state, 0, side);
    out.force_on_a += side.force_on_sampler;
    out.torque_on_a += side.torque_on_sampler;
    out.torque_on_b += side.torque_on_other;
    out.active_points += side.active_points;
  }
  if (b.samples) {
    SideWrench side;
    SampleOnto(b, a, ~a.rotation * n, material, tuning, state, 1, side);
    out.force_on_a -= side.force_on_sampler;
    out.torque_on_b += side.torque_on_sampler;
    out.torque_on_a += side.torque_on_other;
    out.active_points += side.active_points;
  }
}

}  // namespace im3hrl::sim::arm::internal
