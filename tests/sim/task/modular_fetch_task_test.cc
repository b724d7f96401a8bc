#include "sim/task/modular_fetch_task.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "engine/core/check.h"

namespace im3hrl::sim::task {
namespace {

using ::testing::HasSubstr;

const Eigen::Vector3d kG0(1.3419, 0.7491, 0.5347);
const arm::FetchArmConfig kArm;
const std::vector<std::string> kFour = {"reach", "push", "pick_place", "stack"};
const std::vector<std::string> kEight = {"reach",      "push",       "pick_place", "stack",
                                         "distractor", "distractor", "distractor", "distractor"};

ModularFetchConfig Config(const std::vector<std::string>& modules) {
  ModularFetchConfig config;
  config.modules = modules;
  return config;
}

Eigen::Vector3d V(const arm::Vec3d& v) { return Eigen::Vector3d(v[0], v[1], v[2]); }

// A scene whose every observed quantity is distinct, so that misplaced slots show up.
arm::ArmObservation DistinctScene(int cubes) {
  arm::ArmObservation scene;
  scene.grip_position_m = {1.30, 0.70, 0.50};
  scene.grip_velocity_mps = {0.25, 0.5, 0.75};
  scene.finger_position_m = {0.021, 0.022};
  scene.finger_velocity_mps = {0.1, 0.2};
  for (int c = 0; c < cubes; ++c) {
    arm::CubeKinematics cube;
    cube.position_m = {1.2 + 0.1 * c, 0.6 + 0.1 * c, 0.425};
    const double yaw = 0.1 * (c + 1);
    cube.rotation = {std::cos(yaw), -std::sin(yaw), 0, std::sin(yaw), std::cos(yaw), 0, 0, 0, 1};
    cube.velocity_mps = {1.0 + c, 2.0 + c, 3.0 + c};
    cube.angular_velocity_radps = {4.0 + c, 5.0 + c, 6.0 + c};
    scene.cubes.push_back(cube);
  }
  return scene;
}

std::string ValidationError(const std::vector<std::string>& modules) {
  try {
    Config(modules).Validate();
  } catch (const engine::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ModularFetchTask, LayoutsMatchTheReference) {
  const ModularFetchTask four(Config(kFour), kArm, kG0);
  EXPECT_EQ(four.layout().obs_dim, 55);
  EXPECT_EQ(four.layout().ag_dim, 15);
  EXPECT_EQ(four.layout().goal_dim(), 12);
  EXPECT_EQ(four.layout().modules[3].ag_dim, 6);
  const ModularFetchTask eight(Config(kEight), kArm, kG0);
  EXPECT_EQ(eight.layout().obs_dim, 64);
  EXPECT_EQ(eight.layout().ag_dim, 27);
  EXPECT_EQ(eight.layout().goal_dim(), 24);
  EXPECT_EQ(eight.layout().modules[7].name, "distractor4");
  EXPECT_FALSE(eight.layout().modules[4].achievable);
  // Network input sizes of the reference: actor 64 + 8 + 24 = 96.
  EXPECT_EQ(eight.layout().obs_dim + 8 + eight.layout().goal_dim(), 96);
}

TEST(ModularFetchTask, RejectsLayoutsTheReferenceDoesNotHave) {
  EXPECT_THAT(ValidationError({"reach", "push", "pick_place", "stack", "distractor"}),
              HasSubstr("0 or 4 to 7 distractors"));
  EXPECT_THAT(ValidationError({"push", "reach"}), HasSubstr("out of order"));
  EXPECT_THAT(ValidationError({"reach", "reach"}), HasSubstr("listed twice"));
  EXPECT_THAT(ValidationError({"reach", "lift"}), HasSubstr("unknown module"));
  EXPECT_THAT(ValidationError({"distractor", "reach", "distractor", "distractor", "distractor"}),
              HasSubstr("before distractors"));
  EXPECT_EQ(ValidationError({"push"}), "");  // a subset in order is fine
}

TEST(ModularFetchTask, EightModuleObservationLayout) {
  ModularFetchTask task(Config(kEight), kArm, kG0);
  const arm::ArmObservation scene = DistinctScene(2);
  engine::Rng rng(1, "distractors");
  task.ResetDistractors(rng, scene);
  std::vector<float> obs(64);
  task.Observe(scene, obs.data());
  auto at = [&](int i) { return Eigen::Vector3d(obs[i], obs[i + 1], obs[i + 2]); };
  const double tol = 1e-6;
  EXPECT_TRUE(at(0).isApprox(V(scene.grip_position_m), tol));
  EXPECT_TRUE(at(3).isApprox(V(scene.cubes[0].position_m), tol));
  EXPECT_TRUE(at(6).isApprox(V(scene.cubes[1].position_m), tol));
  EXPECT_TRUE(at(9).isApprox(task.distractors()[0], tol));   // object2 = distractor 1
  EXPECT_TRUE(at(12).isApprox(task.distractors()[1], tol));  // virtual distractors 2..4
  EXPECT_TRUE(at(18).isApprox(task.distractors()[3], tol));
  EXPECT_TRUE(at(21).isApprox(V(scene.cubes[0].position_m) - V(scene.grip_position_m), tol));
  EXPECT_TRUE(at(27).isApprox(task.distractors()[0] - V(scene.grip_position_m), tol));
  EXPECT_NEAR(obs[30 + 2], 0.1, 1e-6);  // cube 1 yaw
  EXPECT_NEAR(obs[33 + 2], 0.2, 1e-6);  // cube 2 yaw
  EXPECT_EQ(obs[36 + 2], 0.0f);         // distractor: no rotation
  const Eigen::Vector3d grip_velp = V(scene.grip_velocity_mps) * 0.04;
  EXPECT_TRUE(at(39).isApprox(V(scene.cubes[0].velocity_mps) * 0.04 - grip_velp, tol));
  EXPECT_TRUE(at(45).isApprox(-grip_velp, tol));
  EXPECT_TRUE(at(48).isApprox(V(scene.cubes[0].angular_velocity_radps) * 0.04, tol));
  EXPECT_TRUE(at(57).isApprox(grip_velp, tol));
  EXPECT_NEAR(obs[60], 0.1 * 0.04, 1e-7);
  EXPECT_NEAR(obs[61], 0.2 * 0.04, 1e-7);
  EXPECT_NEAR(obs[62], 0.021, 1e-7);
  EXPECT_NEAR(obs[63], 0.022, 1e-7);
}

TEST(ModularFetchTask, FourModuleLayoutParksObjectTwo) {
  ModularFetchTask task(Config(kFour), kArm, kG0);
  std::vector<float> obs(55);
  task.Observe(DistinctScene(2), obs.data());
  EXPECT_FLOAT_EQ(obs[9], 0.025f);  // reference Q1: object2 never placed
  EXPECT_FLOAT_EQ(obs[11], 0.025f);
  EXPECT_NEAR(obs[12], 1.2 - 1.3, 1e-6);  // relative positions start at 12
  EXPECT_NEAR(obs[53], 0.021, 1e-7);
}

TEST(ModularFetchTask, AchievedGoalsComeFromTheModulesObjects) {
  ModularFetchTask task(Config(kEight), kArm, kG0);
  const arm::ArmObservation scene = DistinctScene(2);
  engine::Rng rng(1, "distractors");
  task.ResetDistractors(rng, scene);
  std::vector<float> obs(64), ag(27);
  task.Observe(scene, obs.data());
  task.AchievedGoal(obs.data(), ag.data());
  const std::vector<std::pair<int, int>> slots = {{0, 0},  {3, 3},   {6, 3},   {9, 3},  {12, 0},
                                                  {15, 9}, {18, 12}, {21, 15}, {24, 18}};
  for (const auto& [ag_at, obs_at] : slots) {
    for (int i = 0; i < 3; ++i) EXPECT_EQ(ag[ag_at + i], obs[obs_at + i]) << ag_at;
  }
}

TEST(ModularFetchTask, RewardBoundaries) {
  ModularFetchTask task(Config(kFour), kArm, kG0);
  std::vector<float> ag(15, 0.0f);
  const float goal[3] = {1.3f, 0.7f, 0.5f};
  auto set = [&](int at, double dx, double dz = 0.0) {
    ag[at] = goal[0] + static_cast<float>(dx);
    ag[at + 1] = goal[1];
    ag[at + 2] = goal[2] + static_cast<float>(dz);
  };
  for (int module : {0, 1, 2}) {
    const int at = task.layout().modules[module].ag_offset;
    set(at, 0.0499);
    EXPECT_EQ(task.Reward(module, ag.data(), goal), 0.0f) << module;
    set(at, 0.0501);
    EXPECT_EQ(task.Reward(module, ag.data(), goal), -1.0f) << module;
  }
  // Stack: the cube within 0.05 of the goal and the gripper at least 1.2 × 0.05 away.
  set(9, 0.0, 0.0499);
  set(12, 0.0, 0.0601);
  EXPECT_EQ(task.Reward(3, ag.data(), goal), 0.0f);
  set(12, 0.0, 0.0599);
  EXPECT_EQ(task.Reward(3, ag.data(), goal), -1.0f);  // still holding it
  set(9, 0.0, 0.0501);
  set(12, 0.0, 0.2);
  EXPECT_EQ(task.Reward(3, ag.data(), goal), -1.0f);
}

TEST(ModularFetchTask, GoalSamplesStayInTheirRanges) {
  ModularFetchTask task(Config(kEight), kArm, kG0);
  const arm::ArmObservation scene = DistinctScene(2);
  std::vector<float> obs(64), goal(3);
  task.Observe(scene, obs.data());
  const double h = 0.42599082;
  engine::Rng rng(2, "goals");
  for (int i = 0; i < 5000; ++i) {
    for (int m = 0; m < 8; ++m) {
      task.SampleGoal(m, rng, obs.data(), goal.data());
      if (m == 3) {  // Stack: on cube 2
        EXPECT_NEAR(goal[0], scene.cubes[1].position_m[0], 1e-6);
        EXPECT_NEAR(goal[2], h + 0.05, 1e-6);
        continue;
      }
      EXPECT_LE(std::abs(goal[0] - kG0.x()), 0.15 + 1e-6);
      EXPECT_LE(std::abs(goal[1] - kG0.y()), 0.15 + 1e-6);
      if (m == 0 || m == 2) {
        EXPECT_GE(goal[2], h - 1e-6);
        EXPECT_LE(goal[2], h + 0.45 + 1e-6);
      } else {
        EXPECT_NEAR(goal[2], h, 1e-6);  // push goals lie on the table (reference Q13)
      }
    }
  }
}

TEST(ModularFetchTask, StackGoalFollowsCubeTwo) {
  ModularFetchTask task(Config(kFour), kArm, kG0);
  arm::ArmObservation scene = DistinctScene(2);
  std::vector<float> obs(55), goal(3);
  task.Observe(scene, obs.data());
  engine::Rng rng(3, "goal");
  task.SampleGoal(3, rng, obs.data(), goal.data());
  scene.cubes[1].position_m[0] += 0.07;
  task.Observe(scene, obs.data());
  task.TrackGoal(3, obs.data(), goal.data());
  EXPECT_NEAR(goal[0], scene.cubes[1].position_m[0], 1e-6);
}

TEST(ModularFetchTask, CubePlacementFollowsTheReferenceRules) {
  ModularFetchTask task(Config(kFour), kArm, kG0);
  engine::Rng rng(4, "placement");
  for (int i = 0; i < 2000; ++i) {
    const std::vector<arm::CubePlacement> placements = task.SampleCubePlacement(rng);
    ASSERT_EQ(placements.size(), 2u);
    std::vector<Eigen::Vector2d> xy;
    for (const arm::CubePlacement& p : placements) {
      EXPECT_EQ(p.yaw_rad, 0.0);
      xy.emplace_back(p.x_m, p.y_m);
      EXPECT_LE((xy.back() - kG0.head<2>()).cwiseAbs().maxCoeff(), 0.15);
      EXPECT_GE((xy.back() - kG0.head<2>()).norm(), 0.1);
    }
    EXPECT_GE((xy[0] - xy[1]).norm(), 0.1);
  }
}

TEST(ModularFetchTask, DistractorsWalkWithoutCollidingAndStayOutOfReach) {
  ModularFetchTask task(Config(kEight), kArm, kG0);
  const arm::ArmObservation scene = DistinctScene(2);
  engine::Rng rng(5, "walk");
  double moved = 0;
  for (int episode = 0; episode < 200; ++episode) {
    task.ResetDistractors(rng, scene);
    for (int t = 0; t < 50; ++t) {
      const std::vector<Eigen::Vector3d> before = task.distractors();
      task.WalkDistractors(rng, scene);
      for (int k = 0; k < 4; ++k) {
        moved += (task.distractors()[k] - before[k]).norm();
        EXPECT_GT(task.distractors()[k].x(), 1.49 + 0.05);  // the goals' x ends at 1.49
        for (int j = 0; j < k; ++j) {
          EXPECT_GE((task.distractors()[k] - task.distractors()[j]).head<2>().norm(), 0.05);
        }
      }
    }
  }
  EXPECT_NEAR(moved / (200 * 50 * 4), 0.005 * std::sqrt(M_PI / 2), 0.0005);  // E|N(0, σ²I₂)|
}

TEST(ModularFetchTask, PerturbationShiftsOnlyTheChosenCubeFromItsEpisode) {
  ModularFetchConfig config = Config(kFour);
  PerturbationConfig p;
  p.at_episode = 250;
  p.object = "cube2";
  p.shift = {0.05, 0.0, 0.0};
  config.perturbation = {p};
  ModularFetchTask perturbed(config, kArm, kG0), clean(Config(kFour), kArm, kG0);
  const arm::ArmObservation scene = DistinctScene(2);
  for (int64_t episode : {249, 250, 100000}) {
    perturbed.SetEpisode(episode);
    std::vector<float> a(55), b(55);
    perturbed.Observe(scene, a.data());
    clean.Observe(scene, b.data());
    for (int i = 0; i < 55; ++i) {
      const bool cube2_position = (i == 6) || (i == 15);  // absolute and relative x of cube 2
      const double expected = (episode >= 250 && cube2_position) ? 0.05 : 0.0;
      EXPECT_NEAR(a[i] - b[i], expected, 1e-6) << "index " << i << " episode " << episode;
    }
  }
}

// The observed velocities are displacements per env step and the Stack goal sits one cube above
// cube 2: both follow the arm's config rather than fixed numbers.
TEST(ModularFetchTask, EnvStepAndCubeSizeComeFromTheArmConfig) {
  arm::FetchArmConfig arm;
  arm.substeps = 10;            // a 0.02 s env step
  arm.cube_half_size_m = 0.03;  // 6 cm cubes
  ModularFetchTask task(Config(kFour), arm, kG0), reference(Config(kFour), kArm, kG0);
  const arm::ArmObservation scene = DistinctScene(2);
  std::vector<float> obs(55), obs_reference(55);
  task.Observe(scene, obs.data());
  reference.Observe(scene, obs_reference.data());
  const int grip_velp = 48;  // after 13 positions, 9 relative positions, rotations, velocities
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(obs[grip_velp + i], scene.grip_velocity_mps[i] * 0.02, 1e-7);
    EXPECT_NEAR(obs_reference[grip_velp + i], scene.grip_velocity_mps[i] * 0.04, 1e-7);
  }
  std::vector<float> goal(3), goal_reference(3);
  engine::Rng a(2, "goal"), b(2, "goal");
  task.SampleGoal(3, a, obs.data(), goal.data());
  reference.SampleGoal(3, b, obs_reference.data(), goal_reference.data());
  EXPECT_NEAR(goal[2], 0.42599082 + 0.06, 1e-6);
  EXPECT_NEAR(goal_reference[2], 0.42599082 + 0.05, 1e-6);
}

TEST(ModularFetchTask, FingerSlotsAreTheLastTwoEntries) {
  const ModularFetchTask four(Config(kFour), kArm, kG0), eight(Config(kEight), kArm, kG0);
  EXPECT_EQ(four.obs_finger(0), 53);
  EXPECT_EQ(four.obs_finger(1), 54);
  EXPECT_EQ(eight.obs_finger(1), 63);
}

TEST(MatToEuler, MatchesGymConventions) {
  EXPECT_TRUE(MatToEuler(Eigen::Matrix3d::Identity()).isZero());
  const Eigen::Matrix3d yaw = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_TRUE(MatToEuler(yaw).isApprox(Eigen::Vector3d(0, 0, 0.3), 1e-12));
  const Eigen::Matrix3d roll = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_TRUE(MatToEuler(roll).isApprox(Eigen::Vector3d(0.2, 0, 0), 1e-12));
}

// The high level's goal map must stand for the same goals SampleGoal draws: the same three
// uniforms through offset + scale·u give SampleGoal's goal, for every module kind of both
// variants, and the goal stays inside the module's goal range for u on the cube's corners.
TEST(ModularFetchTask, GoalMapReproducesSampleGoal) {
  for (const Variant variant : {Variant::kV5, Variant::kV3}) {
    ModularFetchConfig config =
        Config(variant == Variant::kV5
                   ? kEight
                   : std::vector<std::string>{"reach", "push", "pick_place_above", "push_cube3"});
    config.variant = variant;
    const ModularFetchTask task(config, kArm, kG0);
    std::vector<float> obs(task.layout().obs_dim);
    task.Observe(DistinctScene(config.num_simulated_cubes()), obs.data());
    for (int m = 0; m < task.layout().num_modules(); ++m) {
      for (uint64_t i = 0; i < 20; ++i) {
        engine::Rng sample_rng(7, "goal", i), u_rng(7, "goal", i);
        float goal[3], offset[3], scale[3];
        task.SampleGoal(m, sample_rng, obs.data(), goal);
        task.GoalMap(m, obs.data(), offset, scale);
        for (int d = 0; d < 3; ++d) {
          const double u = u_rng.Uniform(-1.0, 1.0);
          EXPECT_NEAR(offset[d] + scale[d] * u, goal[d], 2e-6)
              << engine::ChoiceName(variant, kVariantNames) << " module " << m;
        }
      }
      float offset[3], scale[3];
      task.GoalMap(m, obs.data(), offset, scale);
      for (int d = 0; d < 2; ++d) {  // xy: g0 ± target range, or cube 2's xy (scale 0)
        EXPECT_TRUE(scale[d] == 0.0f || std::abs(scale[d] - 0.15f) < 1e-6) << m;
        if (scale[d] > 0) {
          EXPECT_NEAR(offset[d], kG0[d], 1e-6);
        }
      }
      EXPECT_GE(scale[2], 0.0f);
      EXPECT_GE(offset[2] - scale[2], config.height_offset_m - 1e-6);  // never below the table
    }
  }
}

}  // namespace
}  // namespace im3hrl::sim::task
