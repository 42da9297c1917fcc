/// @file
/// The vision benchmark (issue: simulated cell and RGB-D vision): 200
/// seeded random scenes of the fuse-box cell rendered with sensor noise;
/// per object kind: detection rate, translation and rotation error (median,
/// p95; ADD-S rotation for symmetric objects), the share with ADD(-S)
/// within 10 % of the object's diameter (BOP), and ms per frame of the
/// pipeline (detection + pose; the rendering is timed apart).
///
///   build-bench/tests/bench/bench_vision [--scenes N] [--scene NAME]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <vector>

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
  for (int i = 1; i < argc; ++i)
    if (!std::strcmp(argv[i], "--scenes") && i + 1 < argc)
      scenes = std::stoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--scene") && i + 1 < argc)
      scene_name = argv[++i];
  auto cam = io::load_camera(io::camera_path("carmine"));
  std::map<std::string, stats> by_kind;
  std::vector<double> ms_pipeline, ms_render;
  for (int s = 1; s <= scenes; ++s) {
    auto w = io::load_scene(scene_name, static_cast<unsigned>(s));
    io::render_options o;
    o.seed = static_cast<unsigned>(s);
    auto t0 = std::chrono::steady_clock::now();
    auto f = io::render(w, cam, o);
    auto t1 = std::chrono::steady_clock::now();
    auto ds = io::detect(f, w.models());
    auto t2 = std::chrono::steady_clock::now();
    ms_render.push_back(std::chrono::duration<double>(t1 - t0).count() * 1e3);
    ms_pipeline.push_back(std::chrono::duration<double>(t2 - t1).count() * 1e3);
    for (const auto& sc : io::score_detections(w, ds)) {
      auto& st = by_kind[sc.kind];
      ++st.total;
      if (!sc.found)
        continue;
      ++st.found;
      st.t_mm.push_back(sc.error.translation_m * 1e3);
      st.r_deg.push_back(sc.error.rotation_deg);
      st.add_ok += sc.error.add_m <= 0.1 * sc.error.diameter_m;
    }
  }
  std::printf("scene %s, %d seeds, camera carmine (640x480), noise on\n\n",
              scene_name.c_str(), scenes);
  std::printf("| object | detected | t median | t p95 | r median | r p95 | "
              "ADD(-S) < 10 %% diam |\n|---|---|---|---|---|---|---|\n");
  for (const auto& [kind, st] : by_kind)
    std::printf("| %s | %.1f %% | %.2f mm | %.2f mm | %.2f deg | %.2f deg | "
                "%.1f %% |\n",
                kind.c_str(), 100.0 * st.found / st.total, pct(st.t_mm, 0.5),
                pct(st.t_mm, 0.95), pct(st.r_deg, 0.5), pct(st.r_deg, 0.95),
                100.0 * st.add_ok / st.total);
  std::printf("\npipeline (2D detection + pose): median %.1f ms, p95 %.1f ms "
              "per frame; rendering: median %.1f ms\n",
              pct(ms_pipeline, 0.5), pct(ms_pipeline, 0.95),
              pct(ms_render, 0.5));
}
