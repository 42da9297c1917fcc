#include <algorithm>
#include <filesystem>
#include <unistd.h>

#include <catch2/catch.hpp>

#include "io/vision/detect.hpp"
#include "io/vision/pose_error.hpp"

using namespace darwin;
namespace fs = std::filesystem;

namespace {

const io::detection* find(const std::vector<io::detection>& ds,
                          const std::string& kind) {
  for (const auto& d : ds)
    if (d.kind == kind && d.has_pose)
      return &d;
  return nullptr;
}

} // namespace

SCENARIO("vision finds the objects and their poses from pixels alone",
         "[io][vision][detect]") {
  auto cam = io::load_camera(io::camera_path("carmine"));
  GIVEN("20 seeded scenes rendered with sensor noise") {
    std::vector<double> t_mm, r_deg;
    int found = 0, total = 0, add_ok = 0;
    for (unsigned s = 1; s <= 20; ++s) {
      auto w = io::load_scene("fuse_box", s);
      io::render_options o;
      o.seed = s;
      // detect() sees the frame and the object models, never the world.
      auto ds = io::detect(io::render(w, cam, o), w.models());
      for (const auto& sc : io::score_detections(w, ds)) {
        ++total;
        if (!sc.found)
          continue;
        ++found;
        t_mm.push_back(sc.error.translation_m * 1e3);
        r_deg.push_back(sc.error.rotation_deg);
        add_ok += sc.error.add_m <= 0.1 * sc.error.diameter_m;
      }
    }
    THEN("every object is found, within a millimetre and two degrees") {
      CHECK(found == total);
      REQUIRE(!t_mm.empty());
      std::sort(t_mm.begin(), t_mm.end());
      std::sort(r_deg.begin(), r_deg.end());
      CHECK(t_mm[t_mm.size() / 2] < 1.0);
      CHECK(r_deg[r_deg.size() / 2] < 2.0);
      CHECK(add_ok >= found - 1);
    }
  }
  GIVEN("the whole fuse-box world: fuse, stand, fuse box, composite box") {
    int found = 0, close = 0, total = 0;
    for (unsigned s = 1; s <= 5; ++s) {
      auto w = io::load_scene("assembly", s);
      io::render_options o;
      o.seed = s;
      auto ds = io::detect(io::render(w, cam, o), w.models());
      for (const auto& sc : io::score_detections(w, ds)) {
        ++total;
        found += sc.found;
        close += sc.found && sc.error.translation_m < 0.002
                 && sc.error.rotation_deg < 5;
      }
    }
    THEN("each kind is told apart and placed") {
      CHECK(total == 20);
      CHECK(found == total);
      CHECK(close >= total - 1);
    }
  }
  GIVEN("the assembly scene as written (seed 0, the README's snapshot)") {
    auto w = io::load_scene("assembly", 0);
    auto ds = io::detect(io::render(w, cam), w.models());
    THEN("one comf, placed: no speck of the fuse box's top read as one") {
      int comfs = 0;
      for (const auto& d : ds)
        if (d.kind == "comf") {
          ++comfs;
          CHECK(d.has_pose);
        }
      CHECK(comfs == 1);
      CHECK(ds.size() == w.objects().size());
    }
  }
  GIVEN("a frame stored and read back as recorded frames are") {
    auto w = io::load_scene("fuse_box", 4);
    auto f = io::render(w, cam);
    auto dir = fs::temp_directory_path()
               / ("darwin_detect_" + std::to_string(::getpid()));
    io::write_frame(dir.string(), 0, f);
    auto back = io::read_frame(dir.string(), 0);
    fs::remove_all(dir);
    THEN("the pipeline gives the same answer") {
      auto a = io::detect(f, w.models()), b = io::detect(back, w.models());
      REQUIRE(a.size() == b.size());
      for (std::size_t k = 0; k < a.size(); ++k) {
        CHECK(a[k].kind == b[k].kind);
        CHECK(a[k].pose.isApprox(b[k].pose, 1e-6));
      }
    }
  }
  GIVEN("a scene without the fuse") {
    auto w = io::load_scene("fuse_box", 2);
    io::world empty(w.robot(), w.models());
    empty.add_object("stan#1", "stan", w.object("stan#1").pose);
    auto ds = io::detect(io::render(empty, cam), empty.models());
    THEN("no fuse is reported") {
      CHECK(find(ds, "fuse") == nullptr);
    }
  }
  CHECK_THROWS_AS(io::detect(io::rgbd_frame{}, {}), std::invalid_argument);
}

SCENARIO("the table in the depth corrects a miscalibrated camera",
         "[io][vision][detect][table]") {
  const auto truth = io::load_camera(io::camera_path("carmine"));
  GIVEN("frames rendered by the true camera, read with a camera file 6 mm "
        "too high and tilted by 1.5 degrees") {
    const io::camera wrong = io::turned_about_centre(
      truth, {1, 0.4, 0}, 1.5, Eigen::Vector3d{0, 0, 0.006});
    std::vector<double> fitted, plain;
    int found_fitted = 0, found_plain = 0, total = 0;
    for (unsigned s = 1; s <= 6; ++s) {
      auto w = io::load_scene("fuse_box", s);
      io::render_options ro;
      ro.seed = s;
      auto f = io::render(w, truth, ro);
      f.cam = wrong;
      io::table_estimate t;
      io::detect_options on, off;
      off.fit_table = false;
      const auto with = io::detect(f, w.models(), on, &t);
      const auto without = io::detect(f, w.models(), off);
      CHECK(t.found);
      CHECK(t.applied);
      CHECK(t.tilt_deg == Approx(1.5).margin(0.2));
      for (const auto& sc : io::score_detections(w, with))
        if (sc.found) {
          ++found_fitted;
          fitted.push_back(sc.error.translation_m * 1e3);
        }
      for (const auto& sc : io::score_detections(w, without))
        if (sc.found) {
          ++found_plain;
          plain.push_back(sc.error.translation_m * 1e3);
        }
      total += static_cast<int>(w.objects().size());
    }
    THEN("with the table fit every object is found within a millimetre or "
         "so; without it the poses are off or lost") {
      CHECK(found_fitted == total);
      REQUIRE(!fitted.empty());
      std::sort(fitted.begin(), fitted.end());
      CHECK(fitted[fitted.size() / 2] < 1.0);
      CHECK(fitted.back() < 2.5);
      std::sort(plain.begin(), plain.end());
      const bool worse =
        found_plain < total
        || plain[plain.size() / 2] > 5 * fitted[fitted.size() / 2];
      CHECK(worse);
    }
  }
  GIVEN("a frame with nothing but a few objects' faces (no table seen)") {
    io::rgbd_frame f;
    f.cam = truth;
    f.colour = cv::Mat(truth.height, truth.width, CV_8UC3, cv::Scalar::all(0));
    f.depth = cv::Mat(truth.height, truth.width, CV_16UC1, cv::Scalar(0));
    THEN("no table is found and nothing is corrected") {
      const auto t = io::estimate_table(f);
      CHECK_FALSE(t.found);
      CHECK_FALSE(t.applied);
    }
  }
}

SCENARIO("objects of one colour apart in depth are told apart",
         "[io][vision][detect][clusters]") {
  const auto cam = io::load_camera(io::camera_path("carmine"));
  GIVEN("a fuse held 30 mm over another, 7 mm aside: one red blob in the "
        "image") {
    auto w = io::load_scene("fuse_box", 0);
    const auto below = w.object("fuse#1").pose;
    Eigen::Isometry3d above = below;
    above.translation() += Eigen::Vector3d{0, 0.007, 0.030};
    w.add_object("fuse#2", "fuse", above);
    io::render_options ro;
    ro.seed = 4;
    const auto f = io::render(w, cam, ro);
    auto fuses = [&](double tolerance) {
      io::detect_options o;
      o.cluster_tolerance_m = tolerance;
      std::vector<io::detection> out;
      for (const auto& d : io::detect(f, w.models(), o))
        if (d.kind == "fuse")
          out.push_back(d);
      return out;
    };
    THEN("the depth clusters give two fuses, each where it is") {
      const auto ds = fuses(0.005);
      REQUIRE(ds.size() == 2);
      int near_below = 0, near_above = 0;
      for (const auto& d : ds) {
        REQUIRE(d.has_pose);
        const Eigen::Vector3d t = d.pose.translation();
        near_below += (t - below.translation()).norm() < 0.002;
        near_above += (t - above.translation()).norm() < 0.002;
      }
      CHECK(near_below == 1);
      CHECK(near_above == 1);
    }
    THEN("as one cluster they are one blob with a wrong pose") {
      const auto ds = fuses(1.0);
      CHECK(ds.size() == 1);
      for (const auto& d : ds)
        if (d.has_pose)
          CHECK((d.pose.translation() - below.translation()).norm() > 0.002);
    }
  }
}
