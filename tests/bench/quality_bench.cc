// Quality benchmark: pcm's compact cloud (pcm::Simplify, default options at each rate) against
// the well-known simplifiers of simplify_peers.h, each searched to pcm's output count (within
// 0.5 %), on the fandisk and the coupling (CAD parts), the bunny and the armadillo (scans), each
// sampled at 1 M points (seed 7, as tests/support/models.h SampleModel). Every cloud is scored on
// quality_measures.h: Hausdorff, Chamfer, the sharp edges kept, D1 and D2 PSNR against the dense
// cloud, and the mean distance from the kept points to the mesh.
//
// Prints a markdown table per model and rate with the best value of each column marked `*`, and
// for pcm the columns on which it is at least as good as every peer and whether any peer is at
// least as good on all of them (Pareto). Only pcm's Simplify is timed; the peers run after it.
//
// Usage: pcm_quality_bench [--models fandisk,bunny,couplingdown,armadillo]
//                          [--rates 0.02,0.05,0.1,0.2] [--points 1000000]
// Exits 1 for a bad command line or a job that could not run (a model unreadable, Simplify
// failing); a peer that misses the count is reported in its table, not an error.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry/box.h"
#include "core/io/mesh_file.h"
#include "core/sampling/surface_sampler.h"
#include "core/simplify/simplify.h"
#include "core/text/grouped.h"
#include "tests/bench/bench_support.h"
#include "tests/bench/quality_measures.h"
#include "tests/bench/simplify_peers.h"
#include "tests/support/models.h"

namespace {

using pcm::Grouped;
using pcm::bench::ParseKnownNames;
using pcm::bench::ParsePointCount;
using pcm::bench::Peer;
using pcm::bench::QualityReference;
using pcm::bench::QualityScores;
using pcm::bench::SplitCommas;

constexpr const char* kModels[] = {"fandisk", "bunny", "couplingdown", "armadillo"};
constexpr uint64_t kSeed = 7;  // SampleModel's

struct QualityArgs {
  std::vector<std::string> models = {std::begin(kModels), std::end(kModels)};
  std::vector<double> rates = {0.02, 0.05, 0.1, 0.2};
  uint64_t points = 1'000'000;
  std::string error;  // non-empty for a bad command line: what and where
};

std::string ParseRates(const std::string& text, std::vector<double>& rates) {
  rates.clear();
  for (const std::string& item : SplitCommas(text)) {
    char* end = nullptr;
    const double rate = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !(rate > 0 && rate <= 1)) {
      return "--rates: '" + item + "' in '" + text + "' is not a rate in (0, 1]";
    }
    rates.push_back(rate);
  }
  return "";
}

QualityArgs ParseArgs(int argc, char** argv) {
  QualityArgs args;
  for (int i = 1; i < argc && args.error.empty(); ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--points" && has_value) {
      args.error = ParsePointCount(arg, argv[++i], args.points);
    } else if (arg == "--models" && has_value) {
      args.error = ParseKnownNames(arg, argv[++i], kModels, args.models);
    } else if (arg == "--rates" && has_value) {
      args.error = ParseRates(argv[++i], args.rates);
    } else {
      args.error = "argument " + std::to_string(i) + ": '" + arg +
                   "' is not --models LIST, --rates LIST or --points N";
    }
  }
  return args;
}

// A table column: its heading, which way is better, its value in a row (nullopt: "-") and how it
// is printed.
struct Column {
  const char* name;
  bool higher_is_better;
  std::optional<double> (*value)(const QualityScores&);
  const char* format;
  double scale;  // printed value = value × scale
};

const Column kColumns[] = {
    {"Hausdorff", false, [](const QualityScores& s) { return std::optional(s.hausdorff); }, "%.3e",
     1},
    {"Chamfer", false, [](const QualityScores& s) { return std::optional(s.chamfer); }, "%.3e", 1},
    {"edge share", true, [](const QualityScores& s) { return s.edge_share; }, "%.1f %%", 100},
    {"edge mean", false, [](const QualityScores& s) { return s.edge_mean; }, "%.3e", 1},
    {"D1 dB", true, [](const QualityScores& s) { return std::optional(s.d1_db); }, "%.2f", 1},
    {"D2 dB", true, [](const QualityScores& s) { return std::optional(s.d2_db); }, "%.2f", 1},
    {"surface mean", false, [](const QualityScores& s) { return std::optional(s.surface_mean); },
     "%.3e", 1},
};

bool AtLeastAsGood(const Column& column, double a, double b) {
  return column.higher_is_better ? a >= b : a <= b;
}

struct Row {
  std::string method;
  QualityScores scores;
  bool reached = true;  // its count is within the tolerance of pcm's: compared
  std::string search;   // how a peer's parameter was found, or why it was not
};

// The best value of the column among the rows compared, if any has one.
std::optional<double> Best(const Column& column, const std::vector<Row>& rows) {
  std::optional<double> best;
  for (const Row& row : rows) {
    const auto v = column.value(row.scores);
    if (row.reached && v && (!best || !AtLeastAsGood(column, *best, *v))) best = v;
  }
  return best;
}

void PrintTable(const std::vector<Row>& rows) {
  std::printf("| method | points |");
  for (const Column& c : kColumns) std::printf(" %s |", c.name);
  std::printf("\n| --- | ---: |");
  for (size_t i = 0; i < std::size(kColumns); ++i) std::printf(" ---: |");
  std::printf("\n");
  for (const Row& row : rows) {
    std::printf("| %s | %s%s |", row.method.c_str(), Grouped(row.scores.points).c_str(),
                row.reached ? "" : " (missed)");
    for (const Column& c : kColumns) {
      const auto v = c.value(row.scores);
      if (!v) {
        std::printf(" - |");
        continue;
      }
      char text[32];
      std::snprintf(text, sizeof text, c.format, *v * c.scale);
      const auto best = Best(c, rows);
      std::printf(" %s%s |", text, row.reached && best && *v == *best ? "*" : "");
    }
    std::printf("\n");
  }
}

// pcm (rows[0]) against the peers that reached its count.
void PrintPareto(const std::vector<Row>& rows) {
  std::string as_good, losing;
  std::vector<bool> dominates(rows.size(), true);  // peer i at least as good on every column
  bool any_peer = false;
  for (const Column& c : kColumns) {
    const auto ours = c.value(rows[0].scores);
    if (!ours) continue;
    std::string beaten_by;
    for (size_t i = 1; i < rows.size(); ++i) {
      if (!rows[i].reached) continue;
      any_peer = true;
      const double theirs = *c.value(rows[i].scores);
      if (!AtLeastAsGood(c, *ours, theirs)) {
        beaten_by += (beaten_by.empty() ? "" : ", ") + rows[i].method;
      }
      if (!AtLeastAsGood(c, theirs, *ours)) dominates[i] = false;
    }
    std::string& list = beaten_by.empty() ? as_good : losing;
    list += (list.empty() ? "" : "; ") + std::string(c.name);
    if (!beaten_by.empty()) losing += " (to " + beaten_by + ")";
  }
  bool dominated = false;
  for (size_t i = 1; i < rows.size(); ++i) dominated |= rows[i].reached && dominates[i];
  std::printf("\npcm: at least as good as every peer on: %s\n",
              as_good.empty() ? "-" : as_good.c_str());
  std::printf("pcm: Pareto: %s (%s), losing on: %s\n",
              !any_peer   ? "-"
              : dominated ? "no"
                          : "yes",
              dominated ? "a peer is at least as good on every column"
                        : "no peer is at least as good on every column",
              losing.empty() ? "-" : losing.c_str());
}

// One rate of one model: pcm, then each peer at pcm's count. False when Simplify failed.
bool RunRate(const pcm::SurfaceSamples& samples, const QualityReference& reference,
             const std::string& model, double rate) {
  pcm::PointBatch cloud;
  cloud.AppendAll(samples.points);
  pcm::SimplifyOptions options;
  options.rate = rate;
  const auto start = std::chrono::steady_clock::now();
  auto ours = pcm::Simplify(std::move(cloud), options);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!ours.ok()) {
    std::fprintf(stderr, "pcm_quality_bench: %s at rate %g: Simplify: %s\n", model.c_str(), rate,
                 ours.status().ToString().c_str());
    return false;
  }
  const auto kept = ours->points.positions();
  std::vector<Row> rows;
  rows.push_back({"pcm", pcm::bench::MeasureQuality(reference, kept), true, ""});
  for (const Peer peer : pcm::bench::kPeers) {
    const pcm::bench::PeerRun run =
        pcm::bench::RunPeerAtCount(peer, samples.points.positions(), kept.size());
    char search[160];
    std::snprintf(search, sizeof search, "%s %.6g in %d runs, %.1f s",
                  pcm::bench::PeerParameterName(peer), run.parameter, run.runs, run.seconds);
    rows.push_back({pcm::bench::PeerName(peer), pcm::bench::MeasureQuality(reference, run.points),
                    run.reached.ok(), run.reached.ok() ? search : run.reached.ToString()});
  }
  std::printf("\n### %s, %s points, rate %g %%: pcm keeps %s points (Simplify %.2f s)\n\n",
              model.c_str(), Grouped(reference.dense().size()).c_str(), 100 * rate,
              Grouped(kept.size()).c_str(), seconds);
  PrintTable(rows);
  PrintPareto(rows);
  std::printf("\nsearched:");
  for (size_t i = 1; i < rows.size(); ++i) {
    std::printf("%s %s: %s", i == 1 ? "" : ";", rows[i].method.c_str(), rows[i].search.c_str());
  }
  std::printf("\n");
  return true;
}

// All the rates of one model. False when a job could not run.
bool RunModel(const std::string& model, const QualityArgs& args) {
  const auto mesh = pcm::ReadMesh(std::string(PCM_TEST_DATA_DIR) + "/" + model + ".off");
  if (!mesh.ok()) {
    std::fprintf(stderr, "pcm_quality_bench: %s\n", mesh.status().ToString().c_str());
    return false;
  }
  auto sampler = pcm::SurfaceSampler::Create(*mesh, kSeed);
  if (!sampler.ok()) {
    std::fprintf(stderr, "pcm_quality_bench: %s: %s\n", model.c_str(),
                 sampler.status().ToString().c_str());
    return false;
  }
  const pcm::SurfaceSamples samples = sampler->Next(args.points);
  const auto dense = samples.points.positions();
  const float diagonal = pcm::BoundingBox(dense).Diagonal();
  const auto edges = pcm::testing::SharpEdges(*mesh, pcm::bench::kSharpEdgeDegrees);
  auto reference = QualityReference::Build(
      dense, samples.points.normals(), *mesh,
      pcm::testing::SampleSegments(edges, float(pcm::bench::kEdgeSampleSpacing) * diagonal));
  if (!reference.ok()) {
    std::fprintf(stderr, "pcm_quality_bench: %s: %s\n", model.c_str(),
                 reference.status().ToString().c_str());
    return false;
  }
  std::printf("\n## %s: %s triangles, %s sharp edges (> %g degrees), %s edge samples\n",
              model.c_str(), Grouped(mesh->faces.size()).c_str(), Grouped(edges.size()).c_str(),
              pcm::bench::kSharpEdgeDegrees, Grouped(reference->edge_samples().size()).c_str());
  bool ok = true;
  for (const double rate : args.rates) ok &= RunRate(samples, *reference, model, rate);
  return ok;
}

}  // namespace

int main(int argc, char** argv) {
  const QualityArgs args = ParseArgs(argc, argv);
  if (!args.error.empty()) {
    std::fprintf(stderr, "pcm_quality_bench: %s\n", args.error.c_str());
    return 1;
  }
  double load[1] = {0};
  getloadavg(load, 1);
  std::printf(
      "# Quality: pcm's compact cloud against PCL- and CGAL-style simplifiers at its point count"
      "\n\n%s points a model (seed %llu); %ld cores, load average %.2f at the start. Distances "
      "in dense-cloud bounding-box diagonals; D1/D2 PSNR with peak = that diagonal, D2 on the "
      "sampled face normals; edge share: edge samples with a kept point within %g diagonals. "
      "`*`: the best of the column.\n",
      Grouped(args.points).c_str(), static_cast<unsigned long long>(kSeed),
      sysconf(_SC_NPROCESSORS_ONLN), load[0], pcm::bench::kEdgeNearDistance);
  const auto start = std::chrono::steady_clock::now();
  bool ok = true;
  for (const std::string& model : args.models) ok &= RunModel(model, args);
  std::printf("\nquality bench: %.0f s\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  return ok ? 0 : 1;
}
