#include "actors/cli/console_commands.hpp"

#include <sstream>

#include "io/text/numbers.hpp"
#include "io/text/words.hpp"

namespace darwin::cli {

namespace {

constexpr std::size_t many = command_spec::many;

std::string joined(const std::vector<std::string>& xs) {
  std::string out;
  for (const auto& x : xs)
    out += (out.empty() ? "" : ", ") + x;
  return out;
}

// `text` wrapped at 76 columns, each line after the first indented by
// `indent` spaces.
std::string wrapped(const std::string& text, std::size_t indent,
                    std::size_t first_column) {
  std::istringstream in{text};
  std::string out, word;
  std::size_t column = first_column;
  while (in >> word) {
    if (column + 1 + word.size() > 76 && column > indent) {
      out += "\n" + std::string(indent, ' ');
      column = indent;
    } else if (column > first_column || !out.empty()) {
      out += ' ';
      ++column;
    }
    out += word;
    column += word.size();
  }
  return out;
}

} // namespace

const std::vector<command_spec>& console_commands() {
  static const std::vector<command_spec> table = {
    {"help", 0, 1, "help [WORD]", "this list, or one command's help"},
    {"answer", 1, 1, "answer 1|0",
     "answer the observer's question while a goal waits (1: the scene is "
     "fixed, go on; 0: give up); the bare 1 or 0 works too"},
    {"status", 0, 0, "status", "restarts and health of every service"},
    {"names", 0, 0, "names", "every name the directory knows"},
    {"peers", 0, 0, "peers",
     "the deployment's other nodes: up, lost or refused, and their "
     "services"},
    {"ping", 1, 1, "ping NAME", "who serves NAME: node and generation"},
    {"encode", 1, many, "encode WORD...",
     "the hubs' stimulus code of each word"},
    {"restart", 1, 1, "restart NAME", "stop and respawn a service"},
    {"fault", 1, 1, "fault NAME",
     "make a service fail as if it threw (only with "
     "darwin.debug.faults=true: exercises supervision)"},
    {"reach", 3, 3, "reach X Y Z",
     "simulate a PMP reach to (X Y Z) mm through the learnt body schema"},
    {"plan", 2, many, "plan VERB NOUN [in NOUN...]",
     "ask memory for a plan (the nouns after 'in' are the scene)"},
    {"memory", 0, 0, "memory", "the memory's version, episodes and density"},
    {"scene", 0, 0, "scene",
     "what the OPC sees now (from the camera's pixels) and what appeared, "
     "moved or vanished since the last look"},
    {"grasp", 1, 1, "grasp ID",
     "reach the object where vision sees it, close, check opening and "
     "current, lift"},
    {"insert", 2, 2, "insert ID TARGET",
     "align the held object over TARGET's free hole from vision, descend, "
     "release (TARGET/K picks hole K)"},
    {"release", 0, 0, "release", "open the gripper where it is"},
    {"arm", 0, 0, "arm", "the robot's joints, as robot_io reads them"},
    {"stop", 0, 0, "stop",
     "interrupt the running goal at once: it fails (interrupted by the "
     "user) and the arm halts where it is, within one control period of "
     "the cell; typed while a goal runs, it is read at once"},
    {"world", 2, 5, "world remove ID | world put KIND X Y YAW",
     "take an object out of the simulated cell, or put a new one on its "
     "table at (X Y) mm turned by YAW deg: faults for the stories, also "
     "while a goal waits for an answer"},
    {"newasm", 0, 0, "newasm",
     "teach a plan (manual 7.6): the goal, one instruction per line (a "
     "verb and its nouns, e.g. pnp fuse stan), end, the reward; stored in "
     "memory, then the goal runs; cancel stops"},
    {"quit", 0, 0, "quit",
     "end the console (a local console shuts the node down; a remote one "
     "only disconnects)"},
  };
  return table;
}

const command_spec* find_command(const std::string& word) {
  const auto w = io::lower(word);
  const std::string name = w == "exit" ? "quit" : w;
  for (const auto& c : console_commands())
    if (c.word == name)
      return &c;
  return nullptr;
}

console_line split_line(const std::string& line) {
  console_line out;
  std::size_t at = line.find_first_not_of(" \t\r");
  if (at != std::string::npos && line[at] == '!') {
    out.expect_failure = true;
    ++at;
  }
  if (at == std::string::npos)
    return out;
  std::istringstream in{line.substr(at)};
  for (std::string w; in >> w;) {
    if (out.words.empty() && w[0] == '#') {
      out.comment = true;
      return out;
    }
    out.words.push_back(w);
  }
  return out;
}

std::string failed_lines_text(const std::vector<std::size_t>& lines,
                              const std::string& source) {
  std::string numbers;
  for (auto n : lines)
    numbers += (numbers.empty() ? "" : ", ") + std::to_string(n);
  return std::to_string(lines.size()) + " command(s) "
         + (source.empty() ? "" : "of " + source + " ") + "failed (line "
         + numbers + "); a line expected to fail starts with '!'";
}

std::optional<std::string> argument_error(const command_spec& c,
                                          std::size_t n) {
  if (n >= c.min_args && n <= c.max_args)
    return std::nullopt;
  std::string wanted;
  if (c.min_args == c.max_args)
    wanted = c.min_args == 0   ? "no arguments"
             : c.min_args == 1 ? "1 argument"
                               : std::to_string(c.min_args) + " arguments";
  else if (c.max_args == many)
    wanted = "at least " + std::to_string(c.min_args) + " argument"
             + (c.min_args == 1 ? "" : "s");
  else
    wanted = std::to_string(c.min_args) + " to " + std::to_string(c.max_args)
             + " arguments";
  return "'" + c.word + "' takes " + wanted + ", got " + std::to_string(n)
         + ": " + c.usage;
}

std::string unknown_word(const std::string& word,
                         const std::vector<std::string>& verbs) {
  std::vector<std::string> known = verbs;
  for (const auto& c : console_commands())
    known.push_back(c.word);
  const auto near = io::closest_word(word, known);
  std::string out = "unknown word " + io::quoted(word) + ": ";
  if (!near.empty())
    out += "did you mean '" + near + "'? ";
  return out + "type a command ('help' lists them) or a goal VERB NOUN (verbs: "
         + joined(verbs) + ")";
}

std::string help_text(const std::vector<std::string>& verbs) {
  std::string out = "console commands:\n";
  auto row = [&](const std::string& usage, const std::string& help) {
    std::string line = "  " + usage;
    if (line.size() < 30)
      line += std::string(30 - line.size(), ' ');
    else
      line += "\n" + std::string(30, ' ');
    out += line + wrapped(help, 30, 30) + "\n";
  };
  row("VERB NOUN...", "a goal for the observer, e.g. asm comf or Rea FBox "
                      "(also the verb alone, then the noun on the next line); "
                      "verbs: "
                        + joined(verbs));
  for (const auto& c : console_commands())
    row(c.usage, c.help);
  out += "  (a line starting with '!' is expected to fail: scripts replaying "
         "errors)\n";
  return out;
}

std::optional<std::string> help_text(const std::string& word) {
  const auto* c = find_command(word);
  if (c == nullptr)
    return std::nullopt;
  return c->usage + ": " + c->help + "\n";
}

} // namespace darwin::cli
