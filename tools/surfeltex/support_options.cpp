// The option set of the pipeline subcommands (see support_options.h).
#include "support_options.h"

namespace surfeltex::cli {

void PipelineCli::add_to(CLI::App& app, const std::string& output_help, bool mapping) {
  with_map = mapping;
  batch.add_to(app, output_help);
  if (mapping) map.add_to(app);
  param.add_to(app);
}

void PipelineCli::require_textures(const std::string& command) const {
  if (with_map && map.textures.empty()) throw UsageError(command + ": give at least one --texture ID=IMAGE");
}

} // namespace surfeltex::cli
