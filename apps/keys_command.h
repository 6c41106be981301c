#pragma once

#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace hytrack::app {

struct KeysOptions {
  std::string scenario;           ///< YAML scenario file; empty = the embedded default
  std::vector<std::string> sets;  ///< KEY=VALUE overrides
};

CLI::App* AddKeysCommand(CLI::App& app, KeysOptions* options);

/// Prints every key a scenario of this file's form accepts (its model type, its laws), in the
/// order the reader asks for them, each with the value used when it is absent ("-" when there
/// is none or it is derived from other keys). Exit 0, or 2 when the file is rejected.
int RunKeys(const KeysOptions& options);

}  // namespace hytrack::app
