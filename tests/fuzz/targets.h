// The fuzz targets' entry points (tests/fuzz/README.md): each feeds bytes to a reader or decoder
// the way the CLI or the server calls it, and returns the status it ended with. libFuzzer's
// targets (fuzz_target.cc) and the regression test (regression_test.cc) both call them, so an
// input that once crashed a target is replayed through the same code.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "core/base/status.h"
#include "core/pipeline/engine.h"

namespace pcm::fuzz {

// A directory for one process's input files and job directories: a job's own directory under
// $TMPDIR (else /tmp), removed with everything in it when it goes.
using ScratchDir = JobDirectory;
Result<ScratchDir> MakeScratchDir();

// Aborts, naming `promise`, when it does not hold: a promise of the product's that an input broke
// is a finding, as a crash is.
void Require(bool holds, const char* promise);
// `status`, once it is required that an error says what went wrong.
Status Checked(Status status);

using Bytes = std::span<const uint8_t>;
using EntryPoint = Status (*)(Bytes input, const ScratchDir& scratch);

// Each entry point returns the status the product ended with; callers pass it through Checked.
//
// The bytes as a file named "input<extension>" in `scratch`, read with OpenPointFile as the CLI
// opens its inputs (format by magic, else by the extension), every chunk to the end.
Status ReadPointFile(Bytes input, const ScratchDir& scratch, std::string_view extension);
Status ReadPlyPoints(Bytes input, const ScratchDir& scratch);
Status ReadXyzPoints(Bytes input, const ScratchDir& scratch);
Status ReadOffPoints(Bytes input, const ScratchDir& scratch);

// The bytes as "input.pcmz", read with OpenPcmzFile as `pcm decode` and `pcm info` read it: the
// header, then every block. Every whole frame's CRC is made right first, so that the fuzzer's
// mutations reach the decoders behind the checksum.
Status DecodePcmz(Bytes input, const ScratchDir& scratch);

// The bytes as "mesh.off", read with ReadMesh as `pcm sample` and `compare --mesh` read it (PLY by
// its magic).
Status ReadMeshFile(Bytes input, const ScratchDir& scratch);

// The bytes as a compact cloud "input.ply" (or .pcmz, by its magic) refined as `pcm refine`
// runs it in process: --rate 1 when the header records the original count, else --factor 2, one
// thread, at most kMaxRefineOutput points out, to a PLY in `scratch`.
inline constexpr uint64_t kMaxRefineOutput = 20000;
Status RefineCompactCloud(Bytes input, const ScratchDir& scratch);

// A named entry point: its name is the fuzz target's (fuzz_<name>) and its corpus directory's.
struct Target {
  std::string_view name;
  EntryPoint run;
};

// The targets above: ply, xyz, off, pcmz, mesh, refine.
std::span<const Target> FileTargets();

}  // namespace pcm::fuzz
