#include "keys_command.h"

#include <algorithm>
#include <iostream>

#include <CLI/CLI.hpp>

#include "hytrack/scenario/scenario_document.h"
#include "hytrack/scenario/yaml_reader.h"
#include "scenario_input.h"

namespace hytrack::app {

CLI::App* AddKeysCommand(CLI::App& app, KeysOptions* options) {
  CLI::App* cmd = app.add_subcommand(
      "keys",
      "List every key a scenario file of this form accepts (the form's model type and laws), with the value used\n"
      "when the key is absent.");
  cmd->add_option("scenario", options->scenario, "YAML scenario file (default: the paper's example)")->check(CLI::ExistingFile);
  cmd->add_option("--set", options->sets, "KEY=VALUE: override a scenario key before reading it; repeatable");
  return cmd;
}

int RunKeys(const KeysOptions& options) {
  KeyRecord record;
  try {
    const ScenarioDocument doc = LoadScenarioDocument(options.scenario);
    const std::vector<ScenarioOverride> overrides = ParseSetArguments(options.sets);
    const ScopedKeyRecord scope(&record);
    doc.Build(overrides);
  } catch (const std::exception& e) {
    std::cerr << "hytrack keys: " << e.what() << "\n";
    return 2;
  }
  // A section (a key with keys under it and no value of its own) is listed by its keys.
  std::vector<KeyRecord::Entry> keys;
  for (const KeyRecord::Entry& e : record.entries) {
    const bool section = std::any_of(record.entries.begin(), record.entries.end(),
                                     [&](const KeyRecord::Entry& o) { return o.key.rfind(e.key + ".", 0) == 0 || o.key.rfind(e.key + "[", 0) == 0; });
    if (!section || !e.fallback.empty()) keys.push_back(e);
  }
  std::size_t width = 0;
  for (const KeyRecord::Entry& e : keys) width = std::max(width, e.key.size());
  for (const KeyRecord::Entry& e : keys) {
    std::cout << e.key << std::string(width + 2 - e.key.size(), ' ') << (e.fallback.empty() ? "-" : e.fallback) << "\n";
  }
  return 0;
}

}  // namespace hytrack::app
