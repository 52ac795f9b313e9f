#pragma once
// The page template and the bundled script (three.js included), generated at build time by
// plugin/view/web/embed.mjs as pieces of at most 4000 characters.

namespace bigrasp::plugin::internal {

extern const char* const kThreeVersion;
extern const char* const kViewPage[];
extern const int kViewPageCount;
extern const char* const kViewScript[];
extern const int kViewScriptCount;

}  // namespace bigrasp::plugin::internal
