#include "client/output_flags.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "core/io/point_file.h"

namespace pcm::client {

namespace {

bool HasPcmzExtension(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return extension == ".pcmz";
}

}  // namespace

void AddOutputFlags(CLI::App& command, OutputFlags& flags) {
  command
      .add_option("--format", flags.format,
                  "Output format: auto (by extension: .pcmz is pcm's bitstream, else PLY), ply "
                  "or pcmz")
      ->capture_default_str();
  command.add_option("--precision", flags.precision,
                     ".pcmz: the grid step positions are kept on, in the cloud's units (default: "
                     "1/10 of the median point spacing)");
  command
      .add_option("--normal-tolerance", flags.normal_tolerance,
                  ".pcmz: the largest angle, in degrees, between a stored normal and the true one")
      ->capture_default_str();
}

Result<bool> WritesPcmz(const std::string& output, const OutputFlags& flags) {
  bool pcmz = false;
  if (flags.format == "pcmz") {
    pcmz = true;
  } else if (flags.format == "auto") {
    pcmz = HasPcmzExtension(output);
  } else if (flags.format != "ply") {
    return InvalidArgumentError("--format '" + flags.format + "': expected auto, ply or pcmz");
  }
  if (!pcmz && flags.precision.has_value()) {
    return InvalidArgumentError("--precision applies to .pcmz output only (" + output +
                                " is written as PLY)");
  }
  return pcmz;
}

PcmzCoding PcmzCodingOf(const OutputFlags& flags) {
  return {flags.precision, flags.normal_tolerance};
}

PcmzWriteOptions PcmzOptionsFor(const OutputFlags& flags, Attributes attributes,
                                const OutputHeader& header) {
  return PcmzWriteOptionsFor(PcmzCodingOf(flags), attributes, header.comments, header.origin);
}

SinkFactory SinkTo(const std::string& output, const OutputFlags& flags) {
  const Result<bool> writes_pcmz = WritesPcmz(output, flags);
  const bool pcmz = writes_pcmz.ok() && *writes_pcmz;
  return [output, flags, pcmz](const OutputHeader& header) -> Result<std::unique_ptr<PointSink>> {
    const Attributes attributes{.normals = true, .features = true};
    if (pcmz) {
      PCM_ASSIGN_OR_RETURN(std::unique_ptr<PcmzFileWriter> writer,
                           OpenPcmzWriter(output, PcmzOptionsFor(flags, attributes, header)));
      return std::unique_ptr<PointSink>(std::move(writer));
    }
    return OpenPlyWriter(output, PlyWriteOptions{attributes, header.comments, header.origin});
  };
}

}  // namespace pcm::client
