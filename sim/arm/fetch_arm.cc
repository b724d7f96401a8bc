#include "sim/arm/fetch_arm.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "engine/core/check.h"
#include "sim/arm/internal/arm_stepper.h"
#include "sim/arm/internal/fetch_model.h"
#include "sim/arm/internal/scene_contacts.h"
#include "sim/arm/internal/weld_controller.h"

namespace im3hrl::sim::arm {
namespace {

using SimTK::Vec3;

Vec3d ToArray(const Vec3& v) { return {v[0], v[1], v[2]}; }

std::array<double, 9> ToArray(const SimTK::Rotation& r) {
  std::array<double, 9> out;
  for (int j = 0; j < 3; ++j) {  // columns are contiguous; SimTK's row views trip -Warray-bounds
    const SimTK::UnitVec3& column = r.col(j);
    for (int i = 0; i < 3; ++i) out[3 * i + j] = column[i];
  }
  return out;
}

template <typename T>
bool SameBits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

// MuJoCo's target orientation: normalize(q_gripper + (1, 0, 1, 0)), i.e. pulled toward the
// gripper pointing down, relative to the current pose (docs/physics.md).
SimTK::Quaternion PulledDown(const SimTK::Quaternion& q) {
  double w = q[0] + 1, x = q[1], y = q[2] + 1, z = q[3];
  const double n = std::sqrt(w * w + x * x + y * y + z * z);
  SimTK::Quaternion out;
  out[0] = w / n;
  out[1] = x / n;
  out[2] = y / n;
  out[3] = z / n;
  return out;
}

}  // namespace

const std::array<ArmJointLimit, 7>& ArmJointLimits() {
  static const std::array<ArmJointLimit, 7> limits = [] {
    std::array<ArmJointLimit, 7> out;
    for (int j = 0; j < internal::kArmJoints; ++j) {
      const internal::ArmJointSpec& s = internal::ArmJoints()[j];
      out[j] = {s.name, s.limited, s.lower_rad, s.upper_rad};
    }
    return out;
  }();
  return limits;
}

double ArmObservation::finger_opening_m() const {
  return FetchArmConfig::FingerOpening(finger_position_m[0], finger_position_m[1]);
}

bool ArmState::SameDynamics(const ArmState& other) const {
  return std::memcmp(&time_s, &other.time_s, sizeof(double)) == 0 && SameBits(q, other.q) &&
         SameBits(u, other.u) && contacts == other.contacts;
}

struct FetchArm::Impl {
  explicit Impl(const FetchArmConfig& config)
      : model(config),
        state(model.default_state()),
        weld(model, config.weld, config.physics_step_s, Realized(state)),
        contacts(model),
        stepper(model, weld, contacts) {}

  const SimTK::State& Realized(SimTK::State& s) {
    model.system().realize(s, SimTK::Stage::Position);
    return s;
  }

  void Load(const ArmState& st) {
    IM3HRL_DEMAND(static_cast<int>(st.q.size()) == model.nq() &&
                      static_cast<int>(st.u.size()) == model.nu() &&
                      static_cast<int>(st.contacts.size()) == contacts.num_pairs(),
                  "not a state of this FetchArm (q " << st.q.size() << ", u " << st.u.size()
                                                     << ", pairs " << st.contacts.size() << ")");
    std::copy(st.q.begin(), st.q.end(), &state.updQ()[0]);
    std::copy(st.u.begin(), st.u.end(), &state.updU()[0]);
    state.setTime(st.time_s);
  }

  void RunEnvStep(ArmState& st, const internal::StepInputs& inputs) {
    for (int k = 0; k < model.config().substeps; ++k) {
      stepper.PhysicsStep(state, inputs, st.contacts);
    }
  }

  // Copies the working state back into `st` and refreshes its observation.
  void Store(ArmState& st) {
    st.time_s = state.getTime();
    const double* q = &state.getQ()[0];
    const double* u = &state.getU()[0];
    std::copy(q, q + model.nq(), st.q.begin());
    std::copy(u, u + model.nu(), st.u.begin());
    model.system().realize(state, SimTK::Stage::Velocity);
    ArmObservation& obs = st.observation;
    const SimTK::MobilizedBody& gripper = model.robot_body(internal::kGripperBody);
    obs.grip_position_m =
        ToArray(gripper.findStationLocationInGround(state, internal::FetchModel::GripSite()));
    obs.grip_velocity_mps =
        ToArray(gripper.findStationVelocityInGround(state, internal::FetchModel::GripSite()));
    obs.gripper_position_m =
        ToArray(gripper.findStationLocationInGround(state, internal::FetchModel::GripperOffset()));
    const SimTK::Quaternion qg = gripper.getBodyRotation(state).convertRotationToQuaternion();
    obs.gripper_orientation = {qg[0], qg[1], qg[2], qg[3]};
    for (int f = 0; f < 2; ++f) {
      obs.finger_position_m[f] = q[internal::kRightFinger + f];
      obs.finger_velocity_mps[f] = u[internal::kRightFinger + f];
    }
    obs.cubes.resize(model.num_cubes());
    for (int c = 0; c < model.num_cubes(); ++c) {
      const SimTK::MobilizedBody& cube = model.cube_body(c);
      CubeKinematics& k = obs.cubes[c];
      k.position_m = ToArray(cube.getBodyOriginLocation(state));
      k.rotation = ToArray(cube.getBodyRotation(state));
      k.velocity_mps = ToArray(cube.getBodyOriginVelocity(state));
      k.angular_velocity_radps = ToArray(cube.getBodyAngularVelocity(state));
    }
  }

  internal::FetchModel model;
  SimTK::State state;  // working state: loaded from an ArmState at the start of every call
  internal::WeldController weld;
  internal::SceneContacts contacts;
  internal::ArmStepper stepper;
  ArmState settled;  // after the setup settle, cubes parked
  Vec3d g0{};
  double rest_height_m = 0;
};

FetchArm::FetchArm(const FetchArmConfig& config) : impl_(std::make_unique<Impl>(config)) {
  Impl& m = *impl_;
  const FetchArmConfig& c = m.model.config();
  const TableConfig& table = c.table;
  // A cube at rest sinks until its 9 bottom points carry its weight.
  m.rest_height_m = table.top_z_m() + c.cube_half_size_m -
                    c.cube_mass_kg * 9.81 / c.contact.table.stiffness_n_per_m;

  // The setup state: arm at q = 0, cubes parked in a row at the far table edge.
  ArmState& st = m.settled;
  st.q.assign(m.model.nq(), 0.0);
  st.u.assign(m.model.nu(), 0.0);
  st.contacts.assign(m.contacts.num_pairs(), internal::ContactPairState{});
  st.observation.cubes.resize(c.num_cubes);
  for (int i = 0; i < c.num_cubes; ++i) {
    const double x = table.center_m[0] + table.half_extent_m[0] - 0.06 - 0.07 * (i % 4);
    const double y = table.center_m[1] + table.half_extent_m[1] - 0.06 - 0.07 * (i / 4);
    SetCubePose(st, i, {x, y, m.rest_height_m}, {1, 0, 0, 0});
  }

  // _env_setup: the mocap target is the q = 0 grip site + (−0.498, 0.005, −0.431 + extra
  // height), pointing down, held fixed for 10 env steps (docs/physics.md).
  m.Load(st);
  m.model.system().realize(m.state, SimTK::Stage::Position);
  const Vec3 grip0 = m.model.robot_body(internal::kGripperBody)
                         .findStationLocationInGround(m.state, internal::FetchModel::GripSite());
  internal::StepInputs inputs;
  inputs.target.position_m = grip0 + Vec3(-0.498, 0.005, -0.431 + c.gripper_extra_height_m);
  inputs.target.orientation[0] = std::sqrt(0.5);  // normalize(1, 0, 1, 0)
  inputs.target.orientation[1] = 0;
  inputs.target.orientation[2] = std::sqrt(0.5);
  inputs.target.orientation[3] = 0;
  inputs.finger_command_m = {0, 0};
  for (int k = 0; k < c.setup_env_steps; ++k) m.RunEnvStep(st, inputs);
  m.Store(st);
  st.time_s = 0;
  st.target_position_m = ToArray(inputs.target.position_m);
  st.target_orientation = {inputs.target.orientation[0], inputs.target.orientation[1],
                           inputs.target.orientation[2], inputs.target.orientation[3]};
  st.finger_command_m = {0, 0};
  m.g0 = st.observation.grip_position_m;
}

FetchArm::~FetchArm() = default;

const FetchArmConfig& FetchArm::config() const { return impl_->model.config(); }
int FetchArm::num_cubes() const { return impl_->model.num_cubes(); }
const Vec3d& FetchArm::initial_grip_position() const { return impl_->g0; }
double FetchArm::cube_rest_height_m() const { return impl_->rest_height_m; }
const std::vector<std::string>& FetchArm::contact_pair_names() const {
  return impl_->contacts.names();
}

ArmState FetchArm::Reset(const std::vector<CubePlacement>& cubes) const {
  IM3HRL_DEMAND(static_cast<int>(cubes.size()) == num_cubes(),
                "Reset got " << cubes.size() << " placements for " << num_cubes() << " cubes");
  ArmState st = impl_->settled;
  for (auto& pair : st.contacts) pair.Clear();
  for (int i = 0; i < num_cubes(); ++i) {
    const double half_yaw = 0.5 * cubes[i].yaw_rad;
    SetCubePose(st, i, {cubes[i].x_m, cubes[i].y_m, impl_->rest_height_m},
                {std::cos(half_yaw), 0, 0, std::sin(half_yaw)});
  }
  return st;
}

void FetchArm::SetCubePose(ArmState& st, int cube, const Vec3d& position_m,
                           const std::array<double, 4>& orientation, const Vec3d& velocity_mps,
                           const Vec3d& angular_velocity_radps) const {
  const internal::FetchModel& model = impl_->model;
  IM3HRL_DEMAND(cube >= 0 && cube < model.num_cubes(), "no cube " << cube);
  const double n = std::sqrt(orientation[0] * orientation[0] + orientation[1] * orientation[1] +
                             orientation[2] * orientation[2] + orientation[3] * orientation[3]);
  IM3HRL_DEMAND(n > 0, "cube orientation must be a non-zero quaternion");
  double* q = &st.q[model.cube_q(cube)];
  double* u = &st.u[model.cube_u(cube)];
  for (int k = 0; k < 4; ++k) q[k] = orientation[k] / n;
  for (int k = 0; k < 3; ++k) {
    q[4 + k] = position_m[k];
    u[k] = angular_velocity_radps[k];
    u[3 + k] = velocity_mps[k];
  }
  for (int p = 0; p < impl_->contacts.num_pairs(); ++p) {
    if (impl_->contacts.PairInvolvesCube(p, cube)) st.contacts[p].Clear();
  }
  CubeKinematics& k = st.observation.cubes[cube];
  k.position_m = position_m;
  const SimTK::Rotation r(SimTK::Quaternion(q[0], q[1], q[2], q[3]));
  k.rotation = ToArray(r);
  k.velocity_mps = velocity_mps;
  k.angular_velocity_radps = angular_velocity_radps;
}

void FetchArm::Step(const Action& action, ArmState& st) {
  Impl& m = *impl_;
  const FetchArmConfig& c = m.model.config();
  Action a;
  for (int i = 0; i < 4; ++i) {
    if (!std::isfinite(action[i])) {
      throw std::invalid_argument("FetchArm::Step: action[" + std::to_string(i) +
                                  "] = " + std::to_string(action[i]) + " is not finite");
    }
    a[i] = std::clamp(action[i], -1.0, 1.0);
  }
  m.Load(st);
  m.model.system().realize(m.state, SimTK::Stage::Position);

  // Re-snap the mocap to the gripper pose, then offset it (mocap_set_action).
  const SimTK::MobilizedBody& gripper = m.model.robot_body(internal::kGripperBody);
  internal::StepInputs inputs;
  inputs.target.position_m =
      gripper.findStationLocationInGround(m.state, internal::FetchModel::GripperOffset()) +
      c.action_scale_m * Vec3(a[0], a[1], a[2]);
  inputs.target.orientation =
      PulledDown(gripper.getBodyRotation(m.state).convertRotationToQuaternion());
  // ctrl = qpos + a3 per finger, clamped (MuJoCo clamps to 0.2; 0.06 keeps the stop unloaded).
  for (int f = 0; f < 2; ++f) {
    inputs.finger_command_m[f] =
        std::clamp(st.q[internal::kRightFinger + f] + a[3], 0.0, c.fingers.command_max_m);
  }
  st.target_position_m = ToArray(inputs.target.position_m);
  for (int k = 0; k < 4; ++k) st.target_orientation[k] = inputs.target.orientation[k];
  st.finger_command_m = inputs.finger_command_m;

  m.RunEnvStep(st, inputs);
  m.Store(st);
}

namespace {

Vec3d ToVec3d(const SimTK::Vec3& v) { return {v[0], v[1], v[2]}; }

}  // namespace

const BodyGeometry& FetchArm::Geometry() {
  static const BodyGeometry geometry = [] {
    BodyGeometry g;
    g.gripper_body = internal::kGripperBody;
    g.finger_bodies = {internal::kRightFinger, internal::kLeftFinger};
    for (const internal::ArmJointSpec& joint : internal::ArmJoints()) {
      g.joint_offsets_m.push_back({joint.offset_m[0], joint.offset_m[1], joint.offset_m[2]});
    }
    g.palm_center_m = ToVec3d(internal::FetchModel::PalmCenter());
    g.palm_half_extent_m = ToVec3d(internal::FetchModel::PalmHalfExtent());
    for (int i = 0; i < 2; ++i) {
      g.pad_centers_m[i] = ToVec3d(internal::FetchModel::PadCenter(g.finger_bodies[i]));
    }
    g.pad_half_extent_m = ToVec3d(internal::FetchModel::PadHalfExtent());
    return g;
  }();
  return geometry;
}

void FetchArm::BodyPoses(const ArmState& st, std::vector<BodyPose>& robot,
                         std::vector<BodyPose>& cubes) {
  Impl& m = *impl_;
  m.Load(st);
  m.model.system().realize(m.state, SimTK::Stage::Position);
  robot.resize(internal::kRobotBodies);
  for (int b = 0; b < internal::kRobotBodies; ++b) {
    const SimTK::Transform& x = m.model.robot_body(b).getBodyTransform(m.state);
    robot[b] = {ToArray(x.p()), ToArray(x.R())};
  }
  cubes.resize(m.model.num_cubes());
  for (int c = 0; c < m.model.num_cubes(); ++c) {
    const SimTK::Transform& x = m.model.cube_body(c).getBodyTransform(m.state);
    cubes[c] = {ToArray(x.p()), ToArray(x.R())};
  }
}

}  // namespace im3hrl::sim::arm
