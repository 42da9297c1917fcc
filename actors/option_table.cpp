/// @file
/// Option rows from option blocks, and their Markdown table.

#include "actors/option_table.hpp"

#include <limits>
#include <sstream>

namespace darwin {

namespace {

std::string quoted(const std::string& s) {
  return "\"" + s + "\"";
}

class row_maker : public option_visitor {
public:
  std::vector<option_row> rows;

  void visit(std::string& x, const option_meta& m) override {
    add(m, option_kind::string, quoted(x));
  }
  void visit(bool& x, const option_meta& m) override {
    add(m, option_kind::boolean, x ? "true" : "false");
  }
  void visit(uint16_t& x, const option_meta& m) override {
    add(m, option_kind::integer, std::to_string(x));
  }
  void visit(uint32_t& x, const option_meta& m) override {
    add(m, option_kind::integer, std::to_string(x));
  }
  void visit(option_duration& x, const option_meta& m) override {
    add(m, option_kind::duration, duration_text(x));
  }
  void visit(std::vector<std::string>& x, const option_meta& m) override {
    std::string t = "[";
    for (const auto& s : x)
      t += (t.size() > 1 ? ", " : "") + quoted(s);
    add(m, option_kind::string_list, t + "]");
  }
  void visit(option_choice& x, const option_meta& m) override {
    add(m, option_kind::choice, quoted(x.names.at(x.current)));
    rows.back().choices = x.names;
  }

private:
  void add(const option_meta& m, option_kind k, std::string text) {
    option_row r;
    r.key = m.key;
    r.kind = k;
    r.min = m.min;
    r.max = m.max;
    r.default_text = std::move(text);
    r.help = m.help;
    rows.push_back(std::move(r));
  }
};

std::string join(const std::vector<std::string>& xs, const char* sep) {
  std::string out;
  for (const auto& x : xs)
    out += (out.empty() ? "" : sep) + x;
  return out;
}

} // namespace

std::vector<option_row> option_rows(const std::vector<option_block>& blocks) {
  row_maker m;
  for (const auto& b : blocks) {
    auto defaults = b.copy(nullptr);
    b.visit(defaults.get(), m);
  }
  return m.rows;
}

std::string describe_value(const option_row& row) {
  switch (row.kind) {
  case option_kind::string:
    return "a quoted string";
  case option_kind::integer:
    if (row.max == std::numeric_limits<int64_t>::max())
      return "a whole number >= " + std::to_string(row.min);
    return "a whole number from " + std::to_string(row.min) + " to "
           + std::to_string(row.max);
  case option_kind::boolean:
    return "true or false";
  case option_kind::duration:
    return "a duration such as 5s or 250ms";
  case option_kind::string_list:
    return "a list of quoted names, e.g. [\"hubs\"]";
  case option_kind::choice:
    return "one of " + join(row.choices, ", ");
  }
  return "?";
}

std::string duration_text(option_duration d) {
  using namespace std::chrono;
  const auto ns = d.count();
  if (ns % 1'000'000'000 == 0)
    return std::to_string(ns / 1'000'000'000) + "s";
  if (ns % 1'000'000 == 0)
    return std::to_string(ns / 1'000'000) + "ms";
  if (ns % 1'000 == 0)
    return std::to_string(ns / 1'000) + "us";
  return std::to_string(ns) + "ns";
}

std::string options_markdown(const std::vector<option_row>& rows,
                             const std::vector<service_row>& services) {
  std::ostringstream out;
  out << options_begin_mark << "\n\n";
  out << "| service | what it does |\n|---|---|\n";
  for (const auto& s : services)
    out << "| `" << s.name << "` | " << s.summary << " |\n";
  out << "\n| option | default | meaning |\n|---|---|---|\n";
  for (const auto& r : rows) {
    std::string help = r.help;
    if (r.kind == option_kind::choice)
      help += " (one of: " + join(r.choices, ", ") + ")";
    else if (r.kind == option_kind::integer
             && r.max != std::numeric_limits<int64_t>::max())
      help +=
        " (" + std::to_string(r.min) + " to " + std::to_string(r.max) + ")";
    else if (r.kind == option_kind::integer && r.min > 0)
      help += " (at least " + std::to_string(r.min) + ")";
    // A table cell holds no '|'.
    for (auto at = help.find('|'); at != std::string::npos;
         at = help.find('|', at + 2))
      help.replace(at, 1, "\\|");
    out << "| `darwin." << r.key << "` | `" << r.default_text << "` | " << help
        << " |\n";
  }
  out << "\n" << options_end_mark << "\n";
  return out.str();
}

std::string generated_part(const std::string& doc) {
  const auto from = doc.find(options_begin_mark);
  const auto to = doc.find(options_end_mark);
  if (from == std::string::npos || to == std::string::npos || to < from)
    return {};
  const auto end = doc.find('\n', to);
  return doc.substr(from,
                    (end == std::string::npos ? doc.size() : end + 1) - from);
}

} // namespace darwin
