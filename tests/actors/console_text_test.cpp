// The console's replies as text, and the PMP command's units at this edge.
#include <cmath>
#include <fstream>
#include <iterator>

#include <catch2/catch.hpp>

#include "actors/cli/console_commands.hpp"
#include "actors/cli/console_text.hpp"
#include "io/units.hpp"

using namespace darwin;

TEST_CASE("a plan reads as its verbs and the names of their objects",
          "[console]") {
  plan p;
  p.found = true;
  p.reward = 2;
  p.why = "one memory won the object hub";
  p.cues = 9;
  p.recalls = 4;
  plan_step pnp{4, {{3, 5}, {7}}, false, false};
  plan_step obs{10, {{11}}, false, true};
  plan_step end{6, {}, false, false};
  p.steps = {pnp, obs, end};
  const std::map<std::vector<uint16_t>, std::string> names{{{3, 5}, "fuse"},
                                                           {{7}, "stan"}};
  CHECK(cli::plan_text(p, names)
        == "plan, reward 2 (one memory won the object hub; 9 cues, 4 "
           "recalled): pnp fuse stan, [obs ?], int,\n");
  p.found = false;
  p.why = "no memory of this goal was recalled";
  CHECK(cli::plan_text(p, names)
        == "no relevant memory (no memory of this goal was recalled; 9 "
           "cues)\n");
  CHECK(cli::action_name(11) == "ali");
  CHECK(cli::action_name(12) == "12");
}

TEST_CASE("the console prints millimetres and degrees of SI replies",
          "[console]") {
  gripper_state g;
  g.width_m = 0.0125;
  g.current_a = 0.4;
  g.holding = true;
  CHECK(cli::gripper_text(g) == "  gripper 12.5 mm, 0.40 A, holding\n");
  joint_state s;
  s.chain = "arm";
  s.q = {0, M_PI / 2, -M_PI / 4};
  CHECK(cli::joints_text(s) == "  arm joints (deg): 0.0 90.0 -45.0\n");
  scene sc;
  object_pose o;
  o.object_id = "fuse";
  o.X_world_object.p = {0.5, -0.1, 0.02};
  o.X_world_object.qz = std::sin(M_PI / 12); // yaw 30 deg
  o.X_world_object.qw = std::cos(M_PI / 12);
  o.confidence = 0.9;
  sc.objects = {o};
  sc.events = {"appeared fuse"};
  CHECK(cli::scene_text(sc)
        == "  fuse     at (500.0 -100.0 20.0) mm, yaw 30.0 deg, confidence "
           "0.90\n  event: appeared fuse\n");
}

TEST_CASE("a PMP command's millimetres and degrees become SI and back",
          "[console]") {
  io::pmp_command c;
  c.target_mm[0] = 600;
  c.target_mm[1] = -200;
  c.target_mm[2] = 350;
  c.has_target = true;
  c.has_wrist = true;
  c.wrist_deg = 90;
  c.goal_code = 21;
  const pmp_request r = cli::pmp_request_of(c);
  CHECK(r.goal == pmp_goal::reach_curve);
  CHECK(r.target_m.x == Approx(0.6));
  CHECK(r.target_m.y == Approx(-0.2));
  CHECK(r.target_m.z == Approx(0.35));
  CHECK(r.wrist_rad == Approx(M_PI / 2));
  pmp_reply rep;
  rep.success = true;
  rep.predicted_m = {0.601, -0.2, 0.349};
  rep.joints_rad = {M_PI, -M_PI / 6};
  const io::pmp_answer a = cli::pmp_answer_of(rep);
  CHECK(a.success);
  CHECK(a.position_mm[0] == Approx(601));
  CHECK(a.position_mm[2] == Approx(349));
  REQUIRE(a.joints_deg.size() == 2);
  CHECK(a.joints_deg[0] == Approx(180));
  CHECK(a.joints_deg[1] == Approx(-30));
}

TEST_CASE("the console's commands come from one table: usage, argument "
          "counts and one-line messages",
          "[console]") {
  const auto* reach = cli::find_command("REACH");
  REQUIRE(reach != nullptr);
  CHECK(reach->word == "reach");
  CHECK(cli::find_command("exit")->word == "quit");
  CHECK(cli::find_command("rea") == nullptr); // a verb, not a command
  CHECK_FALSE(cli::argument_error(*reach, 3));
  CHECK(*cli::argument_error(*reach, 2)
        == "'reach' takes 3 arguments, got 2: reach X Y Z");
  CHECK(*cli::argument_error(*cli::find_command("status"), 1)
        == "'status' takes no arguments, got 1: status");
  CHECK(*cli::argument_error(*cli::find_command("encode"), 0)
        == "'encode' takes at least 1 argument, got 0: encode WORD...");
  CHECK(*cli::argument_error(*cli::find_command("help"), 2)
        == "'help' takes 0 to 1 arguments, got 2: help [WORD]");
  const std::vector<std::string> verbs{"rea", "grsp", "asm"};
  CHECK(cli::unknown_word("raech", verbs)
        == "unknown word 'raech': did you mean 'reach'? type a command "
           "('help' lists them) or a goal VERB NOUN (verbs: rea, grsp, asm)");
  CHECK(cli::unknown_word("zzz", verbs).find("did you mean")
        == std::string::npos);
  auto l = cli::split_line("  ! grasp  fuse#9 ");
  CHECK(l.expect_failure);
  CHECK(l.words == std::vector<std::string>{"grasp", "fuse#9"});
  CHECK(cli::split_line("# a comment").comment);
  CHECK(cli::split_line("   ").words.empty());
  // `help` lists every command and the verbs; each has a one-line help.
  const auto help = cli::help_text(verbs);
  for (const auto& c : cli::console_commands()) {
    INFO(c.word);
    CHECK(help.find("  " + c.usage) != std::string::npos);
    CHECK(cli::help_text(c.word));
  }
  CHECK(help.find("verbs: rea, grsp, asm") != std::string::npos);
  CHECK(cli::failed_lines_text({4, 9}, "run.txt")
        == "2 command(s) of run.txt failed (line 4, 9); a line expected to "
           "fail starts with '!'");
  CHECK_FALSE(cli::help_text("bogus"));
}

TEST_CASE("docs/console.md documents every console command", "[console]") {
  std::ifstream in{std::string{DARWIN_SOURCE_DIR} + "/docs/console.md"};
  REQUIRE(in);
  const std::string doc{std::istreambuf_iterator<char>(in), {}};
  for (const auto& c : cli::console_commands()) {
    INFO(c.word);
    CHECK(doc.find("| `" + c.word) != std::string::npos);
  }
}
