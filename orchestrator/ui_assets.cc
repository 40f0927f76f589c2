#include "orchestrator/ui_assets.h"

#include <map>

#include "core/sha256.h"

namespace kickoff::orchestrator {
namespace {

std::string_view ContentTypeOf(std::string_view name) {
  static const std::map<std::string_view, std::string_view> kTypes = {
      {".html", "text/html; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".svg", "image/svg+xml"},
      {".png", "image/png"},
  };
  const size_t dot = name.rfind('.');
  auto it = dot == std::string_view::npos ? kTypes.end() : kTypes.find(name.substr(dot));
  return it == kTypes.end() ? "application/octet-stream" : it->second;
}

}  // namespace

const UiAsset* FindUiAsset(std::string_view name) {
  static const std::map<std::string_view, UiAsset, std::less<>> assets = [] {
    std::map<std::string_view, UiAsset, std::less<>> m;
    for (const UiFile& f : EmbeddedUiFiles()) {
      m[f.name] =
          UiAsset{f.body, ContentTypeOf(f.name), "\"" + Sha256Hex(f.body).substr(0, 16) + "\""};
    }
    return m;
  }();
  auto it = assets.find(name);
  return it == assets.end() ? nullptr : &it->second;
}

}  // namespace kickoff::orchestrator
