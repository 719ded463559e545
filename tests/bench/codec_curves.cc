#include "tests/bench/codec_curves.h"

#include <cmath>
#include <cstdio>
#include <string>

#include "core/io/point_file.h"
#include "core/text/grouped.h"
#include "tests/bench/draco_codec.h"

namespace pcm::bench {

namespace {

constexpr double kMaxShareOfDraco = 0.5;      // pcm bits <= this x Draco's at the same D1
constexpr double kMaxBitsAtTenPercent = 1.2;  // bits per original point at 10 %
constexpr double kShareTargetRates[] = {0.02, 0.05, 0.10};

std::string RateArgument(double rate) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", rate);
  return text;
}

bool IsRate(double rate, double wanted) { return std::abs(rate - wanted) < 1e-9; }

bool HasShareTarget(double rate) {
  for (double wanted : kShareTargetRates) {
    if (IsRate(rate, wanted)) return true;
  }
  return false;
}

std::string Db(double psnr) {
  char text[32];
  std::snprintf(text, sizeof text, std::isfinite(psnr) ? "%.2f dB" : "inf", psnr);
  return text;
}

Result<PcmPoint> RunPcmRate(const CodecInput& input, double rate,
                            const std::filesystem::path& dir) {
  const std::string pcmz = (dir / "compact.pcmz").string();
  const std::string decoded = (dir / "compact.ply").string();
  const std::string refined = (dir / "refined.ply").string();
  PcmPoint point;
  point.rate = rate;
  PCM_RETURN_IF_ERROR(
      RunPcm({"simplify", input.path, pcmz, "--rate", RateArgument(rate)}, dir).status());
  PCM_ASSIGN_OR_RETURN(point.bytes, FileBytes(pcmz));
  point.bits_per_point = 8.0 * point.bytes / input.points;
  PCM_RETURN_IF_ERROR(RunPcm({"decode", pcmz, decoded}, dir).status());
  PCM_RETURN_IF_ERROR(RunPcm({"refine", pcmz, refined, "--rate", "1"}, dir).status());
  PCM_ASSIGN_OR_RETURN(point.compact, ComparePsnr(input.path, decoded, dir));
  PCM_ASSIGN_OR_RETURN(point.refined, ComparePsnr(input.path, refined, dir));
  point.refined_points = point.refined.test_points;
  for (const std::string& path : {pcmz, decoded, refined}) std::filesystem::remove(path);
  return point;
}

Result<DracoPoint> RunDracoBits(const CodecInput& input, std::span<const Vec3f> positions, int bits,
                                const std::filesystem::path& dir) {
  PCM_ASSIGN_OR_RETURN(DracoRoundTrip trip, RoundTripThroughDraco(positions, bits));
  const std::string decoded = (dir / "draco.ply").string();
  PCM_RETURN_IF_ERROR(WritePlyFile(decoded, trip.decoded).WithContext("writing " + decoded));
  PCM_ASSIGN_OR_RETURN(const Quality quality, ComparePsnr(input.path, decoded, dir));
  std::filesystem::remove(decoded);
  return DracoPoint{.bits = bits,
                    .bytes = trip.encoded_bytes,
                    .bits_per_point = 8.0 * trip.encoded_bytes / positions.size(),
                    .quality = quality,
                    .encode_seconds = trip.encode_seconds,
                    .decode_seconds = trip.decode_seconds,
                    .method = trip.method};
}

// The two target cells of one pcm row.
std::string TargetCells(const PcmPoint& point, const std::optional<double>& draco_bits,
                        Tally& tally) {
  std::string cells;
  if (!HasShareTarget(point.rate)) {
    cells = " - |";
  } else if (!draco_bits) {
    cells = std::string(" ") + tally.Unmeasured() + " |";
  } else {
    cells = std::string(" ") +
            tally.Target(point.bits_per_point <= kMaxShareOfDraco * *draco_bits) + " |";
  }
  if (!IsRate(point.rate, 0.10)) return cells + " - |";
  return cells + " " + tally.Target(point.bits_per_point <= kMaxBitsAtTenPercent) + " |";
}

void PrintPcmTable(const CodecInput& input, const ModelCurves& curves, Tally& tally) {
  std::printf(
      "\n%s, %s points: pcm (`pcm simplify --rate R` to .pcmz, `pcm decode`, `pcm refine "
      "--rate 1`)\n\n",
      input.model.c_str(), Grouped(input.points).c_str());
  std::printf(
      "| rate | .pcmz bytes | bits / original point | compact D1 | compact D2 | refined points "
      "| refined D1 | refined D2 | Draco bits at refined D1 | pcm / Draco | <= 0.5 x Draco "
      "(2, 5, 10 %%) | <= %.1f bits (10 %%) |\n",
      kMaxBitsAtTenPercent);
  std::printf("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
  const std::vector<RdPoint> draco = DracoCurve(curves.draco);
  for (const PcmPoint& p : curves.pcm) {
    const std::optional<double> draco_bits = RateAtPsnr(draco, p.refined.d1_db);
    char draco_cells[64];
    if (draco_bits) {
      std::snprintf(draco_cells, sizeof draco_cells, "%.3f | %.2f |", *draco_bits,
                    p.bits_per_point / *draco_bits);
    } else {
      std::snprintf(draco_cells, sizeof draco_cells, "beyond Draco's %d to %d bits | - |",
                    kDracoMinBits, kDracoMaxBits);
    }
    std::printf("| %g %% | %s | %.3f | %s | %s | %s | %s | %s | %s%s\n", 100 * p.rate,
                Grouped(p.bytes).c_str(), p.bits_per_point, Db(p.compact.d1_db).c_str(),
                Db(p.compact.d2_db).c_str(), Grouped(p.refined_points).c_str(),
                Db(p.refined.d1_db).c_str(), Db(p.refined.d2_db).c_str(), draco_cells,
                TargetCells(p, draco_bits, tally).c_str());
  }
}

void PrintDracoTable(const CodecInput& input, const ModelCurves& curves) {
  std::printf(
      "\n%s, %s points: Draco 1.5.5, positions only (encoding speed %d, decoding speed %d)\n\n",
      input.model.c_str(), Grouped(input.points).c_str(), kDracoEncodingSpeed, kDracoDecodingSpeed);
  std::printf(
      "| position bits | method | bytes | bits / point | D1 | D2 | encode | decode |\n"
      "| --- | --- | --- | --- | --- | --- | --- | --- |\n");
  for (const DracoPoint& d : curves.draco) {
    std::printf("| %d | %s | %s | %.3f | %s | %s | %.2f M pts/s | %.2f M pts/s |\n", d.bits,
                d.method, Grouped(d.bytes).c_str(), d.bits_per_point, Db(d.quality.d1_db).c_str(),
                Db(d.quality.d2_db).c_str(), input.points / d.encode_seconds / 1e6,
                input.points / d.decode_seconds / 1e6);
  }
}

}  // namespace

std::vector<PcmPoint> RunPcmCurve(const CodecInput& input, bool pcm_has_codec,
                                  const std::filesystem::path& dir, Tally& tally) {
  std::vector<PcmPoint> curve;
  if (!pcm_has_codec) return curve;
  for (double rate : kCompactRates) {
    auto point = RunPcmRate(input, rate, dir);
    if (!point.ok()) {
      tally.Failed(point.status().WithContext(input.model + " at rate " + RateArgument(rate)));
      continue;
    }
    curve.push_back(*point);
  }
  return curve;
}

std::vector<DracoPoint> RunDracoCurve(const CodecInput& input, std::span<const Vec3f> positions,
                                      const std::filesystem::path& dir, Tally& tally) {
  std::vector<DracoPoint> curve;
  for (int bits = kDracoMinBits; bits <= kDracoMaxBits; ++bits) {
    auto point = RunDracoBits(input, positions, bits, dir);
    if (!point.ok()) {
      tally.Failed(
          point.status().WithContext(input.model + ", Draco at " + std::to_string(bits) + " bits"));
      continue;
    }
    curve.push_back(*point);
  }
  return curve;
}

std::vector<RdPoint> PcmRefinedCurve(const std::vector<PcmPoint>& pcm) {
  std::vector<RdPoint> curve;
  for (const PcmPoint& p : pcm) {
    if (std::isfinite(p.refined.d1_db)) curve.push_back({p.bits_per_point, p.refined.d1_db});
  }
  return curve;
}

std::vector<RdPoint> DracoCurve(const std::vector<DracoPoint>& draco) {
  std::vector<RdPoint> curve;
  for (const DracoPoint& d : draco) {
    if (std::isfinite(d.quality.d1_db)) curve.push_back({d.bits_per_point, d.quality.d1_db});
  }
  return curve;
}

void PrintModelTables(const CodecInput& input, const ModelCurves& curves, Tally& tally) {
  if (!curves.pcm.empty()) PrintPcmTable(input, curves, tally);
  PrintDracoTable(input, curves);
}

}  // namespace pcm::bench
