#include "tests/bench/codec_speed.h"

#include <cstdio>
#include <string>
#include <vector>

#include "core/io/point_file.h"
#include "core/text/grouped.h"
#include "tests/bench/bench_support.h"
#include "tests/bench/draco_codec.h"
#include "tests/bench/pcm_cli.h"

namespace pcm::bench {

namespace {

constexpr int kRuns = 3;
constexpr double kMinEncodePointsPerSecond = 5e6;
constexpr double kMinDecodePointsPerSecond = 10e6;

// One `pcm encode` or `pcm decode --json`.
struct PcmCodecRun {
  double points = 0;
  double bytes = 0;
  // seconds.encode or seconds.decode, plus seconds.order when the summary has it (encode's
  // Morton sort of the points is codec work too): without parsing and writing files.
  double codec_seconds = 0;
  double total_seconds = 0;  // seconds.total
};

Result<PcmCodecRun> RunPcmCodec(const std::string& command, const std::string& input,
                                const std::string& output, const std::filesystem::path& dir) {
  PCM_ASSIGN_OR_RETURN(const nlohmann::json summary,
                       RunPcmJson({command, input, output, "--json"}, dir));
  const std::string what = "pcm " + command + " " + input;
  PcmCodecRun run;
  PCM_ASSIGN_OR_RETURN(run.points, JsonNumber(summary, {"points"}, what));
  PCM_ASSIGN_OR_RETURN(run.bytes, JsonNumber(summary, {"bytes"}, what));
  PCM_ASSIGN_OR_RETURN(run.codec_seconds, JsonNumber(summary, {"seconds", command}, what));
  PCM_ASSIGN_OR_RETURN(run.total_seconds, JsonNumber(summary, {"seconds", "total"}, what));
  if (summary["seconds"].contains("order")) {
    PCM_ASSIGN_OR_RETURN(const double order, JsonNumber(summary, {"seconds", "order"}, what));
    run.codec_seconds += order;
  }
  return run;
}

// Medians over the interleaved runs on one cloud.
struct CloudSpeeds {
  double points = 0;
  double pcm_bytes = 0;
  double pcm_encode = 0, pcm_encode_total = 0;
  double pcm_decode = 0, pcm_decode_total = 0;
  double draco_points = 0;
  double draco_bytes = 0;
  double draco_encode = 0, draco_decode = 0;
};

Result<CloudSpeeds> MeasureCloud(const std::string& path, const std::filesystem::path& dir) {
  PCM_ASSIGN_OR_RETURN(const PointBatch cloud, ReadPointFile(path, {.read_normals = false}));
  const std::string pcmz = (dir / "speed.pcmz").string();
  const std::string decoded = (dir / "speed.ply").string();
  std::vector<double> encode, encode_total, decode, decode_total, draco_encode, draco_decode;
  CloudSpeeds speeds{.draco_points = static_cast<double>(cloud.size())};
  for (int i = 0; i < kRuns; ++i) {
    PCM_ASSIGN_OR_RETURN(const PcmCodecRun encoded, RunPcmCodec("encode", path, pcmz, dir));
    PCM_ASSIGN_OR_RETURN(const DracoRoundTrip trip,
                         RoundTripThroughDraco(cloud.positions(), kSpeedDracoBits));
    PCM_ASSIGN_OR_RETURN(const PcmCodecRun run, RunPcmCodec("decode", pcmz, decoded, dir));
    encode.push_back(encoded.codec_seconds);
    encode_total.push_back(encoded.total_seconds);
    decode.push_back(run.codec_seconds);
    decode_total.push_back(run.total_seconds);
    draco_encode.push_back(trip.encode_seconds);
    draco_decode.push_back(trip.decode_seconds);
    speeds.points = encoded.points;
    speeds.pcm_bytes = encoded.bytes;
    speeds.draco_bytes = trip.encoded_bytes;
  }
  std::filesystem::remove(pcmz);
  std::filesystem::remove(decoded);
  speeds.pcm_encode = Median(encode);
  speeds.pcm_encode_total = Median(encode_total);
  speeds.pcm_decode = Median(decode);
  speeds.pcm_decode_total = Median(decode_total);
  speeds.draco_encode = Median(draco_encode);
  speeds.draco_decode = Median(draco_decode);
  return speeds;
}

void PrintSpeedRow(const char* name, const CloudSpeeds& s, Tally& tally) {
  const double encode = s.points / s.pcm_encode, decode = s.points / s.pcm_decode;
  const double draco_encode = s.draco_points / s.draco_encode;
  const double draco_decode = s.draco_points / s.draco_decode;
  std::printf(
      "| %s | %s | %.2f M/s (%.3f s; command %.3f s) | %.2f M/s | %.2f | %s | %.2f M/s (%.3f s; "
      "command %.3f s) | %.2f M/s | %.2f | %s | %.3f / %.3f |\n",
      name, Grouped(static_cast<uint64_t>(s.points)).c_str(), encode / 1e6, s.pcm_encode,
      s.pcm_encode_total, draco_encode / 1e6, encode / draco_encode,
      tally.Target(encode >= kMinEncodePointsPerSecond), decode / 1e6, s.pcm_decode,
      s.pcm_decode_total, draco_decode / 1e6, decode / draco_decode,
      tally.Target(decode >= kMinDecodePointsPerSecond), 8 * s.pcm_bytes / s.points,
      8 * s.draco_bytes / s.draco_points);
}

// Wall seconds of `pcm refine C.pcmz` and of `pcm refine C.ply` (--rate 1), alternating.
Result<std::pair<double, double>> MeasureRefine(const std::string& pcmz, const std::string& ply,
                                                const std::filesystem::path& dir) {
  const std::string output = (dir / "refined.ply").string();
  std::vector<double> from_pcmz, from_ply;
  for (int i = 0; i < kRuns; ++i) {
    PCM_ASSIGN_OR_RETURN(const ChildRun a, RunPcm({"refine", pcmz, output, "--rate", "1"}, dir));
    PCM_ASSIGN_OR_RETURN(const ChildRun b, RunPcm({"refine", ply, output, "--rate", "1"}, dir));
    from_pcmz.push_back(a.seconds);
    from_ply.push_back(b.seconds);
  }
  std::filesystem::remove(output);
  return std::make_pair(Median(from_pcmz), Median(from_ply));
}

void PrintSpeedTable(const std::string& model, const CloudSpeeds& dense, const CloudSpeeds& compact,
                     Tally& tally) {
  std::printf(
      "\nCodec speeds on the %s: `pcm encode IN.ply OUT.pcmz` (its defaults: it keeps the normals "
      "and tags the file has) and `pcm decode` (points/s of the points in the file, over the "
      "codec's own seconds from --json, encode's Morton sort included; command = its "
      "seconds.total) against Draco %d-bit positions only, in process; interleaved, median of "
      "%d\n\n",
      model.c_str(), kSpeedDracoBits, kRuns);
  std::printf(
      "| cloud | points | pcm encode | Draco encode | pcm / Draco | >= 5 M/s | pcm decode | Draco "
      "decode | pcm / Draco | >= 10 M/s | bits / point pcm / Draco |\n"
      "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
  PrintSpeedRow("dense", dense, tally);
  PrintSpeedRow("10 % compact (PLY in)", compact, tally);
}

void PrintRefineTable(const std::string& model, double from_pcmz, double from_ply, Tally& tally) {
  std::printf(
      "\nDecode and refine: `pcm refine C.pcmz OUT.ply --rate 1` against `pcm refine C.ply "
      "OUT.ply --rate 1` (C = the %s simplified to 10 %%); wall time, interleaved, median of "
      "%d\n\n",
      model.c_str(), kRuns);
  std::printf(
      "| from .pcmz | from PLY | .pcmz / PLY | target <= 1 |\n| --- | --- | --- | --- |\n"
      "| %.3f s | %.3f s | %.3f | %s |\n",
      from_pcmz, from_ply, from_pcmz / from_ply, tally.Target(from_pcmz <= from_ply));
}

Status RunTables(const CodecInput& dense, const std::filesystem::path& dir, Tally& tally) {
  const std::string compact_ply = (dir / "compact-10.ply").string();
  const std::string compact_pcmz = (dir / "compact-10.pcmz").string();
  PCM_RETURN_IF_ERROR(RunPcm({"simplify", dense.path, compact_ply, "--rate", "0.1"}, dir).status());
  PCM_RETURN_IF_ERROR(
      RunPcm({"simplify", dense.path, compact_pcmz, "--rate", "0.1"}, dir).status());
  PCM_ASSIGN_OR_RETURN(const CloudSpeeds dense_speeds, MeasureCloud(dense.path, dir));
  PCM_ASSIGN_OR_RETURN(const CloudSpeeds compact_speeds, MeasureCloud(compact_ply, dir));
  PrintSpeedTable(dense.model, dense_speeds, compact_speeds, tally);
  PCM_ASSIGN_OR_RETURN(const auto refine, MeasureRefine(compact_pcmz, compact_ply, dir));
  PrintRefineTable(dense.model, refine.first, refine.second, tally);
  std::filesystem::remove(compact_ply);
  std::filesystem::remove(compact_pcmz);
  return Status::Ok();
}

}  // namespace

void RunSpeedTables(const CodecInput& dense, const std::filesystem::path& dir, Tally& tally) {
  const Status status = RunTables(dense, dir, tally);
  if (!status.ok()) tally.Failed(status.WithContext("speed tables"));
}

}  // namespace pcm::bench
