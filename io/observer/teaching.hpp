#pragma once
/// @file
/// Teaching a plan in the proto-language (manual 7.6, `NewAsm`;
/// docs/observer.md, Teaching): the root goal (a verb and a noun), one
/// instruction per line (a verb and its nouns, `pnp fuse stan`), `end`,
/// then the reward. Each line is checked against the vocabulary; a line
/// that does not fit gets a message naming what is wrong and the same
/// prompt again. The result is one episode in the sheet's grammar (action
/// and sub-goal rows with their object rows, terminate, the user's reward,
/// the goal rows). Pure; the console runs it.

#include <string>
#include <vector>

#include "neural/hubs/hubs.hpp"
#include "neural/memory/sheet.hpp"

namespace darwin::io::observer {

class teaching_dialog {
public:
  /// Throws std::invalid_argument when the vocabulary lacks `int`.
  explicit teaching_dialog(neural::vocabulary v);

  /// What the user is asked now.
  std::string prompt() const;

  /// One typed line. Returns "" when it was taken (the next prompt() then
  /// says what comes next), else why it was not (the same prompt stays).
  /// `cancel` at any prompt ends the dialog with nothing taught.
  std::string feed(const std::string& line);

  bool finished() const noexcept { return stage_ == stage::done; }
  bool cancelled() const noexcept { return stage_ == stage::cancelled; }

  /// Once finished: the episode, the goal's words and a summary
  /// ("asm comf: pnp fuse stan, ali fuse stan; reward 3").
  std::vector<neural::memory::sheet_row> rows() const;
  const std::string& verb() const noexcept { return verb_; }
  const std::string& noun() const noexcept { return noun_; }
  int reward() const noexcept { return reward_; }
  std::string summary() const;

  /// Instructions the sheet holds after the goal's four rows (terminate,
  /// reward, goal, goal object): rows of 1 + nouns each, 16 in all.
  static constexpr int instruction_rows = neural::memory::rows - 4;

private:
  enum class stage {
    goal_verb,
    goal_noun,
    instruction,
    reward,
    done,
    cancelled
  };
  struct instruction {
    int action = 0;
    bool sub_goal = false;
    std::vector<std::string> nouns;
  };

  const neural::vocabulary::verb* find_verb(const std::string& w) const;
  const neural::vocabulary::noun* find_noun(const std::string& w) const;
  std::string unknown_verb(const std::string& w) const;
  std::string unknown_noun(const std::string& w) const;
  std::string take_goal(const std::vector<std::string>& words);
  std::string take_instruction(const std::vector<std::string>& words);
  int rows_used() const;

  neural::vocabulary v_;
  stage stage_ = stage::goal_verb;
  std::string verb_, noun_;
  int action_ = 0;
  std::vector<int> object_;
  std::vector<instruction> steps_;
  int reward_ = -1;
};

} // namespace darwin::io::observer
