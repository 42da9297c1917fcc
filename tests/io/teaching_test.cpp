// Teaching a plan (io/observer/teaching.hpp, manual 7.6 NewAsm): the
// dialog's prompts, its checks, and the episode it writes.
#include <catch2/catch.hpp>

#include "io/hubs/vocabulary_file.hpp"
#include "io/observer/teaching.hpp"
#include "neural/memory/planner.hpp"
#include "neural/memory/schemas.hpp"

using namespace darwin;
using io::observer::teaching_dialog;
namespace mm = darwin::neural::memory;

namespace {

teaching_dialog dialog() {
  return teaching_dialog(io::load_vocabulary(io::default_vocabulary_path()));
}

bool same_rows(const std::vector<mm::sheet_row>& a,
               const std::vector<mm::sheet_row>& b) {
  if (a.size() != b.size())
    return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].kind != b[i].kind || a[i].payload != b[i].payload)
      return false;
  return true;
}

} // namespace

TEST_CASE("teaching: the manual's asm comf gives the shipped fuse-box "
          "episode",
          "[observer][teaching]") {
  auto d = dialog();
  CHECK_THAT(d.prompt(), Catch::StartsWith("NewAsm: the goal to teach"));
  CHECK(d.feed("Asm Comf").empty()); // the manual's capitals
  CHECK_THAT(d.prompt(), Catch::StartsWith("instruction 1 (a verb and its "
                                           "nouns, e.g. pnp fuse stan; end"));
  CHECK(d.feed("pnp fuse stan").empty());
  CHECK_THAT(d.prompt(), Catch::StartsWith("instruction 2"));
  CHECK(d.feed("ali fuse stan").empty());
  CHECK(d.feed("end").empty());
  CHECK_THAT(d.prompt(), Catch::StartsWith("the reward (a whole number from 0 "
                                           "to 40, lower is better"));
  CHECK(d.feed("3").empty());
  REQUIRE(d.finished());
  CHECK(same_rows(d.rows(), mm::fuse_box_assembly()));
  CHECK(d.verb() == "asm");
  CHECK(d.noun() == "comf");
  CHECK(d.summary() == "asm comf: pnp fuse stan, ali fuse stan; reward 3");
  // It plans like the shipped one.
  mm::episodic_memory mem;
  mem.store(mm::encode(d.rows()));
  const auto r =
    mm::make_plan(mem, {mm::act::assemble,
                        mm::object_code("comf"),
                        {mm::object_code("fuse"), mm::object_code("stan")},
                        {},
                        {}});
  REQUIRE(r.found);
  REQUIRE(r.steps.size() == 3);
  CHECK(r.steps[0].action == mm::act::pick_place);
}

TEST_CASE("teaching: the goal in two lines, a sub-goal, and an instruction "
          "on the goal's object",
          "[observer][teaching]") {
  auto d = dialog();
  CHECK(d.feed("stac").empty());
  CHECK_THAT(d.prompt(), Catch::StartsWith("the object of 'stac'"));
  CHECK(d.feed("fbox").empty());
  CHECK(d.feed("asm comf").empty()); // a goal verb: a sub-goal
  CHECK(d.feed("rea").empty());      // on the goal's object
  CHECK(d.feed("help").empty());
  CHECK(d.feed("END").empty());
  CHECK(d.feed("5").empty());
  REQUIRE(d.finished());
  const auto rows = d.rows();
  REQUIRE(rows.size() == 8);
  CHECK(rows[0].kind == mm::row_kind::sub_goal);
  CHECK(rows[0].payload == std::vector<int>{mm::act::assemble});
  CHECK(rows[1].kind == mm::row_kind::object_arg);
  CHECK(rows[2].kind == mm::row_kind::action);
  CHECK(rows[3].payload == std::vector<int>{mm::act::seek_help});
  CHECK(rows[5].kind == mm::row_kind::user_reward);
  CHECK(rows[5].payload == std::vector<int>{5});
  CHECK(rows[6].payload == std::vector<int>{7});
  CHECK(rows[7].payload == mm::object_code("fbox"));
  CHECK_NOTHROW(mm::encode(rows));
}

TEST_CASE("teaching: every line that does not fit names what is wrong and "
          "keeps the prompt",
          "[observer][teaching]") {
  auto d = dialog();
  auto refused = [&](const std::string& line, const std::string& says) {
    const auto before = d.prompt();
    const auto why = d.feed(line);
    INFO("line '" << line << "': " << why);
    CHECK_THAT(why, Catch::Contains(says));
    CHECK(d.prompt() == before);
  };
  refused("", "empty line");
  refused("asn comf", "unknown verb 'asn' (did you mean 'asm'?)");
  refused("asm comf stan", "a verb and one noun");
  refused("int comf", "cannot be a goal");
  refused("asm cmof", "unknown noun 'cmof' (did you mean 'comf'?)");
  REQUIRE(d.feed("asm comf").empty());
  refused("end", "at least one instruction");
  refused("pnp fuse", "'pnp' takes 2 nouns, not 1");
  refused("help fuse", "'help' takes no noun, not 1");
  refused("rea fuse stan", "one noun or none");
  refused("int", "type 'end'");
  refused("pnq fuse stan", "did you mean 'pnp'");
  refused("pnp fuse sta", "unknown noun 'sta'");
  refused("end now", "takes nothing after it");
  // 5 instructions of 3 rows fill 15 of the 16 rows; a sixth does not fit.
  for (int i = 0; i < 5; ++i)
    REQUIRE(d.feed("pnp fuse stan").empty());
  refused("ali fuse stan", "the sheet holds no more");
  REQUIRE(d.feed("obs").empty()); // one row still fits
  refused("obs", "0 are left of 16");
  REQUIRE(d.feed("end").empty());
  refused("3abc",
          "whole number from 0 to 40 (41 marks a failed goal), not '3abc'");
  refused("42", "not '42'");
  refused("41", "41 marks a failed goal");
  refused("-1", "not '-1'");
  refused("3 4", "one whole number");
  REQUIRE(d.feed("3").empty());
  CHECK(d.finished());
  CHECK(d.rows().size() == 20);
  CHECK_NOTHROW(mm::encode(d.rows()));
}

TEST_CASE("teaching: cancel at any prompt teaches nothing",
          "[observer][teaching]") {
  auto d = dialog();
  REQUIRE(d.feed("asm comf").empty());
  REQUIRE(d.feed("pnp fuse stan").empty());
  CHECK(d.feed("Cancel").empty());
  CHECK(d.cancelled());
  CHECK_FALSE(d.finished());
  CHECK_THROWS_AS(d.rows(), std::logic_error);
  CHECK(d.feed("end") == "the dialog has ended");
}
