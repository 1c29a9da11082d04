#pragma once
// The build's version: the project version and the git commit it was built from (app/version.cmake
// writes it at every build), for `slosh --version` and summary.json.

namespace slosh::app {
const char* version();  // e.g. "0.1.0 (commit 373c8d5a1b2c)"
}  // namespace slosh::app
