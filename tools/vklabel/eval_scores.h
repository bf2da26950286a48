#pragma once
// `vklabel eval poses` and `vklabel eval labels` (tools/vklabel/cmd_eval_scores.cpp), registered
// under the `eval` command that cmd_eval.cpp makes.
#include <CLI/CLI.hpp>

#include "tools/vklabel/commands.h"

namespace vklabel::cli {

void registerEvalScores(CLI::App& eval, const GlobalOptions& global);

}  // namespace vklabel::cli
