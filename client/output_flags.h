// How a job's output is written: binary PLY, or .pcmz (pcm's bitstream) when the output ends in
// .pcmz or --format pcmz says so, with the codec's --precision and --normal-tolerance.
#pragma once

#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "core/base/status.h"
#include "core/io/pcmz_file.h"
#include "core/pipeline/job.h"

namespace pcm::client {

struct OutputFlags {
  std::string format = "auto";      // --format auto|ply|pcmz; auto: by the output's extension
  std::optional<double> precision;  // --precision: the .pcmz grid step, in the cloud's units
  double normal_tolerance = 10;     // --normal-tolerance: degrees a .pcmz normal may be off
};

// Adds --format, --precision and --normal-tolerance.
void AddOutputFlags(CLI::App& command, OutputFlags& flags);

// Whether `output` is to be written as .pcmz; INVALID_ARGUMENT for an unknown --format, or for
// --precision or --normal-tolerance given for a PLY output.
Result<bool> WritesPcmz(const std::string& output, const OutputFlags& flags);

// The coding --precision and --normal-tolerance ask for.
PcmzCoding PcmzCodingOf(const OutputFlags& flags);

// The .pcmz writer's options for a cloud with `attributes` and the job's `header`
// (PcmzWriteOptionsFor, as a server codes a job's output).
PcmzWriteOptions PcmzOptionsFor(const OutputFlags& flags, Attributes attributes,
                                const OutputHeader& header);

// The output every job command writes, with normals and feature tags: binary PLY, or .pcmz.
// REQUIRES: WritesPcmz(output, flags) is OK.
SinkFactory SinkTo(const std::string& output, const OutputFlags& flags);

}  // namespace pcm::client
