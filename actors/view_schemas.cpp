/// @file
/// The live view's topics' schemas (actors/view.hpp, docs/view.md).

#include "actors/view.hpp"

namespace darwin::view_detail {

const std::map<std::string, std::string>& schemas() {
  // Enough of each schema for a client to know the fields; Foxglove knows
  // its own foxglove.* types by name.
  static const std::map<std::string, std::string> s = {
    {"foxglove.SceneUpdate",
     R"({"title":"foxglove.SceneUpdate","type":"object","properties":{"deletions":{"type":"array"},"entities":{"type":"array","items":{"type":"object","properties":{"id":{"type":"string"},"frame_id":{"type":"string"},"cubes":{"type":"array"},"spheres":{"type":"array"},"cylinders":{"type":"array"},"lines":{"type":"array"},"texts":{"type":"array"}}}}}})"},
    {"foxglove.FrameTransforms",
     R"({"title":"foxglove.FrameTransforms","type":"object","properties":{"transforms":{"type":"array","items":{"type":"object","properties":{"parent_frame_id":{"type":"string"},"child_frame_id":{"type":"string"},"translation":{"type":"object"},"rotation":{"type":"object"}}}}}})"},
    {"foxglove.Log",
     R"({"title":"foxglove.Log","type":"object","properties":{"timestamp":{"type":"object"},"level":{"type":"integer"},"message":{"type":"string"},"name":{"type":"string"},"file":{"type":"string"},"line":{"type":"integer"}}})"},
    {"darwin.Goal",
     R"({"title":"darwin.Goal","type":"object","properties":{"goal":{"type":"integer"},"text":{"type":"string"},"state":{"type":"string"},"prompt":{"type":"string"},"prompt_kind":{"type":"string"},"plan":{"type":"array","items":{"type":"string"}},"steps":{"type":"array","items":{"type":"object","properties":{"text":{"type":"string"},"state":{"type":"string"},"depth":{"type":"integer"}}}},"events":{"type":"array","items":{"type":"string"}},"replans":{"type":"integer"},"explorations":{"type":"integer"}}})"},
    {"darwin.Services",
     R"({"title":"darwin.Services","type":"object","properties":{"node":{"type":"string"},"services":{"type":"array","items":{"type":"object","properties":{"node":{"type":"string"},"name":{"type":"string"},"state":{"type":"string"},"restarts":{"type":"integer"},"last_failure":{"type":"string"}}}},"peers":{"type":"array","items":{"type":"object","properties":{"node":{"type":"string"},"address":{"type":"string"},"state":{"type":"string"},"services":{"type":"array","items":{"type":"string"}},"losses":{"type":"integer"},"reason":{"type":"string"}}}}}})"},
    {"darwin.Console",
     R"({"title":"darwin.Console","type":"object","properties":{"text":{"type":"string"}}})"},
    {"darwin.Memory",
     R"({"title":"darwin.Memory","type":"object","properties":{"episodes":{"type":"integer"},"detail":{"type":"object"}}})"},
    {"darwin.Trace",
     R"({"title":"darwin.Trace","type":"object","properties":{"t":{"type":"integer"},"node":{"type":"string"},"from":{"type":"string"},"to":{"type":"string"},"type":{"type":"string"},"kind":{"type":"string"},"id":{"type":"string"},"content":{"type":"string"}}})"},
    {"darwin.ConsoleLine",
     R"({"title":"darwin.ConsoleLine","type":"object","properties":{"line":{"type":"string"}},"required":["line"]})"},
    {"darwin.ConsoleReply",
     R"({"title":"darwin.ConsoleReply","type":"object","properties":{"ok":{"type":"boolean"},"text":{"type":"string"}}})"},
  };
  return s;
}

} // namespace darwin::view_detail
