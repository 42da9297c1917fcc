#pragma once
/// @file
/// The observer's core (the manual's central executive, sections 5.1, 5.2,
/// 7.3; docs/observer.md): one user goal from words to its end, without CAF.
/// It asks for one thing at a time (a `command`: look at the scene, ask the
/// memory, run a primitive) and is told how it went (on_scene, on_plan,
/// on_primitive, on_lost); the observer actor only carries these to the
/// services and back, so every story is tested here with plain values.
///
/// A goal's states:
/// ```
///  start --> looking --scene--> planning --plan--> running step i
///               ^                   |                 |  |  |
///               |      no plan: explore hook ------+  |  |  +-- sub-goal:
///               |      (report, failed)            |  |  |      push a frame,
///               |                                  v  |  |      planning
///               +-- service lost, resumes left -- failed  |
///                   (look again, resume step i)           |
///   running --step ok--> step i+1 ... last step or `int` --> frame done
///   (the parent's sub-goal step ok; the root's: done)
///   running --step failed--> replanning (body state, plans sent)
///   replanning --plan--> running step 0 of the new plan
///   replanning --no plan--> explore hook (report, failed)
///   any --deadline--> failed
/// ```
/// Working memory: the PlaceMap (the last scene), the goal stack (one frame
/// per goal and encapsulated sub-goal) and the present trace (every
/// executed action and the body state after it, in the sheet's grammar).

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "io/errc.hpp"
#include "io/observer/experience.hpp"
#include "neural/hubs/hubs.hpp"
#include "neural/memory/planner.hpp"

namespace darwin::io::observer {

/// An object as the OPC sees it (world frame, SI).
struct seen_object {
  std::string id;   ///< "fuse#1"
  std::string kind; ///< its noun, "fuse"
  Eigen::Vector3d at_m = Eigen::Vector3d::Zero();
  double yaw_rad = 0;
  /// Its size along its own x, y and z (zero: not known).
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();
  /// Where the fingers close on it, in its own frame (zero: not known).
  Eigen::Vector3d grasp_m = Eigen::Vector3d::Zero();
  /// Its holes' entries where it is (world frame; none: no holes known).
  std::vector<Eigen::Vector3d> holes_m = {};
};

/// The plan types are the memory's own (neural/memory/planner.hpp): a
/// plan request (the goal, the scene's objects and, after a failure, the
/// body state and the plans already sent, all hub codes), a step (an
/// action slot and its objects' hub codes; a sub-goal is planned and run),
/// and the answer (the steps, the reward, the winning memories' sheets).
using neural::memory::plan_query;
using neural::memory::plan_result;
using neural::memory::plan_step;

/// What the observer needs done next; exactly one is outstanding at a time.
struct command {
  enum class kind {
    look, ///< refresh the PlaceMap from the OPC -> on_scene
    /// a search that did not find its object: the arm to its rest
    /// posture (out of the camera's way), then look again -> on_scene
    look_from_rest,
    ask_plan, ///< send `query` to memory -> on_plan
    reach,    ///< an executed reach of the tool point to to_m -> on_primitive
    grasp,    ///< grasp `object` (an OPC id) -> on_primitive
    release,  ///< open the gripper where it is -> on_primitive
    push,     ///< a push stroke from from_m to to_m -> on_primitive
    /// close the empty gripper where it is (a closed hand pushes: an open
    /// one's fingers straddle what they meet) -> on_primitive
    close_hand,
    align, ///< align the held `object` into `target`, release -> on_primitive
    ask_user, ///< seek help: print `text`, wait for the answer -> on_primitive
    /// the body->action map's explorative actions for the failed body
    /// state `query.body` (the hubs) -> on_proposals
    propose,
  };
  kind what = kind::look;
  std::string object, target; ///< OPC ids
  Eigen::Vector3d from_m = Eigen::Vector3d::Zero(),
                  to_m = Eigen::Vector3d::Zero();
  plan_query query;
  std::string text; ///< what it is for, for people ("over stan#1")
};

const char* to_string(command::kind k);

/// How a primitive ended: ok, or an error code's name ("grasp_failed",
/// "unreachable_target", ...) and why.
struct outcome {
  bool ok = true;
  errc code = errc::none;
  std::string why;
  /// `why`: what it did, for people (shown after the step's "ok").
  static outcome success(std::string why = {}) {
    return {true, errc::none, std::move(why)};
  }
  static outcome failure(errc code, std::string why) {
    return {false, code, std::move(why)};
  }
};

/// Progress, in the order it happened.
struct report {
  enum class kind {
    accepted,      ///< the goal's words were understood
    plan_received, ///< a plan for a goal or sub-goal
    step_started,
    step_done, ///< with the body state after it (ok or not)
    replanned, ///< a new plan after a failed step
    explored,  ///< no plan after a failed step: exploring (asking for help)
    resumed,   ///< a service was lost; the step runs again
    prompt,    ///< the user is asked for help
    done,
    failed, ///< with the reason
  };
  kind what = kind::accepted;
  int depth = 0; ///< 0: the user's goal, 1..: sub-goals
  bool ok = true;
  std::string text;
  std::vector<int> body; ///< step_done: the body state written
};

const char* to_string(report::kind k);

enum class state { idle, looking, planning, running, replanning, done, failed };

const char* to_string(state s);

/// What a goal does when memory has no plan after a failed step (the
/// exploration): see goal_options::explore.
enum class explore_policy { help, quit, propose, random };

/// Every policy with its name (options, stories).
const std::vector<std::pair<explore_policy, const char*>>&
  choices(explore_policy);

/// Why a goal the user stopped failed.
inline constexpr const char* interrupted_reason = "interrupted by the user";

struct goal_options {
  int max_depth = 3;   ///< nested sub-goals below the user's goal
  int max_replans = 3; ///< new plans per goal or sub-goal after failures
  /// What the goal does when memory has no plan after a failed step (the
  /// exploration): help asks the user (the manual's seek help: 1, the
  /// scene is fixed, and the failed step runs again; 0, give up), "quit"
  /// fails the goal with the reason; propose asks the body->action map
  /// for the failed state and tries its proposals in turn (each once per
  /// goal, help last); random chooses among quitting, help and the
  /// proposals with a generator seeded by explore_seed (the manual chose
  /// at random). An exploration that went well is followed by a look and
  /// the failed step again.
  explore_policy explore = explore_policy::help;
  uint32_t explore_seed = 1; ///< "random": the choices' seed
  int max_explorations = 2;  ///< per goal; then the goal fails
  int max_resumes = 2;       ///< steps run again after a lost service, per goal
  double approach_m = 0.10;  ///< `rea`: the tool this far above the object
  double carry_m = 0.08;     ///< `pnp`: carried this far above the place
  /// `pnp`: the object is put down this far from the target (at least
  /// clear of both footprints by place_clearance_m), on the table towards
  /// where the object was (so the place lies between two places the robot
  /// reached), lowered until its bottom is set_down_m above the table.
  double place_from_target_m = 0.08;
  double place_clearance_m = 0.02;
  double set_down_m = 0.002;
  /// A part counts as inserted (a goal whose effect holds is done at once)
  /// when vision sees its frame this close to a hole's axis and this far
  /// below the hole's entry.
  double inserted_within_m = 0.003;
  /// `push`: the stroke's direction (world, horizontal) and length. The
  /// default runs sideways (+y): a stroke towards the robot ends where an
  /// industrial arm can no longer point its tool down so low (the TX90L
  /// within ~0.56 m of its base).
  Eigen::Vector3d push_direction{0.0, 1.0, 0.0};
  double push_m = 0.06;
  /// The footprint (x, y) of the task workspace, where grasps are made
  /// (both zero: not known). An object outside it is pushed towards its
  /// centre instead: back into reach.
  Eigen::Vector2d reach_min_m = Eigen::Vector2d::Zero(),
                  reach_max_m = Eigen::Vector2d::Zero();
  /// The stroke starts this far behind the centre of an object whose
  /// footprint is not known (a fuse's half-length and the finger's radius,
  /// 16 mm, and a little room): an object a little beyond the grasp's
  /// reach, over the margin where the body schema is still trusted, can
  /// still be pushed closer.
  double push_behind_m = 0.025;
  /// With the object's size known, the stroke starts this far behind
  /// its back face instead (the finger's radius, 6 mm, and room).
  double push_clearance_m = 0.01;
  /// The fingertips run this far over the base of an object whose size is
  /// not known (below a fuse's top face, 18 mm, clear of the table with
  /// the finger's radius, 6 mm); known, this far below its top face (a
  /// higher stroke keeps the tool pointing down closer to the robot's
  /// base), but no lower than push_height_m.
  double push_height_m = 0.009;
  double push_below_top_m = 0.012;
  /// A goal whose verb is one primitive (rea, grsp, push, fin, obs) and of
  /// which memory has no plan runs that primitive on the goal's object (on
  /// the first request only: after a failure, no plan means no plan).
  bool primitive_goals = true;
  /// A goal done after exploring becomes an experience (experience()).
  bool learn = true;
  /// A failed goal's trace becomes one too (with failure_reward).
  bool store_failures = false;
};

/// A goal, from its words to done or failed.
class goal {
public:
  /// `v` needs the verbs, nouns and the body states named
  /// <primitive>_ok / _fail (search, reach, grasp, push, pick_place, align,
  /// observe, help); throws std::invalid_argument naming a missing one.
  explicit goal(neural::vocabulary v, goal_options o = {});

  /// Starts a goal ("asm", {"comf"}); words are matched without case.
  /// Throws std::invalid_argument naming an unknown verb or noun, a wrong
  /// number of nouns, or a goal already running.
  command start(const std::string& verb, const std::vector<std::string>& nouns);

  /// The answers to the outstanding command. Each returns the next command,
  /// or nothing when the goal ended (done() or failed()). Calling one that
  /// does not answer the outstanding command throws std::logic_error.
  std::optional<command> on_scene(std::vector<seen_object> objects);
  std::optional<command> on_plan(const plan_result& p);
  /// The body->action map's actions (slots) for the failed state.
  std::optional<command> on_proposals(const std::vector<int>& actions);
  std::optional<command> on_primitive(const outcome& o);
  /// The outstanding command's service crashed, restarted or timed out:
  /// the PlaceMap is refreshed and the current step runs again from its
  /// start (at most max_resumes times per goal), else the goal fails.
  std::optional<command> on_lost(const std::string& why);
  /// The goal's deadline passed: it fails with that reason.
  void on_deadline();
  /// The user stopped it (`stop`): it fails, "interrupted by the user",
  /// with its trace as it was (learnt() gives it as a failure when
  /// store_failures is on). False when it was not running.
  bool on_interrupt();

  state now() const noexcept { return state_; }
  bool finished() const noexcept {
    return state_ == state::done || state_ == state::failed;
  }
  /// Why it failed (empty while running or done).
  const std::string& reason() const noexcept { return reason_; }
  /// The reports since the last call.
  std::vector<report> take_reports();
  /// The present trace, and as rows of the sheet's grammar (an action row,
  /// its object rows, its body-state row, per executed action).
  const std::vector<trace_entry>& present() const noexcept { return trace_; }
  std::vector<neural::memory::sheet_row> present_rows() const;
  /// What this goal learnt, once it ended: nothing (and why, in
  /// `why_not`) while it runs, when it was done without exploring (memory
  /// already knew all it did), when it failed (unless store_failures), or
  /// when its trace does not fit the sheet even summarised. An exploration
  /// that changed nothing (the failed step failed again after it, with the
  /// same body state) is left out with that repeated failure, and so is a
  /// failed step that failed the same way again at once. The rule that
  /// summarises a trace longer than the sheet's 20 rows: first the body
  /// states of the steps that went well are left out (not of the help
  /// answers), from the first on; then a failure memory's plan recovered
  /// from (no exploration before the step's success) with that recovery,
  /// from the first on (memory knows it); then the steps that went well
  /// before the first failure (memory had them), from the first on; a trace
  /// that still needs more rows is not stored, with the count in `why_not`.
  std::optional<experience> learnt(std::string* why_not = nullptr) const;
  /// Explorations so far (help asked after memory had no plan).
  int explorations() const noexcept { return explorations_; }
  /// The PlaceMap: what the last look saw.
  const std::vector<seen_object>& place_map() const noexcept { return seen_; }
  /// The body state named `name` ("reach_fail"); throws for another name.
  const std::vector<int>& body_state(const std::string& name) const;

private:
  struct frame {
    int action = 0;
    std::vector<int> object; ///< the goal's noun's hub code
    std::string noun;
    plan_result plan;
    std::size_t step = 0;
    std::vector<std::vector<int>> sent;
    int replans = 0;
  };

  static command look_command();
  command ask_plan(const std::vector<int>& body);
  std::optional<command> begin_step();
  command issue(); // the current step's current primitive
  std::optional<command> finish_step(const outcome& o);
  // The body state's name a step of `action` that ended with `o` writes.
  static std::string body_state_after(int action, const outcome& o);
  std::optional<command> frame_done();
  std::optional<command> fail(const std::string& why);
  std::optional<command> explore(const std::string& why);
  std::optional<command> explore_with(int action, const std::string& why);
  // The step's primitives into prims_, or why it cannot run.
  std::optional<outcome> build_primitives(const plan_step& s);
  static bool is_primitive(int action);
  std::string noun_of(const std::vector<int>& code) const;
  const seen_object* bound(const std::string& noun) const;
  const seen_object* bound_id(const std::string& id) const;
  /// What already holds of plan `p`'s effect (its last action: an object
  /// in the hand, a part in a hole of its target), said for people; empty
  /// when it does not hold yet.
  std::string already_done(const plan_result& p) const;
  std::string verb_word(int action) const;
  std::string step_text(const plan_step& s) const;
  void say(report::kind k, std::string text, bool ok = true,
           std::vector<int> body = {});
  void expect(bool ok, const char* what) const;

  neural::vocabulary v_;
  goal_options o_;
  state state_ = state::idle;
  std::string reason_;
  std::vector<frame> frames_;
  std::vector<seen_object> seen_;
  std::vector<report> reports_;
  std::vector<trace_entry> trace_;
  // The current step: its primitives and the one outstanding.
  std::vector<command> prims_;
  std::size_t prim_ = 0;
  bool check_scene_ = false; ///< the step's look decides it (fin, obs)
  std::string bound_noun_;   ///< fin: the object searched for
  int resumes_ = 0;
  int explorations_ = 0;
  bool resuming_ = false;         ///< the look before a step runs again
  bool looked_from_rest_ = false; ///< this step's search looked again
  bool holding_ = false;
  std::string held_; ///< the OPC id of what the hand holds
  command::kind waiting_ = command::kind::look;
  command last_; ///< the outstanding command, sent again after a loss
  std::string last_failure_;     ///< the last failed step and why, for reasons
  std::vector<int> failed_body_; ///< the body state the failure left
  std::string explore_why_;      ///< why the goal explores now
  std::vector<int> tried_;       ///< explorative actions tried (propose)
  std::vector<std::string> explored_; ///< each exploration, for the note
  uint32_t explore_draws_ = 0;        ///< "random": choices made so far
};

} // namespace darwin::io::observer
