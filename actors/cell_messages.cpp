/// @file
/// The cell's io types as messages and back (actors/cell_messages.hpp).

#include "actors/cell_messages.hpp"

#include <atomic>
#include <map>

#include "io/trace/trace_sink.hpp"
#include "io/vision/frame_pack.hpp"
#include "messages/frame_codec.hpp"

namespace darwin {

namespace {

std::atomic<int> codec_quality{0};

bool pack_rgbd(const rgbd_image& x, std::vector<uint8_t>& out) {
  io::frame_pack_options o;
  o.colour_quality = codec_quality.load(std::memory_order_relaxed);
  return io::pack_frame(x.info.width_px, x.info.height_px, x.colour_bgr,
                        x.depth, o, out);
}

std::string unpack_rgbd(const uint8_t* data, std::size_t size, rgbd_image& x) {
  return io::unpack_frame(data, size, x.info.width_px, x.info.height_px,
                          x.colour_bgr, x.depth);
}

const frame_codec rgbd_codec{pack_rgbd, unpack_rgbd};

} // namespace

void install_frame_codec(int colour_quality) {
  codec_quality.store(colour_quality, std::memory_order_relaxed);
  set_frame_codec(&rgbd_codec);
}

pose6d to_pose(const Eigen::Isometry3d& p) {
  Eigen::Quaterniond q(p.linear());
  const Eigen::Vector3d t = p.translation();
  return {{t.x(), t.y(), t.z()}, q.w(), q.x(), q.y(), q.z()};
}

Eigen::Isometry3d from_pose(const pose6d& p) {
  Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
  x.translation() = Eigen::Vector3d{p.p.x, p.p.y, p.p.z};
  x.linear() = Eigen::Quaterniond(p.qw, p.qx, p.qy, p.qz).toRotationMatrix();
  return x;
}

cell_snapshot snapshot_of(const io::cell& c, const io::camera& cam,
                          const std::string& camera) {
  cell_snapshot s;
  s.robot = c.robot().name;
  s.engine = io::name_of(c.engine());
  s.time_s = c.time_s();
  s.stamp_ns = io::trace_sink::now_ns();
  const Eigen::VectorXd q = c.joints();
  s.q.assign(q.data(), q.data() + q.size());
  s.gripper_m = c.gripper().opening_m;
  s.hand = c.hand().kind;
  s.finger_m = c.hand().finger_length_m;
  s.tool = to_pose(c.tool());
  s.moving = c.moving();
  for (const auto& o : c.objects()) {
    const auto& m = c.model(o.kind);
    s.objects.push_back({o.id,
                         o.kind,
                         to_pose(o.pose),
                         {m.size.x(), m.size.y(), m.size.z()},
                         {m.colour.x(), m.colour.y(), m.colour.z()},
                         o.held_by,
                         o.hole});
  }
  const auto& t = c.table();
  s.table_z = t.z_m;
  s.table_min = {t.min_xy.x(), t.min_xy.y(), 0};
  s.table_max = {t.max_xy.x(), t.max_xy.y(), 0};
  s.camera = camera;
  s.camera_pose = to_pose(cam.base_from_camera);
  s.camera_fx = cam.fx;
  s.camera_fy = cam.fy;
  s.camera_width = cam.width;
  s.camera_height = cam.height;
  return s;
}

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

joint_state state_of(const std::string& chain, const Eigen::VectorXd& q) {
  joint_state s;
  s.chain = chain;
  s.q.assign(q.data(), q.data() + q.size());
  s.qd.assign(static_cast<std::size_t>(q.size()), 0.0);
  s.stamp_ns = io::trace_sink::now_ns();
  return s;
}

gripper_state gripper_of(const io::gripper_reading& g) {
  gripper_state s;
  s.width_m = g.opening_m;
  s.current_a = g.current_a;
  s.holding = g.holding;
  s.hand_joints_rad = g.joints_rad;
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
  x.sim_angle_rad = r.angle_rad;
  return x;
}

std::chrono::milliseconds backend_deadline(caf::timespan request_timeout) {
  return std::chrono::duration_cast<std::chrono::milliseconds>(request_timeout)
         / 2;
}

} // namespace darwin
