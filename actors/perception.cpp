/// @file
/// The perception services: world (the simulated cell and its camera),
/// vision (grabber -> detection -> 6D poses, from pixels only) and opc
/// (what and where per object, with events). Thin handlers over io/world
/// and io/vision.

#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>

#include <caf/typed_event_based_actor.hpp>

#include "actors/ask_service.hpp"
#include "actors/cell_messages.hpp"
#include "actors/services.hpp"
#include "actors/supervisor.hpp"
#include "io/robot/controller.hpp"
#include "io/vision/detect.hpp"
#include "io/vision/openni.hpp"
#include "io/vision/render.hpp"

namespace darwin {

namespace {

pose6d to_pose(const Eigen::Isometry3d& p) {
  Eigen::Quaterniond q(p.linear());
  const Eigen::Vector3d t = p.translation();
  return {{t.x(), t.y(), t.z()}, q.w(), q.x(), q.y(), q.z()};
}

} // namespace

Eigen::Isometry3d from_pose(const pose6d& p) {
  Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
  x.translation() = Eigen::Vector3d{p.p.x, p.p.y, p.p.z};
  x.linear() = Eigen::Quaterniond(p.qw, p.qx, p.qy, p.qz).toRotationMatrix();
  return x;
}

namespace {

rgbd_image to_message(const io::rgbd_frame& f, const std::string& camera,
                      uint64_t seq) {
  rgbd_image m;
  m.info.camera = camera;
  m.info.seq = seq;
  m.info.stamp_ns = io::trace_sink::now_ns();
  m.info.width_px = static_cast<uint32_t>(f.colour.cols);
  m.info.height_px = static_cast<uint32_t>(f.colour.rows);
  m.info.fx = f.cam.fx;
  m.info.fy = f.cam.fy;
  m.info.cx = f.cam.cx;
  m.info.cy = f.cam.cy;
  m.info.depth_scale_m = 0.001;
  m.info.X_world_camera = to_pose(f.cam.base_from_camera);
  m.colour_bgr.assign(f.colour.data, f.colour.data + f.colour.total() * 3);
  m.depth.assign(f.depth.ptr<uint16_t>(),
                 f.depth.ptr<uint16_t>() + f.depth.total());
  return m;
}

io::rgbd_frame from_message(const rgbd_image& m, const io::camera& base) {
  const int w = static_cast<int>(m.info.width_px),
            h = static_cast<int>(m.info.height_px);
  if (m.colour_bgr.size() != static_cast<std::size_t>(w) * h * 3
      || m.depth.size() != static_cast<std::size_t>(w) * h)
    throw std::invalid_argument("frame " + std::to_string(m.info.seq)
                                + ": image sizes do not match "
                                + std::to_string(w) + "x" + std::to_string(h));
  io::rgbd_frame f;
  f.colour =
    cv::Mat(h, w, CV_8UC3, const_cast<uint8_t*>(m.colour_bgr.data())).clone();
  f.depth =
    cv::Mat(h, w, CV_16UC1, const_cast<uint16_t*>(m.depth.data())).clone();
  if (m.info.depth_scale_m != 0.001)
    f.depth.convertTo(f.depth, CV_16UC1, m.info.depth_scale_m / 0.001);
  f.cam = base;
  f.cam.width = w;
  f.cam.height = h;
  f.cam.fx = m.info.fx;
  f.cam.fy = m.info.fy;
  f.cam.cx = m.info.cx;
  f.cam.cy = m.info.cy;
  f.cam.base_from_camera = from_pose(m.info.X_world_camera);
  return f;
}

// -- world ----------------------------------------------------------------

struct world_bundle {
  io::camera cam;
  std::string camera_name;
};

struct world_state {
  service_info info;
  std::shared_ptr<const world_bundle> bundle;
  std::unique_ptr<io::world> cell;
  uint64_t seq = 0;
};

using world_impl = traced_actor<world_state, world_actor::base>;

joint_state state_of(const io::world& w) {
  joint_state s;
  s.chain = w.robot().name;
  const auto& q = w.joints();
  s.q.assign(q.data(), q.data() + q.size());
  s.qd.assign(static_cast<std::size_t>(q.size()), 0.0);
  s.stamp_ns = io::trace_sink::now_ns();
  return s;
}

} // namespace

gripper_state gripper_of(const io::gripper_reading& g) {
  gripper_state s;
  s.width_m = g.opening_m;
  s.current_a = g.current_a;
  s.holding = g.holding;
  s.hand_joints_deg = g.joints_deg;
  return s;
}

release_report release_of(const io::release_outcome& r) {
  release_report x;
  using k = io::release_outcome::kind;
  x.outcome = r.what == k::inserted  ? "inserted"
              : r.what == k::dropped ? "dropped"
                                     : "";
  x.object = r.object;
  x.holder = r.holder;
  x.hole = r.hole;
  x.sim_sideways_error_m = r.sideways_error_m;
  x.sim_height_m = r.height_m;
  x.sim_angle_deg = r.angle_deg;
  return x;
}

namespace {

world_actor::behavior_type world_behavior(world_impl* self) {
  return {
    [self](ping_atom) { return self->state.info; },
    [self](const joint_trajectory& tr) -> caf::result<joint_state> {
      auto& w = *self->state.cell;
      // The same servo as `darwin controller-sim`: the arm lags the points.
      io::servo servo{w};
      try {
        for (const auto& p : tr.points)
          servo.command(p.t,
                        Eigen::Map<const Eigen::VectorXd>(
                          p.q.data(), static_cast<Eigen::Index>(p.q.size())));
      } catch (const io::world_error& e) {
        // The arm stops where it was when the bad point came.
        return make_error(errc::hardware_failure,
                          std::string("the simulated robot stopped: ")
                            + e.what());
      }
      servo.settle();
      auto s = state_of(w);
      s.max_tracking_error_rad = servo.max_tracking_rad();
      return s;
    },
    [self](state_atom) { return state_of(*self->state.cell); },
    [self](const gripper_command& c) {
      auto& w = *self->state.cell;
      if (c.action == gripper_action::close)
        return gripper_of(w.close_gripper());
      if (c.action == gripper_action::open) {
        auto r = w.open_gripper();
        auto s = gripper_of(w.gripper());
        s.released = release_of(r);
        return s;
      }
      return gripper_of(w.gripper());
    },
    [self](grab_atom) {
      auto& st = self->state;
      io::render_options o;
      o.seed = static_cast<unsigned>(++st.seq);
      return to_message(io::render(*st.cell, st.bundle->cam, o),
                        st.bundle->camera_name, st.seq);
    },
    [self](load_atom, const std::string& scene,
           uint32_t seed) -> caf::result<uint32_t> {
      try {
        self->state.cell =
          std::make_unique<io::world>(io::load_scene(scene, seed));
        return static_cast<uint32_t>(self->state.cell->objects().size());
      } catch (const std::exception& e) {
        return make_error(errc::not_found, e.what());
      }
    },
  };
}

// -- vision ---------------------------------------------------------------

struct vision_bundle {
  io::camera cam;
  std::map<std::string, io::object_model> models;
  io::detect_options detect; ///< table height from the cell's scene file
  std::string recorded;      ///< "" when frames come from the world service
  int recorded_frames = 0;
  std::string controller; ///< "host:port" of a controller-sim camera
  /// A real sensor or an .oni recording (darwin.vision.source=openni[:URI]);
  /// opened once, kept across restarts of the vision actor.
  std::shared_ptr<io::openni_grabber> sensor;
};

struct vision_state {
  service_info info;
  std::shared_ptr<const vision_bundle> bundle;
  int next_frame = 0;
  std::unique_ptr<io::controller_client> camera; ///< controller source
};

using vision_impl = traced_actor<vision_state, vision_actor::base>;

std::vector<object_pose> poses_of(const io::rgbd_frame& f,
                                  const vision_bundle& b) {
  std::vector<object_pose> out;
  const auto stamp = io::trace_sink::now_ns();
  for (const auto& d : io::detect(f, b.models, b.detect))
    if (d.has_pose)
      out.push_back({"", d.kind, to_pose(d.pose), d.confidence, stamp});
  return out;
}

vision_actor::behavior_type vision_behavior(vision_impl* self,
                                            node_context_ptr ctx) {
  return {
    [self](ping_atom) { return self->state.info; },
    [self, ctx](detect_atom) -> caf::result<std::vector<object_pose>> {
      auto& st = self->state;
      const auto& b = *st.bundle;
      if (st.camera) {
        // A blocking grab with the request timeout as its deadline.
        try {
          auto f = st.camera->frame();
          f.cam = b.cam;
          return poses_of(f, b);
        } catch (const io::controller_error& e) {
          return make_error(e.code() == "connection_lost"
                              ? errc::connection_lost
                              : errc::hardware_failure,
                            std::string("vision camera: ") + e.what());
        }
      }
      if (b.sensor) {
        try {
          return poses_of(b.sensor->grab(b.cam), b);
        } catch (const std::exception& e) {
          return make_error(errc::hardware_failure, e.what());
        }
      }
      if (!b.recorded.empty()) {
        try {
          auto f = io::read_frame(b.recorded, st.next_frame);
          st.next_frame = (st.next_frame + 1) % std::max(1, b.recorded_frames);
          return poses_of(f, b);
        } catch (const std::exception& e) {
          return make_error(errc::not_found, e.what());
        }
      }
      auto rp = self->make_response_promise<std::vector<object_pose>>();
      auto bundle = st.bundle;
      ask_service<world_actor>(
        self, ctx, "world", rp, errc::unavailable,
        "vision needs the world service for frames",
        [rp, bundle](rgbd_image& img) mutable {
          try {
            rp.deliver(poses_of(from_message(img, bundle->cam), *bundle));
          } catch (const std::exception& e) {
            rp.deliver(make_error(errc::invalid_argument, e.what()));
          }
        },
        grab_atom::value);
      return rp;
    },
  };
}

// -- opc ------------------------------------------------------------------

struct opc_state {
  service_info info;
  std::vector<object_pose> known;
  std::map<std::string, int> counters;
};

using opc_impl = traced_actor<opc_state, opc_actor::base>;

// Matches a new look to what was known: the same class within 5 cm is the
// same object (moved when it is more than 5 mm away); then, per class, an
// object that is gone and one that is new pair up as one that moved
// further (the fuse carried by the gripper keeps its id); the rest
// appeared or vanished.
// The nearest known object of s's class not matched yet, within max_d:
// its index (or -1) and distance.
std::pair<int, double> nearest_unmatched(const opc_state& st,
                                         const std::vector<bool>& used,
                                         const object_pose& s, double max_d) {
  const auto& p = s.X_world_object.p;
  int best = -1;
  double best_d = max_d;
  for (std::size_t k = 0; k < st.known.size(); ++k) {
    const auto& o = st.known[k];
    if (used[k] || o.object_class != s.object_class)
      continue;
    const auto& q = o.X_world_object.p;
    const double d = std::hypot(std::hypot(p.x - q.x, p.y - q.y), p.z - q.z);
    if (d < best_d) {
      best_d = d;
      best = static_cast<int>(k);
    }
  }
  return {best, best_d};
}

scene update(opc_state& st, std::vector<object_pose> seen) {
  scene out;
  out.stamp_ns = io::trace_sink::now_ns();
  std::vector<bool> used(st.known.size());
  auto take = [&](object_pose& s, int k, double d, bool report) {
    used[static_cast<std::size_t>(k)] = true;
    s.object_id = st.known[static_cast<std::size_t>(k)].object_id;
    if (report) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "moved %s %.1f mm", s.object_id.c_str(),
                    d * 1e3);
      out.events.push_back(buf);
    }
  };
  // Within 5 cm: the same object (moved when more than 5 mm away).
  for (auto& s : seen)
    if (auto [k, d] = nearest_unmatched(st, used, s, 0.05); k >= 0)
      take(s, k, d, d > 0.005);
  // Then the rest: however far, or new.
  for (auto& s : seen) {
    if (!s.object_id.empty())
      continue;
    auto [k, d] =
      nearest_unmatched(st, used, s, std::numeric_limits<double>::infinity());
    if (k >= 0) {
      take(s, k, d, true);
    } else {
      s.object_id =
        s.object_class + "#" + std::to_string(++st.counters[s.object_class]);
      out.events.push_back("appeared " + s.object_id);
    }
  }
  for (std::size_t k = 0; k < st.known.size(); ++k)
    if (!used[k])
      out.events.push_back("vanished " + st.known[k].object_id);
  st.known = seen;
  out.objects = std::move(seen);
  return out;
}

opc_actor::behavior_type opc_behavior(opc_impl* self, node_context_ptr ctx) {
  return {
    [self](ping_atom) { return self->state.info; },
    [self, ctx](scene_atom) -> caf::result<scene> {
      auto rp = self->make_response_promise<scene>();
      ask_service<vision_actor>(
        self, ctx, "vision", rp, errc::unavailable,
        "the OPC needs the vision service",
        [self, rp](std::vector<object_pose>& seen) mutable {
          auto s = update(self->state, std::move(seen));
          for (const auto& e : s.events)
            trace_event(self->context(), *self, "opc", e);
          rp.deliver(std::move(s));
        },
        detect_atom::value);
      return rp;
    },
  };
}

} // namespace

service_factory world_service() {
  return [](const node_context_ptr& ctx) -> service_launcher {
    auto bundle = std::make_shared<world_bundle>();
    bundle->cam = io::load_camera(io::camera_path(ctx->vision_camera));
    bundle->camera_name = ctx->vision_camera;
    io::load_scene(ctx->world_scene, ctx->world_seed); // fails early
    std::shared_ptr<const world_bundle> shared = bundle;
    auto behavior = [shared, ctx](world_impl* self) {
      self->state.bundle = shared;
      self->state.cell = std::make_unique<io::world>(
        io::load_scene(ctx->world_scene, ctx->world_seed));
      return world_behavior(self);
    };
    return make_service<world_actor, world_state>("world", behavior)(ctx);
  };
}

service_factory vision_service() {
  return [](const node_context_ptr& ctx) -> service_launcher {
    auto bundle = std::make_shared<vision_bundle>();
    bundle->cam = io::load_camera(io::camera_path(ctx->vision_camera));
    bundle->models =
      io::load_object_models(io::config_directory() + "/scenes/objects.json");
    // Where the table is: a property of the cell, which its scene file
    // describes (also for a real cell).
    bundle->detect.table_z = io::load_table(ctx->world_scene).z_m;
    if (ctx->vision_source.rfind("tcp://", 0) == 0) {
      auto [host, port] = io::parse_endpoint(ctx->vision_source);
      bundle->controller = host + ":" + std::to_string(port);
    } else if (ctx->vision_source == "openni"
               || ctx->vision_source.rfind("openni:", 0) == 0) {
      // A missing sensor stops the node here, naming it.
      bundle->sensor = std::make_shared<io::openni_grabber>(
        ctx->vision_source.size() > 7 ? ctx->vision_source.substr(7) : "");
    } else if (ctx->vision_source != "world") {
      bundle->recorded = ctx->vision_source;
      namespace fs = std::filesystem;
      if (!fs::is_directory(fs::path(bundle->recorded) / "rgb"))
        throw std::runtime_error("darwin.vision.source '" + bundle->recorded
                                 + "' is neither \"world\" nor a directory "
                                   "of recorded frames (no rgb/ in it)");
      for (const auto& e :
           fs::directory_iterator(fs::path(bundle->recorded) / "rgb"))
        bundle->recorded_frames += e.path().extension() == ".png";
    }
    std::shared_ptr<const vision_bundle> shared = bundle;
    auto behavior = [shared, ctx](vision_impl* self) {
      self->state.bundle = shared;
      if (!shared->controller.empty()) {
        auto [host, port] = io::parse_endpoint(shared->controller);
        self->state.camera = std::make_unique<io::controller_client>(
          host, port,
          std::chrono::duration_cast<std::chrono::milliseconds>(
            ctx->request_timeout)
            / 2);
      }
      return vision_behavior(self, ctx);
    };
    return make_service<vision_actor, vision_state>("vision", behavior)(ctx);
  };
}

service_factory opc_service() {
  return [](const node_context_ptr& ctx) -> service_launcher {
    auto behavior = [ctx](opc_impl* self) { return opc_behavior(self, ctx); };
    return make_service<opc_actor, opc_state>("opc", behavior)(ctx);
  };
}

} // namespace darwin
