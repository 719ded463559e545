#include "client/engine_flags.h"

#include <utility>

#include "core/base/byte_size.h"

namespace pcm::client {

CLI::Option* AddByteSizeOption(CLI::App& command, const std::string& name, uint64_t& bytes,
                               const std::string& description, const std::string& default_text,
                               std::function<Status(uint64_t)> check) {
  // CLI11 prefixes a refusal with the option's name: "--memory-limit: size '5X' has ...".
  auto parse = [](const std::string& text) { return ParseByteSize(text, "size"); };
  CLI::Option* option = command.add_option_function<std::string>(
      name, [&bytes, parse](const std::string& text) { bytes = *parse(text); }, description);
  option->type_name("SIZE")->default_str(default_text);
  option->check([parse, check = std::move(check)](const std::string& text) -> std::string {
    Result<uint64_t> parsed = parse(text);
    if (!parsed.ok()) return parsed.status().message();
    if (check) {
      if (const Status s = check(*parsed); !s.ok()) return s.message();
    }
    return "";
  });
  return option;
}

void AddEngineFlags(CLI::App& command, EngineFlags& flags) {
  flags.memory_limit_option = AddByteSizeOption(
      command, "--memory-limit", flags.memory_limit,
      "Resident memory the job may use: bytes, or with a K, M or G suffix (powers of 1024); a "
      "larger cloud goes through tiles on disk",
      "1G", [](uint64_t bytes) {
        EngineOptions engine;
        engine.memory_limit = bytes;
        return ValidateEngineOptions(engine);
      });
  flags.work_dir_option =
      command
          .add_option(
              "--work-dir", flags.work_dir,
              "Where the job's temporary files go (default: the system's temporary directory)")
          ->type_name("DIR");
}

EngineOptions PrepareLocalEngine(const EngineFlags& flags) {
  EngineOptions engine;
  engine.memory_limit = flags.memory_limit;
  engine.work_dir = flags.work_dir;
  SweepStaleJobDirectories(WorkDirParent(engine));
  return engine;
}

Status CheckNoEngineFlagsWithServer(const EngineFlags& flags) {
  for (const CLI::Option* option : {flags.memory_limit_option, flags.work_dir_option}) {
    if (option == nullptr || option->count() == 0) continue;
    return InvalidArgumentError(
        option->get_name() +
        " applies to a job run in process, not with --server: the server's jobs run within its "
        "own limits (pcm-net serve --memory-limit, --work-dir)");
  }
  return Status::Ok();
}

}  // namespace pcm::client
