/// @file
/// The services of messages/services.hpp's one list, and what is made
/// from it: the node's service table and every option block of a node.

#include "actors/services.hpp"

#include "actors/cli/console_options.hpp"
#include "actors/option_table.hpp"

namespace darwin {

const std::vector<service_descriptor>& service_descriptors() {
  static const std::vector<service_descriptor> all = {
#define DARWIN_CALL_DESCRIPTOR(tag, handle_type) tag##_descriptor(),
    DARWIN_SERVICES(DARWIN_CALL_DESCRIPTOR)
#undef DARWIN_CALL_DESCRIPTOR
  };
  return all;
}

const service_descriptor* find_service(const std::string& name) {
  for (const auto& d : service_descriptors())
    if (d.name == name)
      return &d;
  return nullptr;
}

const service_table& builtin_services() {
  static const service_table table = [] {
    service_table t;
    for (const auto& d : service_descriptors())
      t.emplace(d.name, d.factory);
    return t;
  }();
  return table;
}

const std::vector<option_block>& node_option_blocks() {
  static const std::vector<option_block> blocks = [] {
    std::vector<option_block> b = {option_block::of<node_options>(),
                                   option_block::of<console_options>()};
    for (const auto& d : service_descriptors())
      for (const auto& o : d.options)
        b.push_back(o);
    return b;
  }();
  return blocks;
}

std::string node_options_markdown() {
  std::vector<service_row> services;
  for (const auto& d : service_descriptors())
    services.push_back({d.name, d.summary});
  return options_markdown(option_rows(node_option_blocks()), services);
}

} // namespace darwin
