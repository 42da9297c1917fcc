/// @file
/// The vision benchmark (issue: simulated cell and RGB-D vision): 200
/// seeded random scenes of the fuse-box cell rendered with sensor noise;
/// per object kind: detection rate, translation and rotation error (median,
/// p95; ADD-S rotation for symmetric objects), the share with ADD(-S)
/// within 10 % of the object's diameter (BOP), and ms per frame of the
/// pipeline (detection + pose; the rendering is timed apart).
///
///   build-bench/tests/bench/bench_vision [--scenes N] [--scene NAME]
///       [--camera NAME]   (default: the scene's own camera, else carmine)

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "io/robot/robot_config.hpp"
#include "io/vision/detect.hpp"
#include "io/vision/pose_error.hpp"

using namespace darwin;

namespace {

struct stats {
  int total = 0, found = 0, add_ok = 0;
  std::vector<double> t_mm, r_deg;
};

double pct(std::vector<double> v, double q) {
  if (v.empty())
    return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * v.size()))];
}

} // namespace

int main(int argc, char** argv) {
  int scenes = 200;
  std::string scene_name = "fuse_box";
  std::string camera_name; // default: the scene's own camera if there is one
  for (int i = 1; i < argc; ++i)
    if (!std::strcmp(argv[i], "--scenes") && i + 1 < argc)
      scenes = std::stoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--scene") && i + 1 < argc)
      scene_name = argv[++i];
    else if (!std::strcmp(argv[i], "--camera") && i + 1 < argc)
      camera_name = argv[++i];
  if (camera_name.empty())
    camera_name = std::filesystem::exists(io::config_directory() + "/cameras/"
                                          + scene_name + ".json")
                    ? scene_name
                    : "carmine";
  auto cam = io::load_camera(io::camera_path(camera_name));
  // A camera file that is wrong as a quick calibration can be: 6 mm too
  // high, turned by 1.5 degrees about its centre.
  const io::camera wrong = io::turned_about_centre(
    cam, {1, 0.4, 0}, 1.5, Eigen::Vector3d{0, 0, 0.006});
  struct variant {
    const char* name;
    bool fit_table, miscalibrated;
    std::map<std::string, stats> by_kind;
    std::vector<double> ms;
  };
  std::vector<variant> variants = {
    {"table fit (default)", true, false, {}, {}},
    {"no table fit", false, false, {}, {}},
    {"miscalibrated camera, table fit", true, true, {}, {}},
    {"miscalibrated camera, no table fit", false, true, {}, {}}};
  std::vector<double> ms_render, tilt;
  for (int s = 1; s <= scenes; ++s) {
    auto w = io::load_scene(scene_name, static_cast<unsigned>(s));
    io::render_options o;
    o.seed = static_cast<unsigned>(s);
    auto t0 = std::chrono::steady_clock::now();
    auto f = io::render(w, cam, o);
    auto t1 = std::chrono::steady_clock::now();
    ms_render.push_back(std::chrono::duration<double>(t1 - t0).count() * 1e3);
    for (auto& v : variants) {
      io::detect_options opt;
      opt.fit_table = v.fit_table;
      opt.table_z = w.table_z(); // the scene's table (the iCub's: -0.06 m)
      f.cam = v.miscalibrated ? wrong : cam;
      io::table_estimate t;
      auto a = std::chrono::steady_clock::now();
      auto ds = io::detect(f, w.models(), opt, &t);
      auto b = std::chrono::steady_clock::now();
      v.ms.push_back(std::chrono::duration<double>(b - a).count() * 1e3);
      if (v.fit_table && v.miscalibrated)
        tilt.push_back(t.applied ? t.tilt_deg : -1);
      for (const auto& sc : io::score_detections(w, ds)) {
        auto& st = v.by_kind[sc.kind];
        ++st.total;
        if (!sc.found)
          continue;
        ++st.found;
        st.t_mm.push_back(sc.error.translation_m * 1e3);
        st.r_deg.push_back(sc.error.rotation_deg);
        st.add_ok += sc.error.add_m <= 0.1 * sc.error.diameter_m;
      }
    }
  }
  std::printf("scene %s, %d seeds, camera %s (%dx%d), noise on; the "
              "same frames through each variant\n\n",
              scene_name.c_str(), scenes, camera_name.c_str(), cam.width,
              cam.height);
  std::printf("| variant | object | detected | t median | t p95 | r median | "
              "r p95 | ADD(-S) < 10 %% diam | ms/frame median, p95 |\n"
              "|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& v : variants)
    for (const auto& [kind, st] : v.by_kind)
      std::printf("| %s | %s | %.1f %% | %.2f mm | %.2f mm | %.2f deg | "
                  "%.2f deg | %.1f %% | %.1f, %.1f |\n",
                  v.name, kind.c_str(), 100.0 * st.found / st.total,
                  pct(st.t_mm, 0.5), pct(st.t_mm, 0.95), pct(st.r_deg, 0.5),
                  pct(st.r_deg, 0.95), 100.0 * st.add_ok / st.total,
                  pct(v.ms, 0.5), pct(v.ms, 0.95));
  std::printf("\nmiscalibrated camera: measured tilt median %.3f deg (true "
              "1.5); rendering: median %.1f ms per frame\n",
              pct(tilt, 0.5), pct(ms_render, 0.5));
}
