// The dashboard's files, compiled into kickoffd (cmake/Embed.cmake): the
// pages, scripts and styles of ui/ and Chart.js from Debian's libjs-chart.js,
// each under its base name. Read-only after the first call; thread-safe.
#ifndef KICKOFF_ORCHESTRATOR_UI_ASSETS_H_
#define KICKOFF_ORCHESTRATOR_UI_ASSETS_H_

#include <string>
#include <string_view>
#include <vector>

namespace kickoff::orchestrator {

struct UiFile {
  std::string_view name;
  std::string_view body;
};
// Defined by the generated embedded_ui.cc.
const std::vector<UiFile>& EmbeddedUiFiles();

struct UiAsset {
  std::string_view body;
  std::string_view content_type;  // from the name's extension
  std::string etag;               // "\"" + 16 hex digits of its sha256 + "\""
};
// The file of that name; nullptr when there is none.
const UiAsset* FindUiAsset(std::string_view name);

}  // namespace kickoff::orchestrator

#endif  // KICKOFF_ORCHESTRATOR_UI_ASSETS_H_
