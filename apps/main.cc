// tenax: fault-tolerant autonomous visual exploration. Exit codes: 0 ok, 1 failure, 2 usage.

#include <cstdio>
#include <sstream>

#include <spdlog/spdlog.h>

#include "commands.h"

namespace tenax::app {

int Fail(const std::string& message) {
  std::fprintf(stderr, "tenax: %s\n", message.c_str());
  return 1;
}

Result<std::unique_ptr<FrameSource>> OpenDatasetArgs(const std::string& dataset, const std::string& camera) {
  std::optional<std::filesystem::path> file;
  if (!camera.empty()) file = camera;
  return OpenDataset(dataset, file);
}

std::optional<std::string> ReadConfigFile(const std::string& path, const std::function<void(YamlFields&)>& fill) {
  auto root = LoadYamlFile(path);
  if (!root) return root.error().message;
  YamlFields fields(*root, path);
  fill(fields);
  if (Status s = fields.Finish(); !s) return s.error().message;
  return std::nullopt;
}

std::optional<std::string> ParseGroundClasses(const std::string& text, std::vector<int>* classes) {
  classes->clear();
  std::stringstream s(text);
  std::string item;
  while (std::getline(s, item, ',')) {
    try {
      classes->push_back(std::stoi(item));
    } catch (const std::exception&) {
      return "--ground-classes: '" + item + "' is not a class number";
    }
  }
  return std::nullopt;
}

}  // namespace tenax::app

int main(int argc, char** argv) {
  CLI::App app{"tenax: fault-tolerant autonomous visual exploration with one monocular camera"};
  app.require_subcommand(1);
  std::string log_level = "warn";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")->capture_default_str();
  tenax::app::Action action;
  tenax::app::AddSimulateCommand(app, &action);
  tenax::app::AddWorldCommand(app, &action);
  tenax::app::AddDatasetCommand(app, &action);
  tenax::app::AddSegmentCommand(app, &action);
  tenax::app::AddDriveCommand(app, &action);
  tenax::app::AddSlamCommand(app, &action);
  tenax::app::AddVocabularyCommand(app, &action);
  tenax::app::AddRelocalizeCommand(app, &action);
  tenax::app::AddExploreCommand(app, &action);
  tenax::app::AddExperimentCommand(app, &action);
  tenax::app::AddMapCommand(app, &action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  spdlog::set_level(spdlog::level::from_str(log_level));
  if (!action) return 2;
  return action();
}
