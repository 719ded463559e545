#include "core/compare/compare_summary.h"

#include <cmath>

#include <fmt/format.h>

#include "core/text/grouped.h"

namespace pcm {
namespace {

using nlohmann::json;

// A number, or null when it is not finite (JSON has no infinity or NaN).
json Number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::string Db(double psnr) { return std::isfinite(psnr) ? fmt::format("{:.2f} dB", psnr) : "inf"; }

const char* ClassName(int c) { return FeatureName(static_cast<Feature>(c)); }

json Directed(const DirectedDistances& d) {
  return {{"mean", d.mean}, {"rms", d.rms}, {"max", d.max}};
}

json Distances(const DistanceSummary& d) {
  return {{"chamfer", d.chamfer},
          {"hausdorff", d.hausdorff},
          {"test_to_original", Directed(d.test_to_reference)},
          {"original_to_test", Directed(d.reference_to_test)},
          {"plane_rms_test_to_original", d.plane_rms_test_to_reference},
          {"plane_rms_original_to_test", d.plane_rms_reference_to_test}};
}

json Psnr(const PsnrMetric& p) {
  return {{"mse_test_to_original", p.mse_test_to_reference},
          {"mse_original_to_test", p.mse_reference_to_test},
          {"mse", p.mse},
          {"psnr_db", Number(p.psnr_db)}};
}

json CompactRow(const CompactClassRow& row) {
  return {{"points", row.points},
          {"capacity", row.capacity},
          {"delta", row.delta},
          {"degenerate", row.degenerate}};
}

json CompactJson(const CompactReport& c) {
  json by_feature = json::object();
  if (c.has_features) {
    for (int f = 0; f < kFeatureCount; ++f) by_feature[ClassName(f)] = CompactRow(c.by_feature[f]);
  }
  return {{"rate", c.rate},
          {"capacity", c.capacity},
          {"cluster_size", c.cluster_size},
          {"overall", CompactRow(c.overall)},
          {"by_feature", by_feature}};
}

json Accuracy(const AccuracyAggregate& a) {
  return {{"measured", a.measured},
          {"unmeasured", a.unmeasured},
          {"accumulated", a.accumulated},
          {"thesis", a.thesis},
          {"rms", a.rms},
          {"mean", a.mean},
          {"max", a.max}};
}

json RefinedJson(const RefinedReport& r) {
  json loss = json::object(), leaves = json::object(), test_leaves = json::object(),
       share = json::object(), missed = json::object();
  for (int c = 0; c < kFeatureCount; ++c) {
    json became = json::object();
    for (int t = 0; t < kFeatureCount; ++t) became[ClassName(t)] = r.loss[c].became[t];
    loss[ClassName(c)] = {{"leaves", r.loss[c].leaves},
                          {"kept", r.loss[c].kept(c)},
                          {"lost", r.loss[c].lost(c)},
                          {"vanished", r.loss[c].vanished},
                          {"became", became}};
    leaves[ClassName(c)] = r.original_leaves_by_class[c];
    test_leaves[ClassName(c)] = r.test_leaves_by_class[c];
    share[ClassName(c)] = r.share[c];
    missed[ClassName(c)] = r.missed[c];
  }
  return {{"leaves", r.leaves},
          {"original_leaves_by_class", leaves},
          {"test_leaves_by_class", test_leaves},
          {"leaves_by_neighbourhood", {{"original", r.special_original}, {"test", r.special_test}}},
          {"test_points_outside", r.test_points_outside},
          {"scale", {r.scale.x(), r.scale.y(), r.scale.z()}},
          {"shrink", {r.shrink.x(), r.shrink.y(), r.shrink.z()}},
          {"missed", missed},
          {"feature_loss", loss},
          {"flat", Accuracy(r.flat)},
          {"crease", Accuracy(r.crease)},
          {"corner", Accuracy(r.corner)},
          {"share", share},
          {"total_thesis", r.total_thesis},
          {"total_rms", r.total_rms}};
}

std::string MetricsText(const CloudMetrics& m) {
  const DistanceSummary &n = m.normalised, &raw = m.raw;
  std::string t;
  t += fmt::format(
      "  chamfer        {:.4e} of the diagonal (raw {:.6g}): test->original {:.4e}, "
      "original->test {:.4e}\n",
      n.chamfer, raw.chamfer, n.test_to_reference.mean, n.reference_to_test.mean);
  t += fmt::format(
      "  hausdorff      {:.4e} of the diagonal (raw {:.6g}): test->original {:.4e}, "
      "original->test {:.4e}\n",
      n.hausdorff, raw.hausdorff, n.test_to_reference.max, n.reference_to_test.max);
  t += fmt::format("  D1 PSNR        {} (MSE {:.4e}, peak = original diagonal {:.6g})\n",
                   Db(m.d1.psnr_db), m.d1.mse, m.diagonal);
  t += fmt::format("  D2 PSNR        {} (MSE {:.4e}; normals {})\n", Db(m.d2.psnr_db), m.d2.mse,
                   m.normals_estimated == 0
                       ? std::string("from the original")
                       : fmt::format("{} estimated by PCA", Grouped(m.normals_estimated)));
  return t;
}

std::string CompactText(const CompactReport& c) {
  auto capacity = [&](int f) {
    return c.has_features ? fmt::format("{:>8.2f}", c.by_feature[f].capacity) : "       -";
  };
  std::string t =
      "  compact vs original (thesis Table 12; capacity = original points per "
      "compact point)\n";
  t += "    model      flat   crease   corner   final report (delta)\n";
  t += fmt::format("    {:>6.2f} % {} {} {} {:>9.2f} %\n", 100 * c.rate, capacity(0), capacity(1),
                   capacity(2), 100 * c.overall.delta);
  t += fmt::format("    num = m/n = {:.3f}, each compact point against its {} nearest originals",
                   c.capacity, c.cluster_size);
  if (c.has_features) {
    t += fmt::format("; delta flat {:.2f} %, crease {:.2f} %, corner {:.2f} %",
                     100 * c.by_feature[0].delta, 100 * c.by_feature[1].delta,
                     100 * c.by_feature[2].delta);
  }
  t += "\n";
  if (c.overall.degenerate > 0) {
    t += fmt::format("    {} compact points left out: their cluster has zero radius\n",
                     Grouped(c.overall.degenerate));
  }
  return t;
}

std::string RefinedText(const RefinedReport& r) {
  std::string t = "  refined vs original (thesis Tables 13-14)\n";
  t += fmt::format(
      "    leaves           {}: flat {}, crease {}, corner {} (P {:.1f} / {:.1f} / "
      "{:.1f} %)\n",
      Grouped(r.leaves), Grouped(r.original_leaves_by_class[0]),
      Grouped(r.original_leaves_by_class[1]), Grouped(r.original_leaves_by_class[2]),
      100 * r.share[0], 100 * r.share[1], 100 * r.share[2]);
  t += fmt::format(
      "    missed features  {} creases, {} corners, {} flat (original - test leaves of the "
      "class)\n",
      r.missed[1], r.missed[2], r.missed[0]);
  t += fmt::format(
      "    leaf by leaf     lost {} crease, {} corner, {} flat leaves (class changed or "
      "vanished; {} / {} / {} vanished)\n",
      Grouped(r.loss[1].lost(1)), Grouped(r.loss[2].lost(2)), Grouped(r.loss[0].lost(0)),
      Grouped(r.loss[1].vanished), Grouped(r.loss[2].vanished), Grouped(r.loss[0].vanished));
  t += fmt::format(
      "    errors           flatness {:.4g}, creases {:.4g} rad, corners {:.4g} sr "
      "(sums over {} / {} / {} leaves)\n",
      r.flat.accumulated, r.crease.accumulated, r.corner.accumulated, Grouped(r.flat.measured),
      Grouped(r.crease.measured), Grouped(r.corner.measured));
  t += fmt::format(
      "    thesis (1/n)sqrt(sum x^2)  D_F {:.4e}, D_C {:.4e}, D_R {:.4e}: "
      "normalized report {:.3f} %\n",
      r.flat.thesis, r.crease.thesis, r.corner.thesis, 100 * r.total_thesis);
  t += fmt::format(
      "    true RMS                   D_F {:.4e}, D_C {:.4e}, D_R {:.4e}: "
      "weighted total {:.3f} %\n",
      r.flat.rms, r.crease.rms, r.corner.rms, 100 * r.total_rms);
  t += fmt::format(
      "    test scaled by   {:.5f} {:.5f} {:.5f} (measured shrink {:+.3f} {:+.3f} "
      "{:+.3f} %); {} test points outside the original's leaves\n",
      r.scale.x(), r.scale.y(), r.scale.z(), 100 * r.shrink.x(), 100 * r.shrink.y(),
      100 * r.shrink.z(), Grouped(r.test_points_outside));
  return t;
}

}  // namespace

nlohmann::json CompareJson(const CompareReport& report) {
  const CloudMetrics& m = report.metrics;
  json j = {
      {"mode", CompareModeName(report.mode)},
      {"original_points", m.reference_points},
      {"test_points", m.test_points},
      {"diagonal", m.diagonal},
      {"distances", {{"raw", Distances(m.raw)}, {"normalised", Distances(m.normalised)}}},
      {"psnr",
       {{"peak", m.diagonal},
        {"d1", Psnr(m.d1)},
        {"d2", Psnr(m.d2)},
        {"normals_estimated", m.normals_estimated}}},
      {"seconds",
       {{"metrics", report.seconds_metrics},
        {"mesh", report.seconds_mesh},
        {"mode", report.seconds_mode},
        {"total", report.seconds_total}}},
  };
  if (report.mesh) {
    j["mesh"] = {{"triangles", report.mesh->triangles},
                 {"points", report.mesh->points},
                 {"raw", Directed(report.mesh->raw)},
                 {"normalised", Directed(report.mesh->normalised)}};
  }
  if (report.compact) j["compact"] = CompactJson(*report.compact);
  if (report.refined) j["refined"] = RefinedJson(*report.refined);
  return j;
}

std::string CompareText(const CompareReport& report) {
  const CloudMetrics& m = report.metrics;
  std::string t;
  t += fmt::format("  mode           {} (test {} points, {:.2f} % of the original's {})\n",
                   CompareModeName(report.mode), Grouped(m.test_points),
                   100.0 * m.test_points / m.reference_points, Grouped(m.reference_points));
  t += MetricsText(m);
  if (report.mesh) {
    const MeshDistances& d = *report.mesh;
    t += fmt::format(
        "  to the mesh    mean {:.4e}, rms {:.4e}, max {:.4e} of the diagonal "
        "({} triangles)\n",
        d.normalised.mean, d.normalised.rms, d.normalised.max, Grouped(d.triangles));
  }
  if (report.compact) t += CompactText(*report.compact);
  if (report.refined) t += RefinedText(*report.refined);
  t += fmt::format("  time           {:.2f} s (distances {:.2f}, mesh {:.2f}, {} {:.2f})\n",
                   report.seconds_total, report.seconds_metrics, report.seconds_mesh,
                   CompareModeName(report.mode), report.seconds_mode);
  return t;
}

}  // namespace pcm
