/// @file
/// The MuJoCo engine of the cell. The model is written by
/// io/world/cell_model.cpp; here it is compiled, its arm servoed (a PD law
/// with gravity compensation on motor actuators), its gripper driven by
/// position actuators with a force limit, its objects left to the physics,
/// and its cameras rendered offscreen through OSMesa.

#include "io/world/mujoco_cell.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <random>
#include <thread>

#include <GL/osmesa.h>
#include <mujoco/mujoco.h>

#include "io/robot/posture.hpp"
#include "io/vision/render.hpp"
#include "io/world/world.hpp"

namespace darwin::io {

namespace {

struct model_free {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct data_free {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

std::unique_ptr<mjModel, model_free> compile(const std::string& xml) {
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* name = "cell.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size())) != 0)
    throw world_error("the physics cell: MuJoCo's file system is full");
  const int k = mj_findFileVFS(vfs.get(), name);
  std::memcpy(vfs->filedata[k], xml.data(), xml.size());
  char err[1000] = "";
  mjModel* m = mj_loadXML(name, vfs.get(), err, sizeof err);
  mj_deleteVFS(vfs.get());
  if (m == nullptr)
    throw world_error(std::string("the physics cell's model does not compile: ")
                      + err);
  return std::unique_ptr<mjModel, model_free>(m);
}

Eigen::Isometry3d body_pose(const mjData* d, int b) {
  Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
  x.translation() =
    Eigen::Vector3d{d->xpos[3 * b], d->xpos[3 * b + 1], d->xpos[3 * b + 2]};
  const Eigen::Quaterniond q(d->xquat[4 * b], d->xquat[4 * b + 1],
                             d->xquat[4 * b + 2], d->xquat[4 * b + 3]);
  x.linear() = q.normalized().toRotationMatrix();
  return x;
}

// The offscreen renderer: an OSMesa context (software GL, no display) and
// MuJoCo's scene and render context over it.
struct renderer {
  OSMesaContext gl = nullptr;
  std::vector<unsigned char> buffer;
  int width = 0, height = 0;
  mjrContext con;
  mjvScene scene;
  mjvOption option;
  bool made = false;

  void make(mjModel* m, int w, int h) {
    if (made && w <= width && h <= height)
      return;
    free();
    if (gl == nullptr)
      gl = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
    if (gl == nullptr)
      throw world_error("the physics cell cannot render: no OSMesa context");
    width = std::max(w, 640);
    height = std::max(h, 480);
    buffer.assign(static_cast<std::size_t>(width) * height * 4, 0);
    current();
    m->vis.global.offwidth = width;
    m->vis.global.offheight = height;
    mjr_defaultContext(&con);
    mjr_makeContext(m, &con, mjFONTSCALE_100);
    mjr_setBuffer(mjFB_OFFSCREEN, &con);
    mjv_defaultScene(&scene);
    mjv_makeScene(m, &scene, 2000);
    mjv_defaultOption(&option);
    made = true;
  }
  void current() {
    if (!OSMesaMakeCurrent(gl, buffer.data(), GL_UNSIGNED_BYTE, width, height))
      throw world_error("the physics cell cannot render: OSMesa refused the "
                        "context");
  }
  // The context is current only while one frame renders: the cell lives
  // on the actor threads of a pool, and a thread left with a context
  // another thread destroyed (a cell of a node that stopped) crashed in
  // its next OSMesaMakeCurrent.
  static void release() {
    OSMesaMakeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0);
  }
  struct released {
    ~released() { release(); }
  };
  void free() {
    if (made) {
      released after;
      current();
      mjv_freeScene(&scene);
      mjr_freeContext(&con);
      made = false;
    }
  }
  ~renderer() {
    if (gl != nullptr) {
      try {
        free();
      } catch (...) {
      }
      OSMesaDestroyContext(gl);
    }
  }
};

class mujoco_cell : public cell {
public:
  mujoco_cell(const world& w, physics_options o)
    : desc_(w)
    , o_(o)
    , rng_(w.applied_faults().seed)
    , slip_p_(w.applied_faults().grasp_slip) {
    build(w, w.joints(), w.hand().max_opening_m / 2);
    // The objects come to rest on the table before anyone looks.
    for (int k = 0; k < static_cast<int>(0.2 / o_.timestep_s); ++k)
      step();
    time0_ = d_->time;
    refresh();
  }

  const robot_config& robot() const override { return desc_.robot(); }
  const hand_model& hand() const override { return desc_.hand(); }
  const table_model& table() const override { return desc_.table(); }
  const std::map<std::string, object_model>& models() const override {
    return desc_.models();
  }
  const object_model& model(const std::string& kind) const override {
    return desc_.model(kind);
  }
  const std::vector<world_object>& objects() const override { return objects_; }
  const world_object& object(const std::string& id) const override {
    for (const auto& x : objects_)
      if (x.id == id)
        return x;
    throw world_error("no object '" + id + "' in the cell");
  }

  Eigen::VectorXd joints() const override {
    Eigen::VectorXd q(static_cast<Eigen::Index>(arm_qpos_.size()));
    for (std::size_t i = 0; i < arm_qpos_.size(); ++i)
      q[static_cast<Eigen::Index>(i)] = d_->qpos[arm_qpos_[i]];
    return q;
  }
  Eigen::Isometry3d flange() const override {
    return body_pose(d_.get(), flange_body_);
  }
  Eigen::Isometry3d tool() const override {
    Eigen::Isometry3d t = flange();
    t.translation() += desc_.hand().finger_length_m * t.linear().col(2);
    return t;
  }

  void begin(const timed_trajectory& tr) override {
    const auto& chain = desc_.robot().chain;
    const auto n = static_cast<Eigen::Index>(chain.dof());
    moving_ = false;
    // The whole trajectory is checked before the arm moves.
    for (const auto& q : tr.q) {
      if (q.size() != n)
        throw world_error("a point has " + std::to_string(q.size())
                          + " joint values, the robot has "
                          + std::to_string(n));
      if (!chain.within_limits(q))
        throw world_error("the commanded point leaves the URDF limits of "
                          + desc_.robot().name);
    }
    tr_ = tr;
    segment_ = 1;
    segment_t_ = tr.t.empty() ? 0.0 : tr.t.front();
    track_ = 0;
    moving_ = true;
  }

  bool advance(double until_s) override {
    if (!moving_)
      return true;
    const double dt = o_.timestep_s;
    const bool has_qd = tr_.qd.size() == tr_.q.size();
    for (; segment_ < tr_.t.size(); ++segment_) {
      const std::size_t k = segment_;
      const auto& q = tr_.q[k];
      // Linear between the points, their velocities (or the chord's).
      const double t0 = tr_.t[k - 1], t1 = tr_.t[k];
      for (; segment_t_ < t1 - 1e-12; segment_t_ += dt) {
        if (segment_t_ >= until_s - 1e-12) {
          refresh();
          return false;
        }
        const double a = t1 > t0 ? (segment_t_ - t0) / (t1 - t0) : 1.0;
        hold_q_ = tr_.q[k - 1] + a * (q - tr_.q[k - 1]);
        hold_qd_ =
          has_qd
            ? Eigen::VectorXd(tr_.qd[k - 1] + a * (tr_.qd[k] - tr_.qd[k - 1]))
            : Eigen::VectorXd((q - tr_.q[k - 1]) / (t1 - t0));
        step();
        track_ = std::max(track_, (hold_q_ - joints()).cwiseAbs().maxCoeff());
      }
      if (k + 1 < tr_.t.size())
        segment_t_ = t1; // the next segment's start, as its own clock
    }
    if (!tr_.q.empty()) {
      hold_q_ = tr_.q.back();
      hold_qd_.setZero(hold_q_.size());
    }
    settle_arm();
    refresh();
    moving_ = false;
    return true;
  }

  void halt() override {
    if (!moving_)
      return;
    moving_ = false;
    hold_q_ = joints();
    hold_qd_.setZero(hold_q_.size());
    settle_arm();
    refresh();
  }

  bool moving() const noexcept override { return moving_; }
  double max_tracking_rad() const noexcept override { return track_; }

  gripper_reading close_gripper() override {
    weak_ = slip_p_ > 0
            && std::uniform_real_distribution<double>(0, 1)(rng_) < slip_p_;
    set_grip_force(weak_ ? 0.005 : o_.grip_force_n);
    fingers_target_ = 0;
    settle_fingers();
    refresh();
    auto g = gripper();
    if (weak_ && g.holding)
      ++slips_;
    return g;
  }

  release_outcome open_gripper() override {
    const std::string held = holding();
    fingers_target_ = desc_.hand().max_opening_m / 2;
    settle_fingers();
    settle_objects();
    set_grip_force(o_.grip_force_n);
    weak_ = false;
    refresh();
    release_outcome out;
    if (held.empty())
      return out;
    out.object = held;
    judge(object(held), out);
    return out;
  }

  gripper_reading gripper() const override {
    gripper_reading g;
    const auto& h = desc_.hand();
    g.opening_m = d_->qpos[finger_qpos_[0]] + d_->qpos[finger_qpos_[1]];
    g.object = holding();
    g.holding = !g.object.empty();
    const double f = 0.5
                     * (std::abs(d_->actuator_force[finger_act_[0]])
                        + std::abs(d_->actuator_force[finger_act_[1]]));
    // The motor current follows the force the fingers push with.
    g.current_a = h.empty_current_a
                  + (h.holding_current_a - h.empty_current_a)
                      * std::clamp(f / o_.grip_force_n, 0.0, 1.0);
    const double closure =
      std::clamp(1.0 - g.opening_m / h.max_opening_m, 0.0, 1.0);
    for (double c : h.closed_rad)
      g.joints_rad.push_back(closure * c);
    return g;
  }

  rgbd_frame grab(const camera& c, const render_options& opt) const override {
    auto& r = render_;
    renderer::released after;
    r.make(m_.get(), c.width, c.height);
    r.current();
    mjr_setBuffer(mjFB_OFFSCREEN, &r.con);
    // Our camera looks along +z with y down; MuJoCo's along -z, y up.
    const Eigen::Matrix3d R =
      c.base_from_camera.linear() * Eigen::Vector3d{1, -1, -1}.asDiagonal();
    const Eigen::Quaterniond q(R);
    const Eigen::Vector3d p = c.base_from_camera.translation();
    for (int i = 0; i < 3; ++i)
      m_->cam_pos[3 * view_cam_ + i] = p[i];
    m_->cam_quat[4 * view_cam_] = q.w();
    m_->cam_quat[4 * view_cam_ + 1] = q.x();
    m_->cam_quat[4 * view_cam_ + 2] = q.y();
    m_->cam_quat[4 * view_cam_ + 3] = q.z();
    m_->cam_fovy[view_cam_] =
      2 * std::atan(0.5 * c.height / c.fy) * 180.0 / M_PI;
    mj_camlight(m_.get(), d_.get());
    mjvCamera cam;
    mjv_defaultCamera(&cam);
    cam.type = mjCAMERA_FIXED;
    cam.fixedcamid = view_cam_;
    mjv_updateScene(m_.get(), d_.get(), &r.option, nullptr, &cam, mjCAT_ALL,
                    &r.scene);
    const mjrRect vp{0, 0, c.width, c.height};
    mjr_render(vp, &r.scene, &r.con);
    std::vector<unsigned char> rgb(static_cast<std::size_t>(c.width) * c.height
                                   * 3);
    std::vector<float> depth(static_cast<std::size_t>(c.width) * c.height);
    mjr_readPixels(rgb.data(), depth.data(), vp, &r.con);
    // OpenGL's rows run bottom-up; its depth is the buffer's, made linear.
    const double extent = m_->stat.extent;
    const double zn = m_->vis.map.znear * extent,
                 zf = m_->vis.map.zfar * extent;
    rgbd_frame f;
    f.cam = c;
    f.colour = cv::Mat(c.height, c.width, CV_8UC3);
    cv::Mat z(c.height, c.width, CV_64F, cv::Scalar(0));
    std::mt19937 rng(opt.seed);
    std::normal_distribution<double> gauss(0, 1);
    for (int v = 0; v < c.height; ++v) {
      const std::size_t row = static_cast<std::size_t>(c.height - 1 - v);
      for (int u = 0; u < c.width; ++u) {
        const std::size_t i =
          row * static_cast<std::size_t>(c.width) + static_cast<std::size_t>(u);
        auto& px = f.colour.at<cv::Vec3b>(v, u);
        for (int k = 0; k < 3; ++k) {
          double x = rgb[3 * i + static_cast<std::size_t>(k)];
          if (opt.noise)
            x += opt.colour_noise * gauss(rng);
          px[2 - k] = cv::saturate_cast<uchar>(x);
        }
        const double b = depth[i];
        if (b < 1.0)
          z.at<double>(v, u) = zn * zf / (zf - b * (zf - zn));
      }
    }
    f.depth = sense_depth(z, c, opt, rng);
    return f;
  }

  std::string put_object(const std::string& kind, double x, double y,
                         double yaw) override {
    world now = description();
    const auto id = now.put_object(kind, x, y, yaw);
    rebuild(now);
    return id;
  }
  void remove_object(const std::string& id) override {
    if (holding() == id)
      throw world_error("'" + id + "' is in the gripper: release it first");
    world now = description();
    now.remove_object(id);
    rebuild(now);
  }
  int slips() const noexcept override { return slips_; }
  double time_s() const override { return d_->time - time0_; }
  cell_engine engine() const noexcept override { return cell_engine::mujoco; }

private:
  void build(const world& w, const Eigen::VectorXd& q, double finger) {
    render_.free();
    m_ = compile(write_cell_mjcf(w, o_));
    d_.reset(mj_makeData(m_.get()));
    const auto& chain = w.robot().chain;
    arm_qpos_.clear();
    arm_dof_.clear();
    arm_act_.clear();
    for (const auto& j : chain.joints()) {
      const int id = mj_name2id(m_.get(), mjOBJ_JOINT, j.name.c_str());
      arm_qpos_.push_back(m_->jnt_qposadr[id]);
      arm_dof_.push_back(m_->jnt_dofadr[id]);
      arm_act_.push_back(mj_name2id(m_.get(), mjOBJ_ACTUATOR, j.name.c_str()));
    }
    const char* fingers[2] = {"finger/l", "finger/r"};
    for (int s = 0; s < 2; ++s) {
      const int id = mj_name2id(m_.get(), mjOBJ_JOINT, fingers[s]);
      finger_qpos_[s] = m_->jnt_qposadr[id];
      finger_act_[s] = mj_name2id(m_.get(), mjOBJ_ACTUATOR, fingers[s]);
      pad_geom_[s] =
        mj_name2id(m_.get(), mjOBJ_GEOM, s == 0 ? "pad/l" : "pad/r");
    }
    flange_body_ = mj_name2id(m_.get(), mjOBJ_BODY, "flange");
    view_cam_ = mj_name2id(m_.get(), mjOBJ_CAMERA, "view");
    obj_body_.clear();
    objects_ = w.objects();
    for (const auto& x : objects_)
      obj_body_.push_back(
        mj_name2id(m_.get(), mjOBJ_BODY, ("obj/" + x.id).c_str()));
    for (std::size_t i = 0; i < arm_qpos_.size(); ++i)
      d_->qpos[arm_qpos_[i]] = q[static_cast<Eigen::Index>(i)];
    for (int s = 0; s < 2; ++s)
      d_->qpos[finger_qpos_[s]] = finger;
    fingers_target_ = finger;
    hold_q_ = q;
    hold_qd_.setZero(q.size());
    tune_servos();
    set_grip_force(weak_ ? 0.005 : o_.grip_force_n);
    mj_forward(m_.get(), d_.get());
  }

  // Critically damped joint servos at servo_hz, sized from the joint-space
  // inertia at the rest posture; a rotor inertia (armature) as large as
  // the link's evens out how the inertia changes with the posture.
  void tune_servos() {
    const int nv = m_->nv;
    std::vector<mjtNum> M(static_cast<std::size_t>(nv) * nv);
    mj_forward(m_.get(), d_.get());
    mj_fullM(m_.get(), M.data(), d_->qM);
    const double w = 2 * M_PI * o_.servo_hz;
    const auto n = static_cast<Eigen::Index>(arm_dof_.size());
    kp_.resize(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const int dof = arm_dof_[static_cast<std::size_t>(i)];
      const double mjj =
        std::max(M[static_cast<std::size_t>(dof) * nv + dof], 1e-3);
      m_->dof_armature[dof] = mjj;
      const double inertia = 2 * mjj;
      kp_[i] = inertia * w * w;
      m_->dof_damping[dof] = 2 * inertia * w;
    }
  }

  void set_grip_force(double f) {
    for (int s = 0; s < 2; ++s) {
      const int a = finger_act_[s];
      m_->actuator_forcerange[2 * a] = -f;
      m_->actuator_forcerange[2 * a + 1] = f;
    }
  }

  // One physics step: the arm's PD law with gravity compensation (the
  // joint damping, applied implicitly by MuJoCo, is the law's D on the
  // measured velocity), the fingers' targets; paced to the wall clock
  // when asked.
  void step() {
    mj_step1(m_.get(), d_.get());
    for (std::size_t i = 0; i < arm_qpos_.size(); ++i) {
      const auto k = static_cast<Eigen::Index>(i);
      const int dof = arm_dof_[i];
      d_->ctrl[arm_act_[i]] = kp_[k] * (hold_q_[k] - d_->qpos[arm_qpos_[i]])
                              + m_->dof_damping[dof] * hold_qd_[k]
                              + d_->qfrc_bias[dof];
    }
    for (int s = 0; s < 2; ++s)
      d_->ctrl[finger_act_[s]] = fingers_target_;
    mj_step2(m_.get(), d_.get());
    if (o_.real_time)
      pace();
  }

  void pace() {
    using clock = std::chrono::steady_clock;
    if (!paced_) {
      paced_ = true;
      wall0_ = clock::now();
      sim0_ = d_->time;
    }
    const auto due = wall0_
                     + std::chrono::duration_cast<clock::duration>(
                       std::chrono::duration<double>(d_->time - sim0_));
    const auto now = clock::now();
    if (due + std::chrono::milliseconds(20) < now) {
      // Behind by more than a moment (the cell stood still between two
      // motions, or a frame took long): real time from here, no catching up.
      wall0_ = now;
      sim0_ = d_->time;
      return;
    }
    if (due > now + std::chrono::milliseconds(2))
      std::this_thread::sleep_until(due);
  }

  void settle_arm() {
    const double limit = 2.0;
    for (double t = 0; t < limit; t += o_.timestep_s) {
      step();
      double err = (hold_q_ - joints()).cwiseAbs().maxCoeff();
      double vel = 0;
      for (int dof : arm_dof_)
        vel = std::max(vel, std::abs(d_->qvel[dof]));
      if (err <= 1e-6 && vel <= 1e-5)
        break;
    }
  }

  void settle_fingers() {
    int still = 0;
    for (double t = 0; t < 1.5 && still < 30; t += o_.timestep_s) {
      step();
      const double v = std::max(std::abs(d_->qvel[m_->jnt_dofadr[mj_name2id(
                                  m_.get(), mjOBJ_JOINT, "finger/l")]]),
                                std::abs(d_->qvel[m_->jnt_dofadr[mj_name2id(
                                  m_.get(), mjOBJ_JOINT, "finger/r")]]));
      still = (t > 0.05 && v < 1e-4) ? still + 1 : 0;
    }
  }

  void settle_objects() {
    int still = 0;
    for (double t = 0; t < 2.0 && still < 50; t += o_.timestep_s) {
      step();
      double v = 0;
      for (int b : obj_body_) {
        const int j = m_->body_jntadr[b];
        const int dof = m_->jnt_dofadr[j];
        for (int k = 0; k < 3; ++k)
          v = std::max(v, std::abs(d_->qvel[dof + k]));
      }
      still = v < 2e-3 ? still + 1 : 0;
    }
  }

  // The object both pads touch, if any.
  std::string holding() const {
    int touched[2] = {-1, -1};
    for (int c = 0; c < d_->ncon; ++c) {
      const auto& con = d_->contact[c];
      for (int s = 0; s < 2; ++s) {
        int other = -1;
        if (con.geom1 == pad_geom_[s])
          other = con.geom2;
        else if (con.geom2 == pad_geom_[s])
          other = con.geom1;
        if (other >= 0 && con.dist < 0.0005)
          touched[s] = m_->geom_bodyid[other];
      }
    }
    if (touched[0] < 0 || touched[0] != touched[1])
      return "";
    for (std::size_t i = 0; i < obj_body_.size(); ++i)
      if (obj_body_[i] == touched[0])
        return objects_[i].id;
    return "";
  }

  // Poses from the physics; held and inserted as contacts and cavities say.
  void refresh() {
    const std::string held = holding();
    const Eigen::Vector3d cavity = hole_cavity(desc_, o_);
    for (std::size_t i = 0; i < objects_.size(); ++i) {
      objects_[i].pose = body_pose(d_.get(), obj_body_[i]);
      objects_[i].held_by = objects_[i].id == held ? "gripper" : "";
      objects_[i].hole = -1;
    }
    for (auto& o : objects_) {
      if (!o.held_by.empty() || !model(o.kind).holes.empty())
        continue;
      for (const auto& h : objects_) {
        const auto& hm = model(h.kind);
        for (std::size_t k = 0; k < hm.holes.size(); ++k) {
          const Eigen::Vector3d p = h.pose.inverse() * o.pose.translation();
          const Eigen::Vector3d e = hm.holes[k];
          if (std::abs(p.x() - e.x()) <= cavity.x() / 2
              && std::abs(p.y() - e.y()) <= cavity.y() / 2
              && p.z() <= e.z() - 0.5 * cavity.z()) {
            o.held_by = h.id;
            o.hole = static_cast<int>(k);
          }
        }
      }
    }
  }

  // The release's figures against the nearest free hole, and the physics'
  // verdict: inserted when the part came to rest inside a cavity.
  void judge(const world_object& o, release_outcome& out) const {
    nearest_hole(*this, o, false, out);
    if (o.hole >= 0) {
      out.what = release_outcome::kind::inserted;
      out.holder = o.held_by;
      out.hole = o.hole;
    } else {
      out.what = release_outcome::kind::dropped;
    }
  }

  // The cell as a kinematic description with the objects where they are.
  world description() const {
    world now(desc_.robot(), desc_.models(), desc_.tolerance(), desc_.hand(),
              desc_.table());
    for (const auto& o : objects_)
      now.add_object(o.id, o.kind, o.pose);
    return now;
  }

  void rebuild(const world& now) {
    const Eigen::VectorXd q = joints();
    const double finger = d_->qpos[finger_qpos_[0]];
    const double t = d_->time;
    build(now, q, finger);
    d_->time = t;
    refresh();
  }

  world desc_;
  physics_options o_;
  std::unique_ptr<mjModel, model_free> m_;
  std::unique_ptr<mjData, data_free> d_;
  std::vector<int> arm_qpos_, arm_dof_, arm_act_, obj_body_;
  int finger_qpos_[2] = {0, 0}, finger_act_[2] = {0, 0}, pad_geom_[2] = {0, 0};
  int flange_body_ = 0, view_cam_ = 0;
  Eigen::VectorXd kp_, hold_q_, hold_qd_;
  // The motion begun (begin) and where advance has it.
  timed_trajectory tr_;
  std::size_t segment_ = 0;
  double segment_t_ = 0;
  double track_ = 0;
  bool moving_ = false;
  double fingers_target_ = 0;
  std::vector<world_object> objects_;
  std::mt19937 rng_;
  double slip_p_ = 0;
  bool weak_ = false;
  int slips_ = 0;
  double time0_ = 0;
  bool paced_ = false;
  std::chrono::steady_clock::time_point wall0_;
  double sim0_ = 0;
  mutable renderer render_;
};

} // namespace

std::unique_ptr<cell> open_mujoco_cell(const world& w,
                                       const physics_options& o) {
  return std::make_unique<mujoco_cell>(w, o);
}

double compiled_mass_kg(const world& w, const physics_options& o) {
  return mj_getTotalmass(compile(write_cell_mjcf(w, o)).get());
}

} // namespace darwin::io
