// The web view's page (gateway/view/web/: plain HTML, JavaScript and CSS, no build step, nothing
// fetched from elsewhere), built into the binary by CMake (gateway/CMakeLists.txt) so the gateway
// serves it from wherever it runs.
#pragma once

#include <string>
#include <string_view>

namespace flotilla::gateway {

struct ViewAsset {
  const char* content_type;
  std::string_view body;
};

// "/index.html", "/view.js", "/view.css"; nullptr for any other path.
const ViewAsset* view_asset(const std::string& path);

}  // namespace flotilla::gateway
