#include "kinetune/toolbox/plant/mujoco_plant.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <numbers>

#include "kinetune/toolbox/plant/robot_mjcf.h"

namespace kinetune::toolbox {

namespace {

// MuJoCo's default warning handler prints to stdout (where `kinetune evaluate` writes its JSON)
// and appends to MUJOCO_LOG.TXT in the working folder; the sessions read the warnings from
// mjData instead, so the handler is silenced once, before the first model is loaded.
void SilenceMujocoWarnings() {
  static const bool silenced = [] {
    mju_user_warning = [](const char*) {};
    return true;
  }();
  (void)silenced;
}

// MuJoCo 2.2 does not say that its XML compiler may run on several threads at once; robustness
// builds a plant per run from every worker, so the loads take turns (a load is milliseconds,
// a rollout on the plant a large fraction of a second).
std::mutex& LoadMutex() {
  static std::mutex mutex;
  return mutex;
}

// One line: MuJoCo's messages may hold newlines.
std::string OneLine(std::string text) {
  std::replace(text.begin(), text.end(), '\n', ' ');
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};

}  // namespace

struct MujocoPlant::Model {
  std::unique_ptr<mjModel, ModelDeleter> model;
  PlantConfig config;
  std::string mjcf;
  double command_radius_m = 0;   // the nominal radius: a command's speed to a turn rate
  double wheel_radius[2] = {0, 0};  // the wheels' own: a turn rate to their speed, and slip
  PlantGeometry geometry;        // as read from the loaded model
  int actuator[2] = {-1, -1};    // right, left
  int wheel_qpos[2] = {-1, -1};  // the wheels' hinge angles in qpos
  int wheel_dof[2] = {-1, -1};
  int wheel_body[2] = {-1, -1};
  int chassis_body = -1;
  int chassis_qpos = -1;         // the free joint's 7 numbers: x y z, quaternion w x y z
  double torque_limit[2] = {std::numeric_limits<double>::infinity(),
                            std::numeric_limits<double>::infinity()};
};

namespace {

// The wheels' geometry as the loaded model has it (PlantGeometry, mujoco_plant.h).
void ReadGeometry(MujocoPlant::Model& m) {
  const mjModel* mm = m.model.get();
  mjData* d = mj_makeData(mm);
  mj_forward(mm, d);
  const mjtNum* a = d->xpos + 3 * m.wheel_body[0];
  const mjtNum* b = d->xpos + 3 * m.wheel_body[1];
  m.geometry.axle_length_m = std::sqrt((a[0] - b[0]) * (a[0] - b[0]) +
                                       (a[1] - b[1]) * (a[1] - b[1]) +
                                       (a[2] - b[2]) * (a[2] - b[2]));
  mj_deleteData(d);
  for (int w = 0; w < 2; ++w) {
    m.geometry.wheel_radius_m[w] = std::numeric_limits<double>::quiet_NaN();
    for (int g = 0; g < mm->ngeom; ++g) {
      if (mm->geom_bodyid[g] != m.wheel_body[w]) continue;
      if (mm->geom_type[g] == mjGEOM_SPHERE || mm->geom_type[g] == mjGEOM_CYLINDER) {
        m.geometry.wheel_radius_m[w] = mm->geom_size[3 * g];
        break;
      }
    }
  }
}

// Loads `mjcf` text (file == "") or the file, and finds the names; throws ConfigError.
std::shared_ptr<const MujocoPlant::Model> Load(const std::string& mjcf, const std::string& file,
                                               const models::DiffDriveParams& robot,
                                               const PlantConfig& config,
                                               const std::array<double, 2>& wheel_radius) {
  SilenceMujocoWarnings();
  const std::string source = file.empty() ? "plant '" + config.name + "'" : file;
  char error[1000] = "";
  mjModel* loaded = nullptr;
  if (file.empty()) {
    // The generated text goes through a virtual file: MuJoCo 2.2 loads XML from files only.
    auto vfs = std::make_unique<mjVFS>();
    mj_defaultVFS(vfs.get());
    const char* name = "kinetune_robot.xml";
    if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(mjcf.size())) != 0) {
      throw ConfigError(source + ": MuJoCo could not hold the generated MJCF");
    }
    const int i = mj_findFileVFS(vfs.get(), name);
    std::memcpy(vfs->filedata[i], mjcf.data(), mjcf.size());
    {
      std::lock_guard<std::mutex> lock(LoadMutex());
      loaded = mj_loadXML(name, vfs.get(), error, sizeof error);
    }
    mj_deleteVFS(vfs.get());
  } else {
    std::lock_guard<std::mutex> lock(LoadMutex());
    loaded = mj_loadXML(file.c_str(), nullptr, error, sizeof error);
  }
  if (loaded == nullptr) throw ConfigError(source + ": MuJoCo: " + OneLine(error));
  auto m = std::make_shared<MujocoPlant::Model>();
  m->model.reset(loaded);
  m->config = config;
  m->mjcf = mjcf;
  m->command_radius_m = robot.wheel_radius_m;
  m->wheel_radius[0] = wheel_radius[0];
  m->wheel_radius[1] = wheel_radius[1];
  const mjModel* mm = loaded;
  const std::string* names[2] = {&config.right_actuator, &config.left_actuator};
  const char* fields[2] = {"right_actuator", "left_actuator"};
  for (int w = 0; w < 2; ++w) {
    const int a = mj_name2id(mm, mjOBJ_ACTUATOR, names[w]->c_str());
    if (a < 0) {
      throw ConfigError(source + ": " + fields[w] + " = \"" + *names[w] +
                        "\"; must name an actuator of the MJCF (it has none of that name)");
    }
    const int joint = mm->actuator_trnid[2 * a];
    if (mm->actuator_trntype[a] != mjTRN_JOINT || mm->jnt_type[joint] != mjJNT_HINGE) {
      throw ConfigError(source + ": " + fields[w] + " = \"" + *names[w] +
                        "\"; must be an actuator on a hinge joint (the wheel)");
    }
    m->actuator[w] = a;
    m->wheel_qpos[w] = mm->jnt_qposadr[joint];
    m->wheel_dof[w] = mm->jnt_dofadr[joint];
    m->wheel_body[w] = mm->jnt_bodyid[joint];
    if (mm->actuator_forcelimited[a]) {
      m->torque_limit[w] = std::max(std::abs(mm->actuator_forcerange[2 * a]),
                                    std::abs(mm->actuator_forcerange[2 * a + 1]));
    }
  }
  if (m->actuator[0] == m->actuator[1]) {
    throw ConfigError(source + ": left_actuator = \"" + config.left_actuator +
                      "\"; must differ from right_actuator");
  }
  m->chassis_body = mj_name2id(mm, mjOBJ_BODY, config.chassis_body.c_str());
  if (m->chassis_body < 0) {
    throw ConfigError(source + ": chassis_body = \"" + config.chassis_body +
                      "\"; must name a body of the MJCF (it has none of that name)");
  }
  const int first_joint = mm->body_jntadr[m->chassis_body];
  if (first_joint < 0 || mm->jnt_type[first_joint] != mjJNT_FREE) {
    throw ConfigError(source + ": chassis_body = \"" + config.chassis_body +
                      "\"; must be a body with a free joint (the robot's pose)");
  }
  m->chassis_qpos = mm->jnt_qposadr[first_joint];
  ReadGeometry(*m);
  return m;
}

}  // namespace

MujocoPlant::MujocoPlant(std::shared_ptr<const Model> model) : model_(std::move(model)) {}

MujocoPlant::MujocoPlant(const models::DiffDriveParams& robot, const PlantConfig& config) {
  std::string error;
  if (!config.IsValid(&error)) throw ConfigError("plant '" + config.name + "': " + error);
  if (!robot.IsValid(&error)) throw ConfigError(error);
  const std::array<double, 2> nominal{robot.wheel_radius_m, robot.wheel_radius_m};
  model_ = config.mjcf_file.empty()
               ? Load(RobotMjcf(robot, config), "", robot, config, nominal)
               : Load("", config.mjcf_file, robot, config, nominal);
}

MujocoPlant::MujocoPlant(const models::DiffDriveParams& robot, const PlantConfig& config,
                         const PlantGeometry& real) {
  std::string error;
  if (!config.IsValid(&error)) throw ConfigError("plant '" + config.name + "': " + error);
  if (!config.mjcf_file.empty()) {
    throw ConfigError("plant '" + config.name + "': a user's MJCF file has its own geometry; "
                      "only a generated robot takes a real robot's axle and wheel radii");
  }
  models::DiffDriveParams geometry = robot;
  geometry.axle_length_m = real.axle_length_m;
  for (const double r : real.wheel_radius_m) {
    geometry.wheel_radius_m = r;
    if (!geometry.IsValid(&error)) throw ConfigError(error);
  }
  geometry.wheel_radius_m = robot.wheel_radius_m;
  if (!geometry.IsValid(&error)) throw ConfigError(error);
  model_ = Load(RobotMjcf(geometry, config, real.wheel_radius_m), "", robot, config,
                real.wheel_radius_m);
}

MujocoPlant MujocoPlant::FromMjcfText(const std::string& mjcf, const models::DiffDriveParams& robot,
                                      const PlantConfig& config) {
  return MujocoPlant(
      Load(mjcf, "", robot, config, {robot.wheel_radius_m, robot.wheel_radius_m}));
}

MujocoPlant::~MujocoPlant() = default;
MujocoPlant::MujocoPlant(MujocoPlant&&) noexcept = default;
MujocoPlant& MujocoPlant::operator=(MujocoPlant&&) noexcept = default;

std::unique_ptr<MujocoSession> MujocoPlant::NewSession() const {
  return std::make_unique<MujocoSession>(model_);
}

double MujocoPlant::physics_step_s() const { return model_->model->opt.timestep; }

int MujocoPlant::StepsPerPeriod(double dt_s) const {
  const double h = physics_step_s();
  const double n = std::round(dt_s / h);
  if (!(n >= 1) || std::abs(n * h - dt_s) > 1e-9 * dt_s || n > 1e7) {
    throw ConfigError("plant '" + model_->config.name + "': the control period dt_s = " +
                      std::to_string(dt_s) + " must be a whole number of physics steps of " +
                      std::to_string(h) + " s");
  }
  return static_cast<int>(n);
}

const PlantConfig& MujocoPlant::config() const { return model_->config; }
const std::string& MujocoPlant::mjcf() const { return model_->mjcf; }
const PlantGeometry& MujocoPlant::geometry() const { return model_->geometry; }

// ---- session ----------------------------------------------------------------------------------

struct MujocoSession::State {
  mjData* data = nullptr;
  double theta = 0;  // the unwrapped heading of the last measured pose
  bool failed = false;
  ~State() {
    if (data != nullptr) mj_deleteData(data);
  }
};

MujocoSession::MujocoSession(std::shared_ptr<const MujocoPlant::Model> model)
    : model_(std::move(model)), state_(std::make_unique<State>()) {
  state_->data = mj_makeData(model_->model.get());
  DoReset({0.0, 0.0, 0.0});
}

MujocoSession::~MujocoSession() = default;

void MujocoSession::DoReset(const models::Pose<double>& start) {
  const mjModel* m = model_->model.get();
  mjData* d = state_->data;
  mj_resetData(m, d);
  mjtNum* q = d->qpos + model_->chassis_qpos;
  q[0] = start.x;
  q[1] = start.y;
  // The model's own orientation turned by the start heading about the vertical.
  const mjtNum yaw[4] = {std::cos(0.5 * start.theta), 0, 0, std::sin(0.5 * start.theta)};
  mjtNum turned[4];
  mju_mulQuat(turned, yaw, q + 3);
  mju_copy(q + 3, turned, 4);
  mj_forward(m, d);
  state_->theta = start.theta;
  state_->failed = false;
}

models::PlantStep MujocoSession::DoStep(const models::WheelSpeeds<double>& command, double dt_s) {
  const MujocoPlant::Model& pm = *model_;
  const mjModel* m = pm.model.get();
  mjData* d = state_->data;
  models::PlantStep step;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto fail = [&] {
    state_->failed = true;
    step.ok = false;
    step.pose = {nan, nan, nan};
    step.wheels = {nan, nan};
    step.mean_torque_nm = {nan, nan};
    step.torque_saturated_fraction = nan;
    step.max_slip_mps = nan;
    return step;
  };
  if (state_->failed || !std::isfinite(command.right) || !std::isfinite(command.left)) {
    return fail();
  }
  const double r = pm.command_radius_m;
  d->ctrl[pm.actuator[0]] = command.right / r;
  d->ctrl[pm.actuator[1]] = command.left / r;
  const double phi0[2] = {d->qpos[pm.wheel_qpos[0]], d->qpos[pm.wheel_qpos[1]]};
  const int n = static_cast<int>(std::lround(dt_s / m->opt.timestep));
  double torque_sum[2] = {0, 0};
  int saturated = 0;
  double max_slip = 0;
  for (int i = 0; i < n; ++i) {
    mj_step(m, d);
    if (d->warning[mjWARN_BADQACC].number > 0) return fail();
    for (int w = 0; w < 2; ++w) {
      const double torque = d->actuator_force[pm.actuator[w]];
      torque_sum[w] += torque;
      if (std::abs(torque) >= pm.torque_limit[w] * (1 - 1e-9)) ++saturated;
      // The wheel's material point at the floor, under its centre: v + omega x (0, 0, -r),
      // from the velocities of the step's forward pass (world orientation).
      mjtNum v[6];
      mj_objectVelocity(m, d, mjOBJ_BODY, pm.wheel_body[w], v, 0);
      const double slip_x = v[3] - v[1] * pm.wheel_radius[w];
      const double slip_y = v[4] + v[0] * pm.wheel_radius[w];
      max_slip = std::max(max_slip, std::hypot(slip_x, slip_y));
    }
  }
  const mjtNum* q = d->qpos + pm.chassis_qpos;
  const double w = q[3], x = q[4], y = q[5], z = q[6];
  const double yaw = std::atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z));
  state_->theta += std::remainder(yaw - state_->theta, 2 * std::numbers::pi);
  step.pose = {q[0], q[1], state_->theta};
  step.wheels = {(d->qpos[pm.wheel_qpos[0]] - phi0[0]) * pm.wheel_radius[0] / dt_s,
                 (d->qpos[pm.wheel_qpos[1]] - phi0[1]) * pm.wheel_radius[1] / dt_s};
  step.mean_torque_nm = {torque_sum[0] / n, torque_sum[1] / n};
  step.torque_saturated_fraction = saturated / (2.0 * n);
  step.max_slip_mps = max_slip;
  if (!std::isfinite(step.pose.x) || !std::isfinite(step.pose.y) || !std::isfinite(yaw)) {
    return fail();
  }
  return step;
}

double MujocoSession::AxleHeight() const {
  return state_->data->qpos[model_->chassis_qpos + 2];
}

std::array<double, 2> MujocoSession::FloorLoads() const {
  const mjModel* m = model_->model.get();
  mjData* d = state_->data;
  std::array<double, 2> load{0, 0};
  for (int i = 0; i < d->ncon; ++i) {
    mjtNum f[6];
    mj_contactForce(m, d, i, f);
    const int b1 = m->geom_bodyid[d->contact[i].geom1];
    const int b2 = m->geom_bodyid[d->contact[i].geom2];
    const bool wheel = b1 == model_->wheel_body[0] || b1 == model_->wheel_body[1] ||
                       b2 == model_->wheel_body[0] || b2 == model_->wheel_body[1];
    load[wheel ? 0 : 1] += f[0];
  }
  return load;
}

double MujocoSession::Weight() const {
  const mjModel* m = model_->model.get();
  return m->body_subtreemass[model_->chassis_body] * std::abs(m->opt.gravity[2]);
}

double MujocoSession::WheelPenetration() const {
  const mjModel* m = model_->model.get();
  mjData* d = state_->data;
  double depth = 0;
  for (int i = 0; i < d->ncon; ++i) {
    const int b1 = m->geom_bodyid[d->contact[i].geom1];
    const int b2 = m->geom_bodyid[d->contact[i].geom2];
    for (int w = 0; w < 2; ++w) {
      if (b1 == model_->wheel_body[w] || b2 == model_->wheel_body[w]) {
        depth = std::max(depth, -static_cast<double>(d->contact[i].dist));
      }
    }
  }
  return depth;
}

}  // namespace kinetune::toolbox
