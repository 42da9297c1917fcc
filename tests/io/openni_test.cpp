#include <string>

#include <catch2/catch.hpp>

#include "io/vision/openni.hpp"

using darwin::io::openni_grabber;

namespace {

std::string error_of(const std::string& uri) {
  try {
    openni_grabber g(uri);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

} // namespace

TEST_CASE("a sensor or recording that is not there is a clear error",
          "[io][vision]") {
  const std::string missing = "/nonexistent/darwin-test-recording.oni";
  const auto e = error_of(missing);
  INFO(e);
  CHECK_THAT(e, Catch::Contains(missing));
  if (darwin::io::openni_built()) {
    // OpenNI2 itself says why.
    CHECK_THAT(e, Catch::Contains("cannot open"));
  } else {
    CHECK_THAT(e, Catch::Contains("-DDARWIN_WITH_OPENNI2=ON"));
    CHECK_THAT(error_of(""), Catch::Contains("'any'"));
  }
}
