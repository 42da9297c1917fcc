#pragma once
/// @file
/// A darwin option, declared once: its key, default, help and range (or
/// its choices), next to the service that reads it. A duration carries its
/// unit in its value (5s, 250ms); lengths and angles are SI in files.
///
/// A service's options are a plain struct with default initialisers and a
/// member `each(f)` that calls `f(field, option_meta{...})` once per field.
/// From that one list the node registers the CAF option groups
/// (actors/node_config.cpp), checks deployment files, ranges and choices,
/// and `darwin options` writes the table of docs/running.md. A new option
/// is a field and one `f(...)` line in its service's header.
///
/// An enum field is an option with named choices: it needs a free function
/// `choices(E)` (found by ADL) returning every value with its name.
///
/// No CAF here: a service's options header costs nothing to include, and
/// a change to one recompiles the files of that service only.

#include <chrono>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <type_traits>
#include <typeindex>
#include <utility>
#include <vector>

namespace darwin {

/// A duration option (the same type as caf::timespan).
using option_duration = std::chrono::duration<int64_t, std::nano>;

/// What one option is beside its value.
struct option_meta {
  std::string key;  ///< after "darwin.": "pmp.rpc-port", "node"
  std::string help; ///< one sentence or a few, for --long-help and the docs
  int64_t min = 0;  ///< an integer's range (every count, port, seed >= 0)
  int64_t max = std::numeric_limits<int64_t>::max();

  option_meta(std::string k, std::string h)
    : key(std::move(k))
    , help(std::move(h)) {}
  /// An integer option within [lo, hi].
  option_meta in(int64_t lo, int64_t hi) const {
    auto m = *this;
    m.min = lo;
    m.max = hi;
    return m;
  }
  /// An integer option of at least lo.
  option_meta at_least(int64_t lo) const { return in(lo, max); }
};

/// An enum option as the generic code sees it: its choices' names, the
/// one it holds, and how to set another.
struct option_choice {
  std::vector<std::string> names;
  std::size_t current = 0;
  std::function<void(std::size_t)> set;
};

/// Visits options by type (registration, checks, documentation).
class option_visitor {
public:
  virtual ~option_visitor() = default;
  virtual void visit(std::string& x, const option_meta& m) = 0;
  virtual void visit(bool& x, const option_meta& m) = 0;
  virtual void visit(uint16_t& x, const option_meta& m) = 0;
  virtual void visit(uint32_t& x, const option_meta& m) = 0;
  virtual void visit(option_duration& x, const option_meta& m) = 0;
  virtual void visit(std::vector<std::string>& x, const option_meta& m) = 0;
  virtual void visit(option_choice& x, const option_meta& m) = 0;
};

/// The name of enum value `x` among `choices(x)`.
template <class E>
std::string name_of_choice(E x) {
  for (const auto& [v, name] : choices(x))
    if (v == x)
      return name;
  return "?";
}

/// The value named `name` among E's choices; false when none is.
template <class E>
bool choice_named(const std::string& name, E& out) {
  for (const auto& [v, n] : choices(E{}))
    if (n == name) {
      out = v;
      return true;
    }
  return false;
}

/// Calls v on every option of `opts` (an options struct with each()).
template <class T>
void visit_options(T& opts, option_visitor& v) {
  opts.each([&v](auto& field, const option_meta& m) {
    using F = std::decay_t<decltype(field)>;
    if constexpr (std::is_enum_v<F>) {
      option_choice c;
      for (const auto& [value, name] : choices(field)) {
        if (value == field)
          c.current = c.names.size();
        c.names.emplace_back(name);
      }
      c.set = [&field](std::size_t k) { field = choices(field).at(k).first; };
      v.visit(c, m);
    } else {
      v.visit(field, m);
    }
  });
}

template <class T, class = void>
struct has_check : std::false_type {};
template <class T>
struct has_check<T, std::void_t<decltype(std::declval<const T&>().check())>>
  : std::true_type {};

/// One options struct behind a type-erased handle: what the generic code
/// needs to make, copy, visit and check it.
struct option_block {
  std::type_index type = typeid(void);
  std::function<std::shared_ptr<void>(const void*)> copy; ///< null: default
  std::function<void(void*, option_visitor&)> visit;
  /// What the struct's `check()` says of its values ("": fine), for the
  /// rules that ranges and choices cannot say.
  std::function<std::string(const void*)> check;

  template <class T>
  static option_block of() {
    option_block b;
    b.type = typeid(T);
    b.copy = [](const void* from) -> std::shared_ptr<void> {
      if (from == nullptr)
        return std::make_shared<T>();
      return std::make_shared<T>(*static_cast<const T*>(from));
    };
    b.visit = [](void* x, option_visitor& v) {
      visit_options(*static_cast<T*>(x), v);
    };
    b.check = [](const void* x) -> std::string {
      if constexpr (has_check<T>::value)
        return static_cast<const T*>(x)->check();
      else
        return {};
    };
    return b;
  }
};

/// The options of a node's services, one struct of each type. A copy is
/// deep: a test that edits its copy changes nobody else's.
class option_set {
public:
  option_set() = default;
  option_set(const option_set& other) { *this = other; }
  option_set& operator=(const option_set& other) {
    if (this == &other)
      return *this;
    values_.clear();
    for (const auto& [type, e] : other.values_)
      values_.emplace(type, entry{e.block, e.block.copy(e.value.get())});
    return *this;
  }
  option_set(option_set&&) = default;
  option_set& operator=(option_set&&) = default;

  /// T's options (its defaults when nobody set any).
  template <class T>
  const T& get() const {
    if (auto i = values_.find(typeid(T)); i != values_.end())
      return *static_cast<const T*>(i->second.value.get());
    static const T defaults{};
    return defaults;
  }

  /// T's options, to change (made from the defaults on first use).
  template <class T>
  T& edit() {
    return *static_cast<T*>(ensure(option_block::of<T>()));
  }

  /// The struct of `b`'s type, made from its defaults on first use.
  void* ensure(const option_block& b) {
    auto i = values_.find(b.type);
    if (i == values_.end())
      i = values_.emplace(b.type, entry{b, b.copy(nullptr)}).first;
    return i->second.value.get();
  }

private:
  struct entry {
    option_block block;
    std::shared_ptr<void> value;
  };
  std::map<std::type_index, entry> values_;
};

} // namespace darwin
