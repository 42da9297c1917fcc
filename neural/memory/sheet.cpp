#include "neural/memory/sheet.hpp"

#include <algorithm>

namespace darwin::neural::memory {

namespace {

struct tag_set {
  row_kind kind;
  std::vector<int> tags; // columns 42-49
};

const std::vector<tag_set>& grammar() {
  static const std::vector<tag_set> g = {
    {row_kind::root_goal, {48, 49}},
    {row_kind::goal_object, {47, 49}},
    {row_kind::action, {43}},
    {row_kind::body_state, {46}},
    {row_kind::sub_goal, {48}},
    {row_kind::object_arg, {47}},
    {row_kind::reward, {44}},
    {row_kind::user_reward, {45}},
    {row_kind::sub_goal_state, {46, 48}},
    {row_kind::goal_sub_goal_state, {46, 48, 49}},
  };
  return g;
}

const std::vector<int>& tags_of(row_kind k) {
  for (auto& t : grammar())
    if (t.kind == k)
      return t.tags;
  throw sheet_error("unknown row kind");
}

bool single_column(row_kind k) {
  return k == row_kind::action || k == row_kind::sub_goal
         || k == row_kind::reward || k == row_kind::user_reward;
}

} // namespace

const char* to_string(row_kind k) {
  switch (k) {
  case row_kind::root_goal:
    return "root goal";
  case row_kind::goal_object:
    return "goal object";
  case row_kind::action:
    return "action";
  case row_kind::body_state:
    return "body state";
  case row_kind::sub_goal:
    return "sub-goal";
  case row_kind::object_arg:
    return "object";
  case row_kind::reward:
    return "reward";
  case row_kind::user_reward:
    return "user reward";
  case row_kind::sub_goal_state:
    return "sub-goal's body state";
  case row_kind::goal_sub_goal_state:
    return "sub-goal's body state (goal-tagged)";
  }
  return "?";
}

std::vector<int> encode(const std::vector<sheet_row>& episode) {
  if (episode.size() > static_cast<std::size_t>(rows))
    throw sheet_error("an episode holds at most 20 rows, not "
                      + std::to_string(episode.size()));
  std::vector<int> out;
  for (std::size_t r = 0; r < episode.size(); ++r) {
    const auto& row = episode[r];
    const int base = static_cast<int>(r) * cols;
    std::vector<int> colsv;
    if (row.kind == row_kind::root_goal) {
      if (row.payload.size() != 1 || row.payload[0] < 0
          || row.payload[0] >= actions)
        throw sheet_error("row " + std::to_string(r)
                          + ": a root goal is one action index 0-11");
      int a = row.payload[0];
      colsv = {a, a + actions, a + 2 * actions};
    } else {
      if (single_column(row.kind) && row.payload.size() != 1)
        throw sheet_error("row " + std::to_string(r) + ": a "
                          + to_string(row.kind) + " row has one column");
      colsv = row.payload;
    }
    for (int c : colsv)
      if (c < 0 || c >= payload_cols)
        throw sheet_error("row " + std::to_string(r) + ": column "
                          + std::to_string(c) + " is not a payload column");
    for (int t : tags_of(row.kind))
      colsv.push_back(t);
    std::sort(colsv.begin(), colsv.end());
    colsv.erase(std::unique(colsv.begin(), colsv.end()), colsv.end());
    for (int c : colsv)
      out.push_back(base + c);
  }
  return out;
}

std::vector<sheet_row> decode(const std::vector<int>& active) {
  std::vector<std::vector<int>> by_row(rows);
  for (int n : active) {
    if (n < 0 || n >= neurons)
      throw sheet_error("neuron " + std::to_string(n) + " is not on the sheet");
    by_row[static_cast<std::size_t>(n / cols)].push_back(n % cols);
  }
  std::vector<sheet_row> out;
  for (int r = 0; r < rows; ++r) {
    auto& c = by_row[static_cast<std::size_t>(r)];
    if (c.empty())
      continue;
    std::sort(c.begin(), c.end());
    std::vector<int> tags, payload;
    for (int x : c)
      (x >= payload_cols ? tags : payload).push_back(x);
    const tag_set* match = nullptr;
    for (auto& t : grammar())
      if (t.tags == tags)
        match = &t;
    if (match == nullptr)
      throw sheet_error("row " + std::to_string(r)
                        + " has tags that match no row kind");
    sheet_row row{match->kind, payload};
    if (row.kind == row_kind::root_goal && !payload.empty())
      row.payload = {payload.front() % actions};
    out.push_back(std::move(row));
  }
  return out;
}

std::vector<int> rows_tagged(const std::vector<int>& active,
                             std::initializer_list<int> tags, bool exact) {
  auto has = [&](int n) {
    return std::binary_search(active.begin(), active.end(), n);
  };
  std::vector<int> out;
  for (int r = 0; r < rows; ++r) {
    bool ok = true;
    for (int t : tags)
      ok = ok && has(r * cols + t);
    if (ok && exact)
      for (int t = payload_cols; t < cols; ++t)
        if (std::find(tags.begin(), tags.end(), t) == tags.end())
          ok = ok && !has(r * cols + t);
    if (ok)
      out.push_back(r);
  }
  return out;
}

std::vector<int> units_of_rows(const std::vector<int>& active,
                               std::initializer_list<int> tags, bool exact) {
  const auto rs = rows_tagged(active, tags, exact);
  std::vector<int> out;
  for (int n : active)
    if (std::binary_search(rs.begin(), rs.end(), n / cols))
      out.push_back(n);
  return out;
}

} // namespace darwin::neural::memory
