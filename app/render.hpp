#pragma once
// slosh render and slosh render-bench: their command-line options (README "Rendering").
#include <CLI/CLI.hpp>

#include <functional>

namespace slosh::app {

// Adds both subcommands to app; the returned function runs whichever was parsed and returns
// its exit status, or -1 when neither was.
std::function<int()> add_render_commands(CLI::App& app);

}  // namespace slosh::app
