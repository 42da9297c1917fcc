/// @file
/// The vision service: frames -> detection -> 6D poses, from pixels only.
/// Frames come from the world service's simulated camera or from a frame
/// source (io/vision/frame_source.hpp), chosen once from
/// darwin.vision.source.

#include <atomic>
#include <chrono>
#include <memory>

#include <caf/typed_event_based_actor.hpp>

#include "actors/cell_messages.hpp"
#include "actors/lookup.hpp"
#include "actors/service.hpp"
#include "actors/services.hpp"
#include "actors/supervisor.hpp"
#include "actors/world.hpp"
#include "io/log/log.hpp"
#include "io/robot/robot_config.hpp"
#include "io/vision/detect.hpp"
#include "io/vision/frame_source.hpp"
#include "io/vision/held_part.hpp"
#include "io/vision/render.hpp"

namespace darwin {

namespace {

struct vision_bundle {
  io::camera cam;
  std::map<std::string, io::object_model> models;
  io::detect_options detect; ///< table height from the cell's scene file
  /// nullptr: frames from the world service. Opened once when the node
  /// starts (a missing sensor stops it there, naming it) and kept across
  /// restarts of the vision actor.
  std::shared_ptr<io::frame_source> source;
  /// darwin.vision.record: where frames go ("" none), and the next index
  /// (shared by the restarts of the actor).
  std::string record;
  std::shared_ptr<std::atomic<int>> recorded =
    std::make_shared<std::atomic<int>>(0);
};

// With darwin.vision.record, the frame and (when given) what was seen in
// it; a failure to write is logged, never fails the request.
void record_frame(const vision_bundle& b, const io::rgbd_frame& f,
                  const std::vector<io::detection>* seen) {
  if (b.record.empty())
    return;
  const int k = (*b.recorded)++;
  try {
    io::write_frame(b.record, k, f);
    if (seen != nullptr)
      io::write_picture(b.record + "/seen", k, io::draw_detections(f, *seen));
  } catch (const std::exception& e) {
    log::warn("vision: cannot record frame " + std::to_string(k) + " in "
              + b.record + ": " + e.what());
  }
}

struct vision_state {
  service_info info;
  std::shared_ptr<const vision_bundle> bundle;
};

using vision_impl = traced_actor<vision_state, vision_actor::base>;

std::vector<object_pose> poses_of(const io::rgbd_frame& f,
                                  const vision_bundle& b) {
  std::vector<object_pose> out;
  const auto stamp = io::trace_sink::now_ns();
  const auto ds = io::detect(f, b.models, b.detect);
  record_frame(b, f, &ds);
  for (const auto& d : ds)
    if (d.has_pose)
      out.push_back(
        {"", d.kind, to_pose(d.pose), d.confidence, stamp, d.whole});
  return out;
}

// The held part in frame `f`; throws io::coded_error saying why not.
object_pose held_of(const io::rgbd_frame& f, const vision_bundle& b,
                    const held_query& q) {
  auto m = b.models.find(q.object_class);
  if (m == b.models.end())
    throw io::coded_error(errc::not_supported,
                          "vision knows no model of '" + q.object_class + "'");
  const Eigen::Matrix3d R =
    Eigen::AngleAxisd(q.yaw_rad, Eigen::Vector3d::UnitZ()).matrix();
  io::grip_view pads;
  pads.across_m = q.pads_across_m;
  pads.along_m = q.pads_along_m;
  pads.low_m = q.pads_low_m;
  pads.high_m = q.pads_high_m;
  pads.grey = q.pads_grey;
  const auto e = io::locate_held_part(
    f, m->second, R,
    Eigen::Vector3d{q.predicted_m.x, q.predicted_m.y, q.predicted_m.z}, {},
    pads);
  record_frame(b, f, nullptr);
  if (!e.found)
    throw io::coded_error(errc::not_found, "vision does not see the held "
                                             + q.object_class + ": " + e.why);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = R;
  pose.translation() = e.tip;
  return object_pose{"", q.object_class, to_pose(pose),
                     (e.face_axes + e.extent_axes) / 2.0,
                     io::trace_sink::now_ns()};
}

// Grabs a frame (the source's, or the world's) and answers what `use`
// makes of it (its io::coded_error as the error).
template <class T, class Use>
caf::result<T> with_frame(vision_impl* self,
                          std::shared_ptr<const vision_bundle> bundle,
                          Use use) {
  if (bundle->source) {
    // A blocking grab, within the source's deadline.
    try {
      return use(bundle->source->grab(), *bundle);
    } catch (const io::coded_error& e) {
      return make_error(e.code(), e.what());
    }
  }
  auto rp = self->make_response_promise<T>();
  ask_service<svc::world>(
    self, rp, errc::unavailable, "vision needs the world service for frames",
    [rp, bundle, use](rgbd_image& img) mutable {
      try {
        rp.deliver(use(from_message(img, bundle->cam), *bundle));
      } catch (const io::coded_error& e) {
        rp.deliver(make_error(e.code(), e.what()));
      } catch (const std::exception& e) {
        rp.deliver(make_error(errc::invalid_argument, e.what()));
      }
    },
    grab_atom::value);
  return rp;
}

vision_actor::behavior_type vision_behavior(vision_impl* self,
                                            node_context_ptr) {
  return {
    [self](ping_atom) { return self->state.info; },
    [self](detect_atom) -> caf::result<std::vector<object_pose>> {
      return with_frame<std::vector<object_pose>>(self, self->state.bundle,
                                                  poses_of);
    },
    [self](const held_query& q) -> caf::result<object_pose> {
      return with_frame<object_pose>(
        self, self->state.bundle,
        [q](const io::rgbd_frame& f, const vision_bundle& b) {
          return held_of(f, b, q);
        });
    },
  };
}

service_launcher vision_launcher(const node_context_ptr& ctx) {
  auto bundle = std::make_shared<vision_bundle>();
  const auto& o = ctx->options<vision_options>();
  bundle->cam = io::load_camera(io::camera_path(o.camera));
  bundle->models =
    io::load_object_models(io::config_directory() + "/scenes/objects.json");
  // Where the table is: a property of the cell, which its scene file
  // describes (also for a real cell).
  bundle->detect.table_z =
    io::load_table(ctx->options<world_options>().scene).z_m;
  bundle->record = o.record;
  bundle->source =
    io::open_frame_source(io::parse_frame_source(o.source), bundle->cam,
                          backend_deadline(ctx->request_timeout));
  std::shared_ptr<const vision_bundle> shared = bundle;
  auto behavior = [shared, ctx](vision_impl* self) {
    self->state.bundle = shared;
    return vision_behavior(self, ctx);
  };
  return make_service<vision_actor, vision_state>(svc::vision::name,
                                                  behavior)(ctx);
}

} // namespace

service_descriptor vision_descriptor() {
  return describe_service<svc::vision, vision_options>(
    "RGB-D frames (the world's, recorded, a controller's camera or an "
    "OpenNI2 sensor) to 2D detections and 6D poses, from pixels only",
    vision_launcher, in_cell::yes);
}

} // namespace darwin
