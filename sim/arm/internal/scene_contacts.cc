#include "sim/arm/internal/scene_contacts.h"

#include "engine/core/check.h"

namespace im3hrl::sim::arm::internal {

using SimTK::Mat33;
using SimTK::SpatialVec;
using SimTK::Vec3;

int SceneContacts::AddBox(const Box& box) {
  boxes_.push_back(box);
  BoxFrame frame;
  frame.half_extent = box.half_extent;
  frame.bounding_radius = box.half_extent.norm();
  frame.rotation = Mat33(1, 0, 0, 0, 1, 0, 0, 0, 1);
  frame.center = box.center_in_body;
  frame.velocity = Vec3(0);
  frame.angular_velocity = Vec3(0);
  frame.samples = box.robot_body >= 0 || box.cube >= 0;
  frame.lattice = box.lattice;
  const std::array<int, 3>& n = box.lattice;
  const int surface = n[0] * n[1] * n[2] - (n[0] - 2) * (n[1] - 2) * (n[2] - 2);
  IM3HRL_DEMAND(n[0] >= 3 && n[1] >= 3 && n[2] >= 3 && surface <= kLatticePoints,
                "lattice " << n[0] << "x" << n[1] << "x" << n[2] << " has " << surface
                           << " surface points, at most " << kLatticePoints << " fit");
  frames_.push_back(frame);
  return static_cast<int>(boxes_.size()) - 1;
}

SceneContacts::SceneContacts(const FetchModel& model) : model_(model) {
  const FetchArmConfig& config = model.config();
  tuning_ = {config.contact.edge_ramp_m, config.contact.axis_hysteresis_m,
             config.contact.axis_hysteresis_ratio};
  // Pads get 5 points along their 7.7 cm length: with 3, the points sit at the pad's ends
  // and middle, so a pad riding on the table pushes a cube mostly above its centre.
  const int right = AddBox({kRightFinger,
                            -1,
                            FetchModel::PadCenter(kRightFinger),
                            FetchModel::PadHalfExtent(),
                            {5, 3, 3}});
  const int left = AddBox({kLeftFinger,
                           -1,
                           FetchModel::PadCenter(kLeftFinger),
                           FetchModel::PadHalfExtent(),
                           {5, 3, 3}});
  const int palm =
      config.palm_contact
          ? AddBox({kGripperBody, -1, FetchModel::PalmCenter(), FetchModel::PalmHalfExtent()})
          : -1;
  std::vector<int> cubes;
  for (int c = 0; c < model.num_cubes(); ++c) {
    cubes.push_back(AddBox({-1, c, Vec3(0), Vec3(config.cube_half_size_m)}));
  }
  const TableConfig& t = config.table;
  const int table = AddBox({-1, -1, Vec3(t.center_m[0], t.center_m[1], t.center_m[2]),
                            Vec3(t.half_extent_m[0], t.half_extent_m[1], t.half_extent_m[2])});

  const ContactConfig& m = config.contact;
  auto cube_name = [](int c) { return "cube" + std::to_string(c); };
  for (int c = 0; c < model.num_cubes(); ++c) {
    pairs_.push_back({right, cubes[c], &m.pad_cube});
    names_.push_back("right_pad/" + cube_name(c));
    pairs_.push_back({left, cubes[c], &m.pad_cube});
    names_.push_back("left_pad/" + cube_name(c));
    if (palm >= 0) {
      pairs_.push_back({palm, cubes[c], &m.pad_cube});
      names_.push_back("palm/" + cube_name(c));
    }
  }
  for (int c = 0; c < model.num_cubes(); ++c) {
    for (int d = c + 1; d < model.num_cubes(); ++d) {
      pairs_.push_back({cubes[c], cubes[d], &m.cube_cube});
      names_.push_back(cube_name(c) + "/" + cube_name(d));
    }
  }
  pairs_.push_back({right, table, &m.table});
  names_.push_back("right_pad/table");
  pairs_.push_back({left, table, &m.table});
  names_.push_back("left_pad/table");
  for (int c = 0; c < model.num_cubes(); ++c) {
    pairs_.push_back({cubes[c], table, &m.table});
    names_.push_back(cube_name(c) + "/table");
  }
  if (config.floor) {
    // The floor plane at z = 0, as a slab: a cube pushed off the table comes to rest there.
    const int floor = AddBox({-1, -1, Vec3(1.1, 0.75, -0.5), Vec3(5, 5, 0.5)});
    for (int c = 0; c < model.num_cubes(); ++c) {
      pairs_.push_back({cubes[c], floor, &m.table});
      names_.push_back(cube_name(c) + "/floor");
    }
  }
}

bool SceneContacts::PairInvolvesCube(int pair, int cube) const {
  return boxes_[pairs_[pair].a].cube == cube || boxes_[pairs_[pair].b].cube == cube;
}

void SceneContacts::Apply(const SimTK::State& state, const JointFrames& joint_frames,
                          std::vector<ContactPairState>& contacts,
                          SimTK::Vector_<SpatialVec>& body_forces, double* robot_tau) {
  IM3HRL_DEMAND(static_cast<int>(contacts.size()) == num_pairs(),
                "state has " << contacts.size() << " contact pairs, the scene " << num_pairs());
  // Box poses and velocities of this physics step.
  for (size_t i = 0; i < boxes_.size(); ++i) {
    const Box& box = boxes_[i];
    if (box.robot_body < 0 && box.cube < 0) continue;  // the table never moves
    const SimTK::MobilizedBody& body =
        box.robot_body >= 0 ? model_.robot_body(box.robot_body) : model_.cube_body(box.cube);
    const SimTK::Transform& x = body.getBodyTransform(state);
    const SpatialVec& v = body.getBodyVelocity(state);
    BoxFrame& f = frames_[i];
    const Vec3 offset = x.R() * box.center_in_body;
    f.rotation = x.R().asMat33();
    f.center = x.p() + offset;
    f.angular_velocity = v[0];
    f.velocity = v[1] + v[0] % offset;
  }

  auto apply = [&](int box_index, const Vec3& force, const Vec3& torque_about_center) {
    const Box& box = boxes_[box_index];
    if (box.robot_body < 0 && box.cube < 0) return;  // Ground takes the reaction
    const SimTK::MobilizedBody& body =
        box.robot_body >= 0 ? model_.robot_body(box.robot_body) : model_.cube_body(box.cube);
    const Vec3& origin = body.getBodyOriginLocation(state);
    const Vec3 torque = torque_about_center + (frames_[box_index].center - origin) % force;
    if (box.robot_body >= 0) {
      AddGeneralizedForce(joint_frames, box.robot_body, origin, torque, force, robot_tau);
    } else {
      body_forces[body.getMobilizedBodyIndex()] += SpatialVec(torque, force);
    }
  };

  for (size_t p = 0; p < pairs_.size(); ++p) {
    const Pair& pair = pairs_[p];
    PairWrench w;
    BoxBoxContact(frames_[pair.a], frames_[pair.b], *pair.material, tuning_, contacts[p], w);
    if (w.active_points == 0) continue;
    apply(pair.a, w.force_on_a, w.torque_on_a);
    apply(pair.b, Vec3(-w.force_on_a), w.torque_on_b);
  }
}

}  // namespace im3hrl::sim::arm::internal
