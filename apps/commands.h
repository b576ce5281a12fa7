#pragma once
// Subcommand registration for the tenax CLI. Each Add*Command adds its subcommand to `app` and
// stores the action to run when that subcommand was chosen; the action returns the exit code
// (0 ok, 1 failure).

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "tenax/common/yaml_fields.h"
#include "tenax/io/frame_source.h"

namespace tenax::app {

using Action = std::function<int()>;

void AddSimulateCommand(CLI::App& app, Action* action);
void AddWorldCommand(CLI::App& app, Action* action);
void AddDatasetCommand(CLI::App& app, Action* action);
void AddSegmentCommand(CLI::App& app, Action* action);
void AddDriveCommand(CLI::App& app, Action* action);
void AddSlamCommand(CLI::App& app, Action* action);
void AddVocabularyCommand(CLI::App& app, Action* action);
void AddRelocalizeCommand(CLI::App& app, Action* action);
void AddExploreCommand(CLI::App& app, Action* action);
void AddExperimentCommand(CLI::App& app, Action* action);
void AddMapCommand(CLI::App& app, Action* action);
// `tenax segment render` (training data), added by AddSegmentCommand.
void AddSegmentRenderCommand(CLI::App& segment, Action* action);

// Reads the YAML options file `path` through `fill`, then refuses unknown keys. Returns the
// error message (file, line, key) or nothing when the file was good.
std::optional<std::string> ReadConfigFile(const std::string& path, const std::function<void(YamlFields&)>& fill);

// Parses "--ground-classes 3,4" into class numbers; the error names the bad item.
std::optional<std::string> ParseGroundClasses(const std::string& text, std::vector<int>* classes);

// Opens a --dataset SPEC with an optional --camera FILE (empty: the calibration found in the
// dataset folder).
Result<std::unique_ptr<FrameSource>> OpenDatasetArgs(const std::string& dataset, const std::string& camera);

// Prints an error for the user (stderr, "tenax: " prefix) and returns 1.
int Fail(const std::string& message);

}  // namespace tenax::app
