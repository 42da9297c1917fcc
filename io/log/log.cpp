#include "io/log/log.hpp"

#include <filesystem>
#include <stdexcept>
#include <streambuf>

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

namespace darwin::log {

namespace {

constexpr const char* names[] = {"trace", "debug", "info",
                                 "warn",  "error", "off"};

spdlog::level::level_enum to_spdlog(level l) {
  switch (l) {
  case level::trace:
    return spdlog::level::trace;
  case level::debug:
    return spdlog::level::debug;
  case level::info:
    return spdlog::level::info;
  case level::warn:
    return spdlog::level::warn;
  case level::error:
    return spdlog::level::err;
  case level::off:
    break;
  }
  return spdlog::level::off;
}

std::shared_ptr<spdlog::logger> make_logger(std::vector<spdlog::sink_ptr> sinks,
                                            level threshold) {
  auto l =
    std::make_shared<spdlog::logger>("darwin", sinks.begin(), sinks.end());
  l->set_pattern("%Y-%m-%d %H:%M:%S.%e %^%-7l%$ %v");
  l->set_level(to_spdlog(threshold));
  l->flush_on(spdlog::level::warn);
  return l;
}

/// The one logger; created on first use with the defaults, so that a
/// record written before setup() (or in a test) still reaches stderr.
std::shared_ptr<spdlog::logger>& logger() {
  static std::shared_ptr<spdlog::logger> l = make_logger(
    {std::make_shared<spdlog::sinks::stderr_color_sink_mt>()}, level::info);
  return l;
}

class line_buf : public std::streambuf {
public:
  explicit line_buf(level l)
    : level_(l) {}
  ~line_buf() override { emit(); }

protected:
  int_type overflow(int_type c) override {
    if (c == traits_type::eof())
      return traits_type::not_eof(c);
    if (c == '\n')
      emit();
    else
      line_.push_back(static_cast<char>(c));
    return c;
  }

private:
  void emit() {
    if (!line_.empty())
      write(level_, line_);
    line_.clear();
  }
  level level_;
  std::string line_;
};

} // namespace

level parse_level(const std::string& name) {
  for (int i = 0; i < 6; ++i)
    if (name == names[i])
      return static_cast<level>(i);
  throw std::invalid_argument("log level '" + name
                              + "' is not one of trace, debug, info, warn, "
                                "error, off");
}

const char* to_string(level l) {
  return names[static_cast<int>(l)];
}

void setup(const options& o) {
  std::vector<spdlog::sink_ptr> sinks{
    std::make_shared<spdlog::sinks::stderr_color_sink_mt>()};
  if (!o.file.empty()) {
    // spdlog would create missing folders: a typo must not make a tree.
    auto dir = std::filesystem::path(o.file).parent_path();
    std::error_code ec;
    if (!dir.empty() && !std::filesystem::is_directory(dir, ec))
      throw std::runtime_error("cannot open the log file '" + o.file
                               + "': there is no folder '" + dir.string()
                               + "'");
    try {
      sinks.push_back(
        std::make_shared<spdlog::sinks::basic_file_sink_mt>(o.file, false));
    } catch (const spdlog::spdlog_ex& e) {
      throw std::runtime_error("cannot open the log file '" + o.file
                               + "': " + e.what());
    }
  }
  std::atomic_store(&logger(), make_logger(std::move(sinks), o.threshold));
}

bool enabled(level l) {
  return std::atomic_load(&logger())->should_log(to_spdlog(l));
}

void write(level l, std::string_view message) {
  if (l == level::off)
    return;
  auto lg = std::atomic_load(&logger());
  lg->log(to_spdlog(l), "{}", message);
}

void flush() {
  std::atomic_load(&logger())->flush();
}

line_stream::line_stream(level l)
  : std::ostream(nullptr)
  , buf_(std::make_unique<line_buf>(l)) {
  rdbuf(buf_.get());
}

line_stream::~line_stream() {
  rdbuf(nullptr);
}

} // namespace darwin::log
