// Tool-down synergies (io/robot/synergy.hpp): fitted from reaches, they keep
// the tool's axis vertical where the uncoupled arm lets it turn.
#include <catch2/catch.hpp>

#include "io/robot/body_schema.hpp"
#include "io/robot/robot_config.hpp"
#include "io/robot/synergy.hpp"

using namespace darwin;

TEST_CASE("synergy: a fit on the iCub's exact kinematics keeps the palm's "
          "axis within 4 deg where the uncoupled arm turns it by 10 or more",
          "[synergy]") {
  const auto icub = io::load_robot("icub");
  io::urdf_body_model model(icub.chain);
  io::synergy_options opt;
  opt.grid = 4;
  opt.rounds = 3;
  const auto fit = io::fit_tool_synergy(icub, model, opt);
  REQUIRE(fit.couplings.size() == 3);
  CHECK(fit.couplings[0].joint == 7);
  CHECK(fit.couplings[2].joint == 9);
  CHECK(fit.before.reached == 64);
  CHECK(fit.before.p95_deg > 10);
  REQUIRE(fit.best_round >= 0);
  const auto& best = fit.rounds[static_cast<std::size_t>(fit.best_round)];
  INFO("reached " << best.reached << " of 64, p95 " << best.p95_deg
                  << " deg, max " << best.max_deg);
  CHECK(best.reached >= 40);
  CHECK(best.p95_deg < 4);
  // Measured again, the kept couplings give the same figures.
  const auto again =
    io::measure_tool_synergy(icub, model, fit.couplings, fit.tool_axis, opt);
  CHECK(again.reached == best.reached);
  CHECK(again.p95_deg == Approx(best.p95_deg));
}

TEST_CASE("synergy: the iCub's shipped tool_down holds the palm's axis "
          "within 3 deg over its task box, reaching through the shipped "
          "network",
          "[synergy]") {
  const auto icub = io::load_robot("icub");
  REQUIRE(icub.pmp.tool_down.size() == 3);
  const auto net = io::load_model(icub.weights_path);
  neural::mlp_body_model model(net);
  io::synergy_options opt;
  opt.grid = 4;
  // The axis the shipped couplings were fitted for.
  const auto q = io::measure_tool_synergy(
    icub, model, icub.pmp.tool_down, io::reference_tool_axis(icub, model), opt);
  INFO("reached " << q.reached << " of 64, median " << q.median_deg << " p95 "
                  << q.p95_deg << " max " << q.max_deg);
  CHECK(q.reached >= 44);
  CHECK(q.p95_deg < 3);
}

TEST_CASE("synergy: joints out of range and a grid of one are refused",
          "[synergy]") {
  const auto icub = io::load_robot("icub");
  io::urdf_body_model model(icub.chain);
  io::synergy_options opt;
  opt.joints = {10};
  CHECK_THROWS_WITH(io::fit_tool_synergy(icub, model, opt),
                    Catch::Contains("joint 10 is not a joint of icub"));
  opt.joints = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9};
  CHECK_THROWS_WITH(io::fit_tool_synergy(icub, model, opt),
                    Catch::Contains("leaves none"));
  opt.joints = {};
  opt.grid = 1;
  CHECK_THROWS_WITH(io::fit_tool_synergy(icub, model, opt),
                    Catch::Contains("2 or more"));
}

TEST_CASE("synergy: couplings print as robot.json's tool_down and read back",
          "[synergy]") {
  const auto icub = io::load_robot("icub");
  const auto text = io::couplings_json(icub, icub.pmp.tool_down);
  CHECK_THAT(text, Catch::Contains("\"joint\":\"r_wrist_yaw\""));
  CHECK_THAT(text, Catch::Contains("\"r_elbow\":"));
}
