/// @file
/// The checks CAF does not make of a deployment file and of its parser's
/// errors (actors/config_file_internal.hpp), from every option's row.

#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <map>

#include <caf/actor_system_config.hpp>
#include <caf/config_value.hpp>
#include <caf/pec.hpp>
#include <caf/settings.hpp>

#include "actors/config_file_internal.hpp"
#include "actors/node.hpp"
#include "io/text/words.hpp"
#include "messages/registry.hpp"

namespace darwin::config_detail {

const std::map<std::string, table_entry>& option_table() {
  static const std::map<std::string, table_entry> table = [] {
    std::map<std::string, table_entry> t;
    for (auto& r : option_rows(node_option_blocks())) {
      for (auto dot = r.key.find('.'); dot != std::string::npos;
           dot = r.key.find('.', dot + 1))
        t[r.key.substr(0, dot)].group = true;
      t[r.key].row = r;
    }
    return t;
  }();
  return table;
}

namespace {

bool holds(const caf::config_value& v, const table_entry& o) {
  if (o.group)
    return caf::holds_alternative<caf::settings>(v);
  switch (o.row.kind) {
  case option_kind::string:
    return caf::holds_alternative<std::string>(v);
  case option_kind::choice:
    return caf::holds_alternative<std::string>(v)
           && std::count(o.row.choices.begin(), o.row.choices.end(),
                         caf::get<std::string>(v))
                > 0;
  case option_kind::boolean:
    return caf::holds_alternative<bool>(v);
  case option_kind::integer:
    return caf::holds_alternative<int64_t>(v)
           && caf::get<int64_t>(v) >= o.row.min
           && caf::get<int64_t>(v) <= o.row.max;
  case option_kind::duration:
    return caf::holds_alternative<caf::timespan>(v);
  case option_kind::string_list: {
    if (!caf::holds_alternative<caf::config_value::list>(v))
      return false;
    for (auto& x : caf::get<caf::config_value::list>(v))
      if (!caf::holds_alternative<std::string>(x))
        return false;
    return true;
  }
  }
  return false;
}

std::string describe(const table_entry& o) {
  return o.group ? "a section such as [darwin.pmp]" : describe_value(o.row);
}

// CAF drops a value of the wrong type without a word: read the file raw and
// check each darwin option ourselves.
} // namespace

std::string check_file_text(const std::string& path) {
  std::ifstream in{path, std::ios::binary};
  const std::string text{std::istreambuf_iterator<char>{in},
                         std::istreambuf_iterator<char>{}};
  const std::string where = "deployment file '" + path + "'";
  if (text.rfind("\xEF\xBB\xBF", 0) == 0)
    return where
           + " starts with a UTF-8 byte-order mark: save it without "
             "one";
  std::map<std::string, int> sections;
  int line = 1;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= text.size(); ++i) {
    if (i < text.size() && text[i] == '\r')
      return where + " has Windows line ends (CR LF) at line "
             + std::to_string(line) + ": convert it ('sed -i \"s/\\r$//\" "
             + path + "')";
    if (i < text.size() && text[i] == '\0')
      return where + " holds a NUL byte at line " + std::to_string(line);
    if (i < text.size() && text[i] != '\n')
      continue;
    auto l = text.substr(start, i - start);
    const auto a = l.find_first_not_of(" \t");
    const auto b = l.find_last_not_of(" \t");
    if (a != std::string::npos && l[a] == '[' && l[b] == ']') {
      const auto name = l.substr(a + 1, b - a - 1);
      auto [it, fresh] = sections.emplace(name, line);
      if (!fresh)
        return where + ": section [" + name + "] appears twice (lines "
               + std::to_string(it->second) + " and " + std::to_string(line)
               + "): the second would silently override the first";
    }
    start = i + 1;
    ++line;
  }
  return {};
}

std::string check_file_types(const std::string& path) {
  if (auto msg = check_file_text(path); !msg.empty())
    return msg;
  auto raw = caf::actor_system_config::parse_config_file(path.c_str());
  if (!raw)
    return "cannot parse deployment file '" + path
           + "': " + caf::to_string(raw.error());
  auto group = raw->find("darwin");
  if (group == raw->end())
    return "deployment file '" + path + "' has no [darwin] section";
  if (!caf::holds_alternative<caf::settings>(group->second))
    return "deployment file '" + path + "': 'darwin' is not a section";
  std::string msg;
  std::function<void(const caf::settings&, const std::string&)> check;
  check = [&](const caf::settings& xs, const std::string& prefix) {
    for (auto& kv : xs) {
      if (!msg.empty())
        return;
      auto key = prefix + kv.first;
      auto i = option_table().find(key);
      if (i == option_table().end()) {
        msg = "deployment file '" + path + "': unknown option darwin." + key;
        return;
      }
      if (!holds(kv.second, i->second)) {
        msg = "deployment file '" + path + "': darwin." + key + " = "
              + caf::to_string(kv.second) + " is not " + describe(i->second);
        return;
      }
      if (i->second.group)
        check(caf::get<caf::settings>(kv.second), key + ".");
    }
  };
  check(caf::get<caf::settings>(group->second), "");
  return msg;
}

/// CAF's parser errors ("parser_error(not_an_option, ...)") as a user
/// would say them, naming the option and what is wrong with its value.
std::string describe_parse_error(const caf::error& err) {
  const auto text = caf::to_string(err);
  if (err.category() != caf::atom("parser"))
    return "invalid configuration: " + darwin::describe(err);
  std::string arg;
  const std::string tag = "\"argument\" = \"";
  if (auto at = text.find(tag); at != std::string::npos) {
    auto from = at + tag.size();
    arg = text.substr(from, text.find('"', from) - from);
  }
  const auto eq = arg.find('=');
  const auto name = arg.substr(0, eq);
  const auto value = eq == std::string::npos ? "" : arg.substr(eq + 1);
  const auto code = static_cast<caf::pec>(err.code());
  if (code == caf::pec::not_an_option) {
    // The closest node option, when the key (after --darwin.) is a
    // plausible typo of one.
    const std::string prefix = "--darwin.";
    std::vector<std::string> known;
    for (const auto& [key, meta] : option_table())
      known.push_back(key);
    const auto near = name.rfind(prefix, 0) == 0
                        ? io::closest_word(name.substr(prefix.size()), known)
                        : std::string{};
    return std::string{unknown_node_option} + " '" + name + "'"
           + (near.empty() ? "" : " (did you mean '" + prefix + near + "'?)")
           + " ('darwin run --long-help' lists them)";
  }
  if (arg.empty())
    return "invalid configuration: " + caf::to_string(code);
  auto key = name.rfind("--", 0) == 0 ? name.substr(2) : name;
  auto i = key.rfind("darwin.", 0) == 0 ? option_table().find(key.substr(7))
                                        : option_table().end();
  return "node option " + name + ": '" + value + "' is not "
         + (i != option_table().end() ? describe(i->second) : "a valid value")
         + " (" + caf::to_string(code) + ")";
}

std::vector<std::string> nested_sections_as_args(const std::string& path) {
  auto raw = caf::actor_system_config::parse_config_file(path.c_str());
  std::vector<std::string> out;
  if (!raw)
    return out;
  auto d = raw->find("darwin");
  if (d == raw->end() || !caf::holds_alternative<caf::settings>(d->second))
    return out;
  for (auto& [group, xs] : caf::get<caf::settings>(d->second))
    if (caf::holds_alternative<caf::settings>(xs))
      for (auto& [key, v] : caf::get<caf::settings>(xs)) {
        auto text = caf::holds_alternative<std::string>(v)
                      ? caf::get<std::string>(v)
                      : caf::to_string(v);
        out.push_back("--darwin." + group + "." + key + "=" + text);
      }
  return out;
}

void bools_as_flags(std::vector<std::string>& args) {
  for (auto it = args.begin(); it != args.end();) {
    const auto eq = it->find('=');
    const auto key = it->substr(0, eq);
    auto t = key.rfind("--darwin.", 0) == 0 ? option_table().find(key.substr(9))
                                            : option_table().end();
    if (t != option_table().end() && !t->second.group
        && t->second.row.kind == option_kind::boolean
        && eq != std::string::npos) {
      const auto value = it->substr(eq + 1);
      if (value == "true") {
        *it = key;
      } else if (value == "false") {
        it = args.erase(it);
        continue;
      }
    }
    ++it;
  }
}

void* storage_of(node_context& c, const option_block& b) {
  if (b.type == typeid(node_options))
    return static_cast<node_options*>(&c);
  return c.services.ensure(b);
}

namespace {

/// Every integer within its range, every duration positive, every choice
/// one of its names, then each block's own rules.
class value_checker : public option_visitor {
public:
  std::string bad;

  void visit(std::string&, const option_meta&) override {}
  void visit(bool&, const option_meta&) override {}
  void visit(uint16_t& x, const option_meta& m) override { in_range(x, m); }
  void visit(uint32_t& x, const option_meta& m) override { in_range(x, m); }
  void visit(option_duration& x, const option_meta& m) override {
    if (bad.empty() && x <= option_duration{0})
      bad = "darwin." + m.key + " must be positive";
  }
  void visit(std::vector<std::string>&, const option_meta&) override {}
  void visit(option_choice&, const option_meta&) override {}

private:
  void in_range(int64_t v, const option_meta& m) {
    if (!bad.empty() || (v >= m.min && v <= m.max))
      return;
    bad = "darwin." + m.key + " must be "
          + (m.max == std::numeric_limits<int64_t>::max()
               ? "at least " + std::to_string(m.min)
               : std::to_string(m.min) + "-" + std::to_string(m.max))
          + ", not " + std::to_string(v);
  }
};

} // namespace

std::string check_values(node_config& cfg) {
  if (auto msg = cfg.apply_choices(); !msg.empty())
    return msg;
  value_checker c;
  for (const auto& b : node_option_blocks()) {
    auto* x = storage_of(cfg.values, b);
    b.visit(x, c);
    if (!c.bad.empty())
      return c.bad;
    if (auto msg = b.check(x); !msg.empty())
      return msg;
  }
  return {};
}

} // namespace darwin::config_detail
