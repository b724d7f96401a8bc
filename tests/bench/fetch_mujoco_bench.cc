// tests/bench/fetch_mujoco_bench.cc — the MuJoCo 2.2.2 reference side of `im3hrl bench env`.
// Re-implements the Gymnasium-Robotics Fetch env loop in C on the PickAndPlace XML
// (docs/physics.md): _env_setup (10 × 20 substeps toward the fixed mocap target),
// then env steps of mocap re-snap + 0.05·a, finger ctrl = qpos + a3, 20 × mj_step, and the
// observation reads of _get_obs; an episode reset (restore qpos/qvel/time, place the object)
// every 50 steps. A benchmark-only program: nothing in the engine links MuJoCo.
//   fetch_mujoco_bench --model XML [--steps N] [--seed S]   → "env_steps_per_s=...
//   us_per_env_step=..." fetch_mujoco_bench --model XML --trace ACTIONS.csv       → grip x,y,z and
//   fingers per env step fetch_mujoco_bench --model XML --info                    → g0 and
//   gripper_link invweight0
#include <mujoco/mujoco.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

constexpr int kSubsteps = 20;
constexpr int kEpisodeSteps = 50;

struct Fetch {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  int grip_site = -1, object_site = -1, gripper_body = -1, object_joint = -1;
  std::vector<mjtNum> qpos0, qvel0;
  mjtNum time0 = 0;
  mjtNum g0[3] = {0, 0, 0};
};

int Id(const mjModel* m, int type, const char* name) {
  const int id = mj_name2id(m, type, name);
  if (id < 0) {
    std::fprintf(stderr, "fetch_mujoco_bench: the model has no %s\n", name);
    std::exit(2);
  }
  return id;
}

void SetJointQpos(Fetch& f, const char* joint, const mjtNum* values, int n) {
  const int adr = f.m->jnt_qposadr[Id(f.m, mjOBJ_JOINT, joint)];
  for (int i = 0; i < n; ++i) f.d->qpos[adr + i] = values[i];
}

// robot_env.py / fetch_env.py: initial_qpos, reset_mocap_welds, mocap target, 10 env steps.
void EnvSetup(Fetch& f) {
  const mjtNum s0 = 0.405, s1 = 0.48, s2 = 0;
  SetJointQpos(f, "robot0:slide0", &s0, 1);
  SetJointQpos(f, "robot0:slide1", &s1, 1);
  SetJointQpos(f, "robot0:slide2", &s2, 1);
  const mjtNum object[7] = {1.25, 0.53, 0.4, 1, 0, 0, 0};
  SetJointQpos(f, "object0:joint", object, 7);
  for (int i = 0; i < f.m->neq; ++i) {
    if (f.m->eq_type[i] == mjEQ_WELD) {
      const mjtNum reset[7] = {0, 0, 0, 0, 0, 0, 1};
      std::memcpy(f.m->eq_data + mjNEQDATA * i, reset, sizeof(reset));
    }
  }
  mj_forward(f.m, f.d);
  const mjtNum* grip = f.d->site_xpos + 3 * f.grip_site;
  f.d->mocap_pos[0] = grip[0] - 0.498;
  f.d->mocap_pos[1] = grip[1] + 0.005;
  f.d->mocap_pos[2] = grip[2] - 0.431 + 0.2;  // gripper_extra_height 0.2
  const mjtNum quat[4] = {1, 0, 1, 0};
  std::memcpy(f.d->mocap_quat, quat, sizeof(quat));
  for (int k = 0; k < 10 * kSubsteps; ++k) mj_step(f.m, f.d);
  std::memcpy(f.g0, f.d->site_xpos + 3 * f.grip_site, sizeof(f.g0));
  f.qpos0.assign(f.d->qpos, f.d->qpos + f.m->nq);
  f.qvel0.assign(f.d->qvel, f.d->qvel + f.m->nv);
  f.time0 = f.d->time;
}

// _reset_sim of the -v4 env, with the object at g0 + offset.
void Reset(Fetch& f, double dx, double dy) {
  mj_resetData(f.m, f.d);
  std::memcpy(f.d->qpos, f.qpos0.data(), sizeof(mjtNum) * f.m->nq);
  std::memcpy(f.d->qvel, f.qvel0.data(), sizeof(mjtNum) * f.m->nv);
  f.d->time = f.time0;
  const int adr = f.m->jnt_qposadr[f.object_joint];
  f.d->qpos[adr] = f.g0[0] + dx;
  f.d->qpos[adr + 1] = f.g0[1] + dy;
  mj_forward(f.m, f.d);
}

// _set_action + mj_step × 20 + the reads of _get_obs.
double Step(Fetch& f, const double a_in[4], std::vector<mjtNum>& jac) {
  double a[4];
  for (int i = 0; i < 4; ++i) a[i] = std::fmax(-1.0, std::fmin(1.0, a_in[i]));
  for (int i = 0; i < f.m->nu; ++i) {  // ctrl_set_action: position actuators, ctrl = q + a3
    const int adr = f.m->jnt_qposadr[f.m->actuator_trnid[2 * i]];
    f.d->ctrl[i] = f.d->qpos[adr] + a[3];
  }
  // mocap_set_action: re-snap to the gripper body, then add the deltas.
  const mjtNum* xpos = f.d->xpos + 3 * f.gripper_body;
  const mjtNum* xquat = f.d->xquat + 4 * f.gripper_body;
  for (int k = 0; k < 3; ++k) f.d->mocap_pos[k] = xpos[k] + 0.05 * a[k];
  const mjtNum dq[4] = {1, 0, 1, 0};
  for (int k = 0; k < 4; ++k) f.d->mocap_quat[k] = xquat[k] + dq[k];
  for (int k = 0; k < kSubsteps; ++k) mj_step(f.m, f.d);
  // Observation reads: site positions and orientation, velocities through site Jacobians.
  double checksum = 0;
  for (int site : {f.grip_site, f.object_site}) {
    mj_jacSite(f.m, f.d, jac.data(), jac.data() + 3 * f.m->nv, site);
    for (int r = 0; r < 6; ++r) {
      double v = 0;
      for (int c = 0; c < f.m->nv; ++c) v += jac[r * f.m->nv + c] * f.d->qvel[c];
      checksum += v;
    }
    checksum += f.d->site_xpos[3 * site] + f.d->site_xmat[9 * site];
  }
  return checksum;
}

uint64_t Next(uint64_t& s) {  // xorshift64*: the actions only need to be well spread
  s ^= s >> 12;
  s ^= s << 25;
  s ^= s >> 27;
  return s * 2685821657736338717ull;
}
double Uniform(uint64_t& s) { return (Next(s) >> 11) * 0x1.0p-53 * 2 - 1; }

int Usage() {
  std::fprintf(stderr,
               "usage: fetch_mujoco_bench --model XML [--steps N] [--seed S] | --trace CSV | "
               "--info\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string model_path, trace_path;
  long steps = 1000;
  uint64_t seed = 1;
  bool info = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--model" && has_value)
      model_path = argv[++i];
    else if (arg == "--steps" && has_value)
      steps = std::atol(argv[++i]);
    else if (arg == "--seed" && has_value)
      seed = std::strtoull(argv[++i], nullptr, 10) + 1;
    else if (arg == "--trace" && has_value)
      trace_path = argv[++i];
    else if (arg == "--info")
      info = true;
    else
      return Usage();
  }
  if (model_path.empty() || steps < 1) return Usage();
  char error[1000] = "";
  Fetch f;
  f.m = mj_loadXML(model_path.c_str(), nullptr, error, sizeof(error));
  if (f.m == nullptr) {
    std::fprintf(stderr, "fetch_mujoco_bench: cannot load %s: %s\n", model_path.c_str(), error);
    return 2;
  }
  f.d = mj_makeData(f.m);
  f.grip_site = Id(f.m, mjOBJ_SITE, "robot0:grip");
  f.object_site = Id(f.m, mjOBJ_SITE, "object0");
  f.gripper_body = Id(f.m, mjOBJ_BODY, "robot0:gripper_link");
  f.object_joint = Id(f.m, mjOBJ_JOINT, "object0:joint");
  EnvSetup(f);
  std::vector<mjtNum> jac(6 * f.m->nv);

  if (info) {
    std::printf("g0 %.8f %.8f %.8f\n", f.g0[0], f.g0[1], f.g0[2]);
    std::printf("gripper_link invweight0 translation %.6f rotation %.6f\n",
                f.m->body_invweight0[2 * f.gripper_body],
                f.m->body_invweight0[2 * f.gripper_body + 1]);
    return 0;
  }
  if (!trace_path.empty()) {
    std::ifstream in(trace_path);
    if (!in) {
      std::fprintf(stderr, "fetch_mujoco_bench: cannot open %s\n", trace_path.c_str());
      return 2;
    }
    Reset(f, 0.1, 0.1);
    std::printf("step,grip_x,grip_y,grip_z,finger_r,finger_l,object_x,object_y,object_z\n");
    std::string line;
    int step = 0;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#' ||
          !(std::isdigit(line[0]) || line[0] == '-' || line[0] == '+' || line[0] == '.'))
        continue;
      double a[4] = {0, 0, 0, 0};
      std::stringstream row(line);
      std::string cell;
      for (int k = 0; k < 4 && std::getline(row, cell, ','); ++k) a[k] = std::atof(cell.c_str());
      Step(f, a, jac);
      const mjtNum* g = f.d->site_xpos + 3 * f.grip_site;
      const mjtNum* o = f.d->site_xpos + 3 * f.object_site;
      const int r = f.m->jnt_qposadr[Id(f.m, mjOBJ_JOINT, "robot0:r_gripper_finger_joint")];
      const int l = f.m->jnt_qposadr[Id(f.m, mjOBJ_JOINT, "robot0:l_gripper_finger_joint")];
      std::printf("%d,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", ++step, g[0], g[1], g[2],
                  f.d->qpos[r], f.d->qpos[l], o[0], o[1], o[2]);
    }
    return 0;
  }

  uint64_t rng = 0x9E3779B97F4A7C15ull * seed;
  double checksum = 0;
  const auto start = std::chrono::steady_clock::now();
  for (long k = 0; k < steps; ++k) {
    if (k % kEpisodeSteps == 0) Reset(f, 0.15 * Uniform(rng), 0.15 * Uniform(rng));
    const double a[4] = {Uniform(rng), Uniform(rng), Uniform(rng), Uniform(rng)};
    checksum += Step(f, a, jac);
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("env_steps_per_s=%.1f us_per_env_step=%.1f steps=%ld checksum=%.3g\n",
              steps / seconds, 1e6 * seconds / steps, steps, checksum);
  mj_deleteData(f.d);
  mj_deleteModel(f.m);
  return 0;
}
