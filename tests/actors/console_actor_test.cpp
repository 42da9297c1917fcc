// The console as an actor (docs/console.md): lines in, the goal's story
// and the observer's prompts out as they come; on CAF's test scheduler,
// where a line may arrive while a goal runs. Then 10 000 seeded hostile
// lines with goals and answers among them, and the remote console over a
// real socket.
#include <algorithm>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include <caf/actor_system.hpp>
#include <caf/send.hpp>

#include "actors/cli/console.hpp"
#include "actors/cli/remote_console.hpp"
#include "actors/fixture.hpp"
#include "actors/observer.hpp"
#include "actors/observer_helpers.hpp"
#include "actors/services.hpp"
#include "fuzz_lines.hpp"
#include "io/rpc/line_client.hpp"

using namespace darwin;
using darwin::test::node_fixture;
using namespace darwin::test::observer;

namespace {

// A console on a test node: what it wrote, and how each line ended.
struct console_probe {
  std::string text;
  std::vector<cli::line_result> results;
  caf::actor actor;

  explicit console_probe(node_fixture& n) {
    cli::console_output o;
    o.write = [this](const std::string& t) { text += t; };
    o.done = [this](cli::line_result r) { results.push_back(r); };
    actor = cli::spawn_console(n.sys, n.node, n.ctx, std::move(o));
  }
  ~console_probe() { caf::anon_send(actor, stop_atom::value); }

  // The manual's 7.4 up to the user's 1: the fuse taken out, rea fuse, the
  // fuse put back; returns what the 1 wrote.
  std::string story_74(node_fixture& n) {
    type(n, "world remove fuse#1");
    type(n, "rea fuse");
    type(n, "world put fuse 620 130 0");
    return type(n, "1");
  }

  // Types a line and runs the node until nothing is left (timeouts fire
  // only when `fire`); returns what the line wrote.
  std::string type(node_fixture& n, const std::string& line,
                   bool fire = false) {
    const auto from = text.size();
    cli::send_line(actor, line);
    n.run(fire);
    return text.substr(from);
  }
};

} // namespace

SCENARIO("console: a goal in the manual's words and forms, and one-line "
         "messages for malformed lines",
         "[console][observer]") {
  temp_dir dir;
  node_fixture n(builtin_services(), observer_cell, 3, false,
                 cell("fuse_box", dir.path));
  console_probe con{n};
  WHEN("the goal is typed in two lines, in any case") {
    CHECK(con.type(n, "ASM") == "which object? (a noun, e.g. comf)\n");
    const auto story = con.type(n, "Comf");
    THEN("the observer runs memory's plan and the story is printed") {
      CHECK_THAT(story, Catch::StartsWith("memory:   plan pnp fuse stan, ali "
                                          "fuse stan, int"));
      CHECK_THAT(story, Catch::Contains("simulator: inserted stan#1"));
      CHECK_THAT(story, Catch::Contains("observer: asm comf done"));
      REQUIRE(con.results.size() == 2);
      CHECK(con.results[0].ok);
      CHECK(con.results[1].ok);
    }
  }
  WHEN("the goal is typed again once it is done") {
    con.type(n, "asm comf");
    const auto again = con.type(n, "asm comf");
    THEN("it is done at once: the fuse is in the stand, nothing is asked") {
      CHECK_THAT(again, Catch::Contains("asm comf already done: fuse#1 is in "
                                        "hole"));
      CHECK_THAT(again, !Catch::Contains("grasp"));
      CHECK_THAT(again, !Catch::Contains("1 or 0"));
      REQUIRE(con.results.size() == 2);
      CHECK(con.results[1].ok);
    }
  }
  WHEN("lines are malformed") {
    const std::vector<std::pair<std::string, std::string>> cases = {
      {"", "error: empty line: type a command ('help' lists them) or a goal "
           "VERB NOUN\n"},
      {"raech 1 2 3", "error: unknown word 'raech': did you mean 'reach'?"},
      {"reach 500abc 0 0",
       "error: reach X (mm) must be a number, not '500abc'\n"},
      {"reach 1 2", "error: 'reach' takes 3 arguments, got 2: reach X Y Z\n"},
      {"status now", "error: 'status' takes no arguments, got 1: status\n"},
      {"answer 1", "error: no goal is waiting for an answer\n"},
      {"asm cmof", "error: darwin::unknown_word: unknown noun 'cmof'"},
      {"plan asm comf on fuse",
       "error: plan VERB NOUN [in NOUN...]: the third word must be 'in'"},
      // Control characters come back visible, never raw (#38 S19).
      {"asm\x1b[2Jx comf", "error: unknown word 'asm\\x1b[2Jx'"},
      {"world put fu\x1b]0;t\x07se 1 2 3",
       "error: darwin::invalid_argument: no object model "
       "'fu\\x1b]0;t\\x07se'"},
    };
    THEN("each gets one line saying what is expected, and fails") {
      for (const auto& [line, said] : cases) {
        INFO(line);
        const auto out = con.type(n, line);
        CHECK_THAT(out, Catch::StartsWith(said));
        CHECK(std::count(out.begin(), out.end(), '\n') == 1);
        REQUIRE_FALSE(con.results.empty());
        CHECK_FALSE(con.results.back().ok);
      }
    }
  }
  WHEN("a line is expected to fail") {
    con.type(n, "! grasp fuse#9");
    con.type(n, "! status");
    THEN("its outcome is inverted, and a success is said") {
      REQUIRE(con.results.size() == 2);
      CHECK(con.results[0].ok);
      CHECK_FALSE(con.results[1].ok);
      CHECK_THAT(con.text, Catch::Contains("expected to fail"));
    }
  }
  WHEN("the fuse is taken out of the cell, then put back") {
    CHECK(con.type(n, "world remove fuse#1")
          == "removed fuse#1 from the cell\n");
    const auto missing = con.type(n, "grsp fuse");
    CHECK(con.results.back().ok); // it ends at the observer's question
    CHECK(con.type(n, "world put fuse 620 130 15")
          == "put fuse#1 on the table\n");
    const auto back = con.type(n, "1");
    THEN("the grasp fails, the observer asks, and after 1 it succeeds") {
      CHECK_THAT(missing, Catch::Contains("grsp fuse: failed (not_found: fuse "
                                          "is not in the PlaceMap"));
      CHECK_THAT(missing, Catch::Contains("observer asks: "));
      CHECK_THAT(back, Catch::Contains("observer: grsp fuse done"));
      CHECK(con.results.back().ok);
    }
    AND_THEN("bad places and ids are refused in one line") {
      CHECK_THAT(con.type(n, "world put fuse 5000 0 0"),
                 Catch::Contains("is off the table"));
      CHECK_THAT(con.type(n, "world put fuse 1x 0 0"),
                 Catch::Contains("world put X (mm) must be a number"));
      // #38 S17: both were accepted.
      CHECK_THAT(con.type(n, "world put fuse 620 130 1e308"),
                 Catch::Contains("YAW (deg) must be within -360 to 360"));
      CHECK_THAT(con.type(n, "world put fuse 0x10 130 0"),
                 Catch::Contains("world put X (mm) must be a number"));
      CHECK_THAT(con.type(n, "world remove bogus#3"),
                 Catch::Contains("no object 'bogus#3' in the cell"));
      CHECK_THAT(
        con.type(n, "world move fuse#1"),
        Catch::Contains("'world' takes remove ID or put KIND X Y YAW"));
    }
  }
  WHEN("the user quits") {
    con.type(n, "quit");
    THEN("the line says so") {
      REQUIRE(con.results.size() == 1);
      CHECK(con.results[0].quit);
    }
  }
}

SCENARIO("stop interrupts a goal", "[console][observer][story]") {
  temp_dir dir;
  auto fuse_box = cell("fuse_box", dir.path);
  node_fixture n(builtin_services(), observer_cell, 3, false,
                 [fuse_box](node_context& c) {
                   fuse_box(c);
                   c.options<observer_options>().store_failures = true;
                 });
  console_probe con{n};
  // Message by message until `step` has begun (bounded by jobs).
  auto until_begun = [&](const std::string& step) {
    for (int jobs = 0; jobs < 400000; ++jobs) {
      if (con.text.find("observer: " + step) != std::string::npos)
        return true;
      if (!n.sched.try_run_once())
        return false;
    }
    return false;
  };
  GIVEN("asm comf runs its second step, ali fuse stan") {
    cli::send_line(con.actor, "asm comf");
    REQUIRE(until_begun("ali fuse stan"));
    WHEN("the user types stop") {
      const auto from = con.text.size();
      con.type(n, "stop");
      const auto story = con.text.substr(from);
      THEN("the goal fails at once, interrupted, the arm halts, nothing "
           "after it runs, and the failure is stored") {
        CHECK_THAT(story, Catch::Contains("goal 1 (asm comf) interrupted; the "
                                          "arm halted at joints"));
        CHECK_THAT(story, Catch::Contains("interrupted by the user"));
        CHECK_THAT(story, !Catch::Contains("ali fuse stan: ok"));
        CHECK_THAT(story, !Catch::Contains("inserted"));
        // What it did (pnp), stored as a failure: 41, the highest energy.
        CHECK_THAT(story,
                   Catch::Contains("stored the experience as episode 2"));
        CHECK_THAT(story, Catch::Contains("reward 41"));
        REQUIRE(con.results.size() == 2);
        // The goal's line failed; stop's did what it was asked.
        CHECK(std::count_if(con.results.begin(), con.results.end(),
                            [](const cli::line_result& r) { return r.ok; })
              == 1);
        AND_WHEN("the goal is typed again") {
          const auto again = con.type(n, "asm comf");
          THEN("it starts cleanly and inserts the fuse (the stored failure "
               "anticipates nothing)") {
            CHECK_THAT(again, Catch::Contains("simulator: inserted stan#1"));
            CHECK_THAT(again, Catch::Contains("asm comf done"));
            CHECK(con.results.back().ok);
          }
        }
      }
    }
  }
  GIVEN("asm comf stopped in its first step, before any step ended") {
    cli::send_line(con.actor, "asm comf");
    REQUIRE(until_begun("pnp fuse stan"));
    const auto story = con.type(n, "stop");
    THEN("nothing is stored, and the story says why") {
      CHECK_THAT(story, Catch::Contains("the trace holds no action"));
      CHECK_THAT(story, Catch::Contains("interrupted by the user"));
      CHECK_THAT(con.type(n, "asm comf"), Catch::Contains("asm comf done"));
    }
  }
  WHEN("stop is typed while nothing runs") {
    const auto said = con.type(n, "stop");
    THEN("it says so, and the arm is free to move") {
      CHECK_THAT(said, Catch::StartsWith("no goal was running; the arm halted "
                                         "at joints"));
      CHECK(con.results.back().ok);
      CHECK_THAT(con.type(n, "asm comf"), Catch::Contains("asm comf done"));
    }
  }
}

static void manual_74(io::cell_engine engine) {
  temp_dir dir;
  node_fixture n(builtin_services(), observer_cell, 3, false,
                 cell("reach_only", dir.path, "fuse_box", "tx90l", engine));
  console_probe con{n};
  GIVEN("the fuse is not in the cell") {
    con.type(n, "world remove fuse#1");
    WHEN("the user types rea fuse") {
      const auto asked = con.type(n, "rea fuse");
      THEN("the search fails, memory has no plan, the observer asks") {
        CHECK_THAT(asked, Catch::Contains("fin: failed (not_found"));
        CHECK_THAT(asked, Catch::Contains("observer: asking for help, then "
                                          "fin again (no relevant memory "
                                          "after fin failed"));
        CHECK_THAT(asked, Catch::Contains("observer asks: I cannot go on with "
                                          "'rea fuse': fin failed"));
        CHECK(con.results.back().ok); // the line ends at the prompt
        AND_WHEN("the user puts the fuse back and types 1") {
          con.type(n, "world put fuse 620 130 0");
          const auto after = con.type(n, "1");
          THEN("the search runs again and the reach succeeds") {
            CHECK_THAT(after, Catch::Contains("[help]: ok [body 2 5]"));
            CHECK_THAT(after, Catch::Contains("fin: ok [body 18 19 23]"));
            CHECK_THAT(after, Catch::Contains("observer: rea fuse done"));
            CHECK(con.results.back().ok);
          }
          THEN("the experience is stored before the goal is done") {
            CHECK_THAT(after, Catch::Contains(
                                "memory:   stored the experience as episode 1 "
                                "(12 rows, 4 actions, reward 4)\nobserver: "
                                "rea fuse done"));
            auto m = n.ask<memory_stats>(n.lookup<memory_actor>("memory"),
                                         stats_atom::value);
            REQUIRE(m);
            CHECK(m->episodes == 2);
            CHECK(m->version == 2);
          }
        }
        AND_WHEN("the user types something else, then 0") {
          const auto junk = con.type(n, "yes");
          const auto gave_up = con.type(n, "0");
          THEN("the observer asks again, then the goal fails with the "
               "reason") {
            CHECK_THAT(junk, Catch::Contains("type 1 (the scene is fixed) or 0 "
                                             "(give up), not 'yes'"));
            // #38 S13: the line that was no answer fails (it counted ok).
            CHECK_FALSE(con.results[con.results.size() - 2].ok);
            CHECK_THAT(gave_up, Catch::Contains("goal failed: the user gave up "
                                                "(the user typed 0)"));
            CHECK_FALSE(con.results.back().ok);
          }
        }
        AND_WHEN("nobody answers") {
          n.run(true); // the timers fire: the answer's time is up
          THEN("the goal gives up with that reason") {
            CHECK_THAT(con.text, Catch::Contains("goal failed: the user gave "
                                                 "up (no answer within 120 "
                                                 "s)"));
          }
        }
      }
    }
  }
}

SCENARIO("manual 7.4: the search fails, the observer asks for help, the "
         "user puts the fuse back and types 1, the reach succeeds",
         "[console][observer][story]") {
  manual_74(io::cell_engine::kinematic);
}

SCENARIO("physics: manual 7.4: the search fails in the physics cell, the "
         "observer asks for help, the user puts the fuse back and types 1",
         "[console][observer][story][physics]") {
  manual_74(io::cell_engine::mujoco);
}

SCENARIO("manual 7.4 with ask-reward: the user types the reward of what "
         "the goal learnt, and memory stores it with that reward",
         "[console][observer][learning]") {
  temp_dir dir;
  node_fixture n(builtin_services(), observer_cell, 3, false,
                 [&](node_context& c) {
                   cell("reach_only", dir.path)(c);
                   c.options<observer_options>().ask_reward = true;
                 });
  console_probe con{n};
  GIVEN("the 7.4 story up to the user's 1") {
    const auto asked = con.story_74(n);
    THEN("the observer asks for the reward before it stores") {
      CHECK_THAT(asked, Catch::Contains(
                          "observer asks: the reward for what 'rea fuse' "
                          "learnt (4 actions): a whole number from 0 to 40, "
                          "lower is better, or - for the self-reward 4 "
                          "(answer N or answer -)"));
      CHECK_THAT(asked, !Catch::Contains("stored the experience"));
    }
    WHEN("the user types a word, then 2") {
      const auto junk = con.type(n, "good");
      const auto stored = con.type(n, "2");
      THEN("the word gets the prompt again, and 2 is stored as the user's "
           "reward") {
        CHECK_THAT(junk, Catch::Contains("type a whole number from 0 to 40, "
                                         "or - for the self-reward 4, not "
                                         "'good'"));
        CHECK_THAT(stored, Catch::Contains("memory:   stored the experience as "
                                           "episode 1 (12 rows, 4 actions, "
                                           "reward 2 typed)"));
        CHECK_THAT(stored, Catch::Contains("observer: rea fuse done"));
        auto m = n.ask<memory_stats>(n.lookup<memory_actor>("memory"),
                                     stats_atom::value);
        REQUIRE(m);
        CHECK(m->episodes == 2);
      }
    }
    WHEN("the user types -") {
      const auto stored = con.type(n, "-");
      THEN("the self-reward is stored") {
        CHECK_THAT(stored, Catch::Contains("episode 1 (12 rows, 4 actions, "
                                           "reward 4)"));
      }
    }
    WHEN("nobody answers") {
      n.run(true);
      THEN("the self-reward is stored, saying so") {
        CHECK_THAT(con.text, Catch::Contains("reward 4 (no answer in time: "
                                             "the self-reward)"));
        CHECK_THAT(con.text, Catch::Contains("observer: rea fuse done"));
      }
    }
  }
}

SCENARIO("manual 7.4, a store that fails: the memory directory cannot take "
         "the new version, the goal says so and memory is as it was",
         "[console][observer][learning]") {
  temp_dir dir;
  node_fixture n(builtin_services(), observer_cell, 3, false,
                 cell("reach_only", dir.path));
  console_probe con{n};
  GIVEN("the 7.4 story, with the memory directory read-only") {
    // Read-only for anyone but root; for root too, the next version's
    // temporary file is a directory already, which no open() can write.
    const std::string blocker =
      dir.path + "/v000002.json.tmp." + std::to_string(::getpid());
    REQUIRE(std::system(("mkdir -p '" + blocker + "' && touch '" + blocker
                         + "/x' && chmod 0555 '" + dir.path + "'")
                          .c_str())
            == 0);
    const auto after = con.story_74(n);
    std::system(("chmod 0755 '" + dir.path + "'").c_str());
    THEN("the goal reports the failed store, and ends done") {
      CHECK_THAT(after, Catch::Contains("memory:   not learnt: memory did not "
                                        "store the experience (12 rows, 4 "
                                        "actions, reward 4)"));
      CHECK_THAT(after, Catch::Contains("persist_failed"));
      CHECK_THAT(after, Catch::Contains("memory unchanged"));
      CHECK_THAT(after, Catch::Contains("observer: rea fuse done"));
    }
    THEN("memory holds its one episode, in version 1") {
      auto m = n.ask<memory_stats>(n.lookup<memory_actor>("memory"),
                                   stats_atom::value);
      REQUIRE(m);
      CHECK(m->episodes == 1);
      CHECK(m->version == 1);
    }
  }
}

static void manual_75(io::cell_engine engine) {
  temp_dir dir;
  node_fixture n(builtin_services(), observer_cell, 3, false,
                 cell("reach_only", dir.path, "fuse_box", "tx90l", engine));
  console_probe con{n};
  GIVEN("the 7.4 story has run: its experience is episode 1") {
    REQUIRE_THAT(con.story_74(n), Catch::Contains("stored the experience"));
    WHEN("the user types rea comf, and the fuse-box cell has no fuse box") {
      const auto asked = con.type(n, "rea comf");
      THEN("the search fails and memory's new plan goes on with help") {
        CHECK_THAT(asked, Catch::Contains("fin: failed (not_found: comf"));
        CHECK_THAT(asked, Catch::Contains("memory:   new plan help, fin, rea, "
                                          "int (reward 4; failure context "
                                          "recalled a memory"));
        CHECK_THAT(asked, !Catch::Contains("asking for help, then"));
        CHECK_THAT(asked, Catch::Contains("observer asks: I cannot go on with "
                                          "'rea comf'."));
        AND_WHEN("the user puts a fuse box down and types 1") {
          con.type(n, "world put comf 520 -250 0");
          const auto after = con.type(n, "1");
          THEN("the reach succeeds, and nothing new is stored") {
            CHECK_THAT(after, Catch::Contains("observer: rea comf done"));
            CHECK_THAT(after, !Catch::Contains("stored the experience"));
            auto m = n.ask<memory_stats>(n.lookup<memory_actor>("memory"),
                                         stats_atom::value);
            REQUIRE(m);
            CHECK(m->episodes == 2);
          }
        }
      }
    }
  }
}

SCENARIO("manual 7.5: what 7.4 learnt is recalled in a new context: rea "
         "comf with no fuse box recovers from memory without exploring",
         "[console][observer][story][learning]") {
  manual_75(io::cell_engine::kinematic);
}

SCENARIO("physics: manual 7.5: what 7.4 learnt is recalled in a new context in "
         "the physics cell",
         "[console][observer][story][learning][physics]") {
  manual_75(io::cell_engine::mujoco);
}

SCENARIO("exploration through the hubs' body->action map: the search "
         "fails, the observer looks again before it asks, and the goal learns "
         "what worked",
         "[console][observer][learning][explore]") {
  temp_dir dir;
  auto services = observer_cell;
  services.push_back("hubs");
  node_fixture n(builtin_services(), services, 3, false, [&](node_context& c) {
    cell("reach_only", dir.path)(c);
    c.options<observer_options>().explore =
      io::observer::explore_policy::propose;
  });
  console_probe con{n};
  GIVEN("the fuse is not in the cell") {
    con.type(n, "world remove fuse#1");
    WHEN("the user types rea fuse") {
      const auto asked = con.type(n, "rea fuse");
      THEN("the map's obs runs first, then the observer asks") {
        CHECK_THAT(asked, Catch::Contains("observer: trying [obs], then fin "
                                          "again"));
        CHECK_THAT(asked, Catch::Contains("[obs]: ok [body 25 26]"));
        CHECK_THAT(asked, Catch::Contains("observer: asking for help, then "
                                          "fin again"));
        AND_WHEN("the user puts the fuse back and types 1") {
          con.type(n, "world put fuse 620 130 0");
          const auto after = con.type(n, "1");
          THEN("the goal is done and stores what worked, without the look "
               "that changed nothing") {
            CHECK_THAT(after, Catch::Contains(
                                "stored the experience as episode 1 (12 rows, "
                                "6 actions, reward 5; left out 2 step(s) "
                                "that changed nothing)"));
            CHECK_THAT(after, Catch::Contains("observer: rea fuse done"));
          }
        }
      }
    }
  }
}

SCENARIO("a fuse just beyond the grasp's reach: the body->action map's push "
         "brings it back, and the next time memory pushes first",
         "[console][observer][learning][explore]") {
  temp_dir dir;
  auto services = observer_cell;
  services.push_back("hubs");
  node_fixture n(builtin_services(), services, 3, false, [&](node_context& c) {
    cell("reach_only", dir.path)(c);
    c.options<observer_options>().explore =
      io::observer::explore_policy::propose;
  });
  console_probe con{n};
  GIVEN("the fuse lies 18 mm beyond the TX90L's task workspace") {
    con.type(n, "world remove fuse#1");
    con.type(n, "world put fuse 968 100 0");
    WHEN("the user types grsp fuse") {
      const auto first = con.type(n, "grsp fuse");
      THEN("the grasp is out of reach, the map's push runs, the grasp holds "
           "and the goal stores what it did") {
        CHECK_THAT(first, Catch::Contains("fuse#1 is out of reach"));
        CHECK_THAT(first, Catch::Contains("[body 3 4]")); // reach_fail
        CHECK_THAT(first, Catch::Contains("observer: trying [push fuse], then "
                                          "grsp fuse again"));
        CHECK_THAT(first, Catch::Contains("grsp fuse: ok"));
        CHECK_THAT(first, Catch::Contains("stored the experience as episode "
                                          "1"));
        CHECK_THAT(first, Catch::Contains("observer: grsp fuse done"));
      }
      AND_WHEN("the fuse is put down there again and the user types grsp "
               "fuse") {
        con.type(n, "release");
        con.type(n, "world remove fuse#1");
        con.type(n, "world put fuse 970 -60 0");
        const auto second = con.type(n, "grsp fuse");
        THEN("memory's new plan after the failed reach pushes, without "
             "exploring") {
          CHECK_THAT(second, Catch::Contains("memory:   new plan push fuse, "
                                             "grsp fuse, int"));
          CHECK_THAT(second, !Catch::Contains("observer: trying"));
          CHECK_THAT(second, Catch::Contains("observer: grsp fuse done"));
        }
      }
    }
  }
}

static void manual_76(io::cell_engine engine) {
  temp_dir dir;
  node_fixture n(builtin_services(), observer_cell, 3, false,
                 cell("reach_only", dir.path, "fuse_box", "tx90l", engine));
  console_probe con{n};
  auto memory = n.lookup<memory_actor>("memory");
  GIVEN("asm comf is unknown") {
    CHECK_THAT(con.type(n, "asm comf"),
               Catch::Contains("goal failed: no relevant memory for 'asm "
                               "comf'"));
    WHEN("the user types NewAsm and the manual's dialog") {
      CHECK_THAT(con.type(n, "NewAsm"),
                 Catch::StartsWith("NewAsm: the goal to teach"));
      CHECK_THAT(con.type(n, "asm comf"), Catch::StartsWith("instruction 1"));
      // A wrong line keeps the prompt; the line fails.
      CHECK_THAT(con.type(n, "pnp fuse"),
                 Catch::StartsWith("error: 'pnp' takes 2 nouns, not 1\n"
                                   "instruction 1"));
      CHECK_FALSE(con.results.back().ok);
      CHECK_THAT(con.type(n, "pnp fuse stan"),
                 Catch::StartsWith("instruction 2"));
      con.type(n, "ali fuse stan");
      CHECK_THAT(con.type(n, "end"), Catch::StartsWith("the reward"));
      // While the dialog runs, a command word is an instruction too.
      CHECK_THAT(con.type(n, "status"),
                 Catch::Contains("the reward must be a whole number"));
      const auto story = con.type(n, "3");
      THEN("memory stores the plan and the goal runs from it") {
        CHECK_THAT(story, Catch::StartsWith("taught: asm comf: pnp fuse stan, "
                                            "ali fuse stan; reward 3\n"
                                            "memory:   stored the taught plan "
                                            "as episode 1 (10 rows); now asm "
                                            "comf\n"));
        CHECK_THAT(story, Catch::Contains("simulator: inserted stan#1"));
        CHECK_THAT(story, Catch::Contains("observer: asm comf done"));
        CHECK(con.results.back().ok);
        auto m = n.ask<memory_stats>(memory, stats_atom::value);
        REQUIRE(m);
        CHECK(m->episodes == 2);
        AND_THEN("the console is back to commands") {
          CHECK_THAT(con.type(n, "status"), Catch::Contains("memory: up"));
        }
      }
    }
    WHEN("the user cancels") {
      con.type(n, "newasm");
      con.type(n, "asm comf");
      CHECK(con.type(n, "cancel") == "teaching cancelled: nothing taught\n");
      THEN("nothing is stored") {
        auto m = n.ask<memory_stats>(memory, stats_atom::value);
        REQUIRE(m);
        CHECK(m->episodes == 1);
      }
    }
  }
}

SCENARIO("manual 7.6: NewAsm teaches asm comf to a memory that knows only "
         "the reach, memory stores it and the goal then inserts the fuse",
         "[console][observer][story][teaching]") {
  manual_76(io::cell_engine::kinematic);
}

SCENARIO("physics: manual 7.6: NewAsm teaches asm comf, and the goal then "
         "inserts the fuse as the physics judges it",
         "[console][observer][story][teaching][physics]") {
  manual_76(io::cell_engine::mujoco);
}

TEST_CASE("fuzz: 10 000 console lines with goals and answers among them: "
          "every line ends, the node answers status, memory unchanged",
          "[console][fuzz]") {
  temp_dir dir;
  // Learning off: a random goal that explores and gets a random 1 would
  // rightly store what it learnt (tested in learning_test.cpp).
  node_fixture n(builtin_services(), observer_cell, 3, false,
                 [&](node_context& c) {
                   cell("fuse_box", dir.path)(c);
                   c.options<observer_options>().learn = false;
                 });
  auto memory = n.lookup<memory_actor>("memory");
  auto before = n.ask<memory_stats>(memory, stats_atom::value);
  REQUIRE(before);
  console_probe con{n};
  // Known words with junk arguments (no restart: the crash tests do that;
  // no scene: a frame is slow under the sanitizers), verbs and nouns.
  fuzz::lines gen{7,
                  {"status",
                   "names",
                   "ping",
                   "encode",
                   "reach",
                   "plan",
                   "memory",
                   "grasp",
                   "insert",
                   "release",
                   "arm",
                   "help",
                   "answer",
                   "quit",
                   "exit",
                   "rea",
                   "grsp",
                   "push",
                   "asm",
                   "pnp",
                   "ali",
                   "fin",
                   "stac",
                   "fuse",
                   "stan",
                   "comf",
                   "fbox",
                   "1",
                   "0",
                   "!",
                   "#",
                   "help rea",
                   "plan asm comf in",
                   "ping observer"}};
  std::mt19937 rng{11};
  const char* goals[] = {"asm comf",  "rea stan", "grsp fuse",
                         "push stan", "rea comf", "stac fuse"};
  const char* answers[] = {"1", "0", "answer 1", "answer 0", "2", "yes"};
  int sent = 0, goals_sent = 0;
  while (sent < 10000) {
    // A burst of lines arrives before the node runs: lines and answers
    // meet a goal that runs.
    const int burst = 1 + static_cast<int>(rng() % 12);
    for (int k = 0; k < burst && sent < 10000; ++k, ++sent) {
      const auto dice = rng() % 500;
      if (dice == 0) {
        cli::send_line(con.actor, goals[rng() % 6]);
        ++goals_sent;
      } else if (dice < 20) {
        cli::send_line(con.actor, answers[rng() % 6]);
      } else {
        cli::send_line(con.actor, gen.next());
      }
    }
    n.run(rng() % 50 == 0); // now and then the timers fire
  }
  n.run(true);
  n.run(true);
  CHECK(goals_sent > 10);
  CHECK(con.results.size() == 10000);
  const auto tail = con.type(n, "status");
  CHECK_THAT(tail, Catch::Contains("observer: up, 0 restart(s)"));
  CHECK(con.results.back().ok);
  auto after = n.ask<memory_stats>(memory, stats_atom::value);
  REQUIRE(after);
  CHECK(after->version == before->version);
  CHECK(after->episodes == before->episodes);
  CHECK(con.text.find("request_timeout") == std::string::npos);
  CHECK(con.text.find("unexpected_message") == std::string::npos);
}

TEST_CASE("the remote console: the same commands over TCP, AUTH first, a "
          "marker after each reply, quit ends only the session",
          "[console][rpc]") {
  node_config cfg;
  cfg.set("scheduler.max-threads", 2);
  cfg.set("logger.verbosity", caf::atom("quiet"));
  auto ctx = std::make_shared<node_context>();
  ctx->node = "remote";
  {
    caf::actor_system sys{cfg};
    auto node = start_node(sys, ctx, {"hubs"});
    {
      auto server = cli::serve_console(sys, node, ctx, "127.0.0.1", 0, "t0k3n");
      io::line_client c{"127.0.0.1", server->port(), std::chrono::seconds(20)};
      c.connect();
      // The reply to one line: its text lines, then whether it succeeded.
      auto reply = [&c](std::vector<std::string>& lines) {
        lines.clear();
        for (;;) {
          auto l = c.read_line();
          if (!l.empty() && l[0] == cli::end_of_reply)
            return l == "\x1e ok";
          lines.push_back(l);
        }
      };
      std::vector<std::string> lines;
      CHECK(reply(lines)); // the greeting
      CHECK_THAT(lines.at(0), Catch::Contains("send AUTH TOKEN first"));
      c.send("ping hubs");
      CHECK_FALSE(reply(lines));
      CHECK_THAT(lines.at(0), Catch::StartsWith("error: this console needs "
                                                "AUTH TOKEN first"));
      c.send("AUTH wrong");
      CHECK_FALSE(reply(lines));
      c.send("AUTH t0k3n");
      CHECK(reply(lines));
      c.send("ping hubs");
      CHECK(reply(lines));
      CHECK(lines == std::vector<std::string>{"hubs@remote generation 0"});
      c.send("pnig hubs");
      CHECK_FALSE(reply(lines));
      CHECK_THAT(lines.at(0), Catch::Contains("did you mean 'ping'?"));
      c.send("quit");
      CHECK(reply(lines));
      CHECK_THROWS_AS(c.read_line(), io::line_error); // the session ended
      // ... and the node did not: a new session answers.
      io::line_client d{"127.0.0.1", server->port(), std::chrono::seconds(20)};
      d.connect();
      d.read_line(); // greeting
      d.read_line(); // its marker
      d.send("AUTH t0k3n");
      CHECK(d.read_line() == "authenticated");
      // Three wrong tokens close the connection.
      io::line_client e{"127.0.0.1", server->port(), std::chrono::seconds(20)};
      e.connect();
      e.read_line(); // greeting
      e.read_line(); // its marker
      for (int k = 0; k < 2; ++k) {
        e.send("AUTH guess" + std::to_string(k));
        CHECK_THAT(e.read_line(), Catch::StartsWith("error: this console"));
        e.read_line(); // its marker
      }
      e.send("AUTH guess2");
      CHECK(e.read_line() == "error: 3 wrong tokens: connection closed");
      e.read_line(); // its marker
      CHECK_THROWS_AS(e.read_line(), io::line_error);
    }
    caf::anon_send_exit(node.root, caf::exit_reason::user_shutdown);
  }
}

SCENARIO("a console that goes away while its goal asks for help: the goal "
         "gives up at once and another console's goal is not busy",
         "[console][observer]") {
  temp_dir dir;
  node_fixture n(builtin_services(), observer_cell, 3, false,
                 cell("fuse_box", dir.path));
  auto first = std::make_unique<console_probe>(n);
  first->type(n, "world remove fuse#1");
  const auto asked = first->type(n, "rea fuse");
  REQUIRE_THAT(asked, Catch::Contains("type 1, or 0 to give up"));
  first.reset(); // the console stops, as a remote one does when it leaves
  n.run();       // no timer fires: the answer timeout plays no part
  console_probe second{n};
  second.type(n, "world put fuse 620 130 0");
  const auto next = second.type(n, "rea fuse");
  CHECK_THAT(next, !Catch::Contains("busy"));
  CHECK_THAT(next, Catch::Contains("observer: rea fuse done"));
}
