#include "tests/bench/pcm_cli.h"

#include <cmath>
#include <system_error>

namespace pcm::bench {

namespace {

// "`pcm ARGS...`", built by appending (GCC 12 warns wrongly on "literal" + a temporary string).
std::string Quoted(const std::vector<std::string>& args) {
  std::string line = "`pcm";
  for (const std::string& arg : args) {
    line += ' ';
    line += arg;
  }
  line += '`';
  return line;
}

// psnr.<metric>.psnr_db, which the report writes as null for +infinity.
Result<double> PsnrDb(const nlohmann::json& report, const char* metric,
                      const std::string& command) {
  const auto psnr = report.find("psnr");
  if (psnr != report.end() && psnr->contains(metric) && psnr->at(metric).contains("psnr_db")) {
    const nlohmann::json& value = psnr->at(metric).at("psnr_db");
    if (value.is_null()) return INFINITY;
    if (value.is_number()) return value.get<double>();
  }
  return InternalError(command + ": no number at psnr." + metric + ".psnr_db in its JSON report");
}

}  // namespace

Status CopyPcmInto(const std::filesystem::path& dir) {
  std::error_code error;
  std::filesystem::copy_file(PCM_BINARY, dir / "pcm",
                             std::filesystem::copy_options::overwrite_existing, error);
  if (error) {
    return NotFoundError(std::string("copying ") + PCM_BINARY + " to " + (dir / "pcm").string() +
                         ": " + error.message());
  }
  return Status::Ok();
}

Result<ChildRun> RunPcm(const std::vector<std::string>& args, const std::filesystem::path& dir) {
  std::vector<std::string> argv = {(dir / "pcm").string()};
  argv.insert(argv.end(), args.begin(), args.end());
  const std::string stdout_path = (dir / "stdout.txt").string();
  const ChildRun run = RunChild(argv, stdout_path);
  if (run.exit_code != 0) {
    std::string printed = ReadText(stdout_path);
    if (printed.size() > 2000) printed = printed.substr(0, 2000) + "...";
    std::string message = Quoted(args);
    message += " failed (exit " + std::to_string(run.exit_code) + ")";
    if (run.exit_code == 127) message += ": it could not be started";
    if (!printed.empty()) message += ", printing: " + printed;
    return InternalError(message);
  }
  return run;
}

Result<nlohmann::json> RunPcmJson(const std::vector<std::string>& args,
                                  const std::filesystem::path& dir) {
  PCM_RETURN_IF_ERROR(RunPcm(args, dir).status());
  const std::string text = ReadText((dir / "stdout.txt").string());
  auto summary = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (summary.is_discarded() || !summary.is_object()) {
    return InternalError(Quoted(args) + " printed no JSON object: " + text.substr(0, 500));
  }
  return summary;
}

Result<double> JsonNumber(const nlohmann::json& summary, const std::vector<std::string>& path,
                          const std::string& command) {
  const nlohmann::json* node = &summary;
  std::string where;
  for (const std::string& key : path) {
    where += (where.empty() ? "" : ".") + key;
    if (!node->is_object() || !node->contains(key)) {
      return InternalError(command + ": its JSON summary has no '" + where + "'");
    }
    node = &(*node)[key];
  }
  if (!node->is_number()) {
    return InternalError(command + ": '" + where + "' in its JSON summary is not a number but " +
                         node->dump());
  }
  return node->get<double>();
}

Result<Quality> ComparePsnr(const std::string& original, const std::string& test,
                            const std::filesystem::path& dir) {
  const std::vector<std::string> args = {"compare", original, test, "--json"};
  PCM_ASSIGN_OR_RETURN(const nlohmann::json report, RunPcmJson(args, dir));
  const std::string command = Quoted(args);
  PCM_ASSIGN_OR_RETURN(const double d1, PsnrDb(report, "d1", command));
  PCM_ASSIGN_OR_RETURN(const double d2, PsnrDb(report, "d2", command));
  PCM_ASSIGN_OR_RETURN(const double test_points, JsonNumber(report, {"test_points"}, command));
  return Quality{.d1_db = d1, .d2_db = d2, .test_points = static_cast<uint64_t>(test_points)};
}

Status CheckPcmHasCodec(const std::filesystem::path& dir) {
  for (const char* command : {"encode", "decode"}) {
    const auto run = RunPcm({command, "--help"}, dir);
    if (!run.ok()) {
      return FailedPreconditionError(std::string(PCM_BINARY) + " has no `" + command +
                                     "` command yet (`pcm " + command +
                                     " --help` failed): the pcm codec rows cannot run");
    }
  }
  return Status::Ok();
}

Result<uint64_t> FileBytes(const std::string& path) {
  std::error_code error;
  const uintmax_t bytes = std::filesystem::file_size(path, error);
  if (error) return NotFoundError(path + ": cannot read its size: " + error.message());
  return bytes;
}

}  // namespace pcm::bench
