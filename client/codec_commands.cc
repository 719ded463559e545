#include "client/codec_commands.h"

#include <algorithm>
#include <chrono>
#include <iostream>
#include <numeric>

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "client/flag_checks.h"
#include "client/local_job.h"
#include "client/output_flags.h"
#include "core/codec/morton.h"
#include "core/geometry/box.h"
#include "core/io/pcmz_file.h"
#include "core/io/point_file.h"

namespace pcm::client {

struct CodecCommands::EncodeArgs {
  std::string input, output;
  OutputFlags flags;
  bool no_normals = false, no_tags = false;
  uint64_t block_points = 65536;  // at most codec::kMaxBlockPoints
  bool json = false;
};

struct CodecCommands::DecodeArgs {
  std::string input, output;
  bool json = false;
};

namespace {

using Clock = std::chrono::steady_clock;
double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

int Fail(const Status& status) {
  spdlog::error("{}", status.ToString());
  return 1;
}

// The cloud in Morton order over its bounding box at 2^21 cells an axis, so that each block
// holds one compact region (a cloud in any order would give blocks spread over the whole box).
PointBatch InSpaceOrder(const PointBatch& cloud) {
  const Box3f box = BoundingBox(cloud.positions());
  const float extent = std::max(box.Extent().maxCoeff(), 1e-30f);
  const double scale = double((1u << codec::kMaxDepth) - 1) / extent;
  std::vector<std::pair<uint64_t, uint32_t>> order(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Vec3d cell = ((cloud.positions()[i] - box.min).cast<double>() * scale);
    order[i] = {codec::MortonCode(uint32_t(cell.x()), uint32_t(cell.y()), uint32_t(cell.z())),
                uint32_t(i)};
  }
  std::sort(order.begin(), order.end());
  PointBatch sorted(cloud.attributes());
  sorted.Reserve(cloud.size());
  for (const auto& [code, i] : order) sorted.AppendFrom(cloud, i);
  return sorted;
}

std::string Planes(Attributes planes) {
  std::string text = "positions";
  if (planes.features) text += ", tags";
  if (planes.normals) text += ", normals";
  return text;
}

// CANCELLED once `cancelled` (may be null) is set.
Status StopIfCancelled(const std::atomic<bool>* cancelled, const char* where) {
  if (cancelled == nullptr || !cancelled->load()) return Status::Ok();
  return CancelledError(where);
}

int RunEncode(const auto& a, const std::atomic<bool>* cancelled) {
  const Clock::time_point start = Clock::now();
  if (Status writable = CheckOutputPath(a.output); !writable.ok()) return Fail(writable);
  auto source = OpenPointFile(a.input, ReadOptions{.read_normals = !a.no_normals});
  if (!source.ok()) return Fail(source.status());
  auto cloud = ReadRest(**source);
  if (!cloud.ok()) return Fail(cloud.status());
  if (cloud->empty()) return Fail(InvalidArgumentError(a.input + ": no points to encode"));
  const double seconds_read = SecondsSince(start);
  const Clock::time_point sort_start = Clock::now();
  const PointBatch sorted = InSpaceOrder(*cloud);
  cloud->Release();
  const double seconds_sort = SecondsSince(sort_start);
  if (Status s = StopIfCancelled(cancelled, "encode cancelled before coding"); !s.ok()) {
    return Fail(s);
  }
  Attributes planes = sorted.attributes();
  if (a.no_tags) planes.features = false;
  const CloudInfo& info = (*source)->info();
  PcmzWriteOptions options =
      PcmzOptionsFor(a.flags, planes, OutputHeader{info.comments, info.origin});
  options.block_points = static_cast<uint32_t>(a.block_points);  // checked: codec::kMaxBlockPoints
  auto writer = OpenPcmzWriter(a.output, options);
  if (!writer.ok()) return Fail(writer.status());
  if (Status s = (*writer)->Write(sorted); !s.ok()) return Fail(s);
  if (Status s = (*writer)->Commit(); !s.ok()) return Fail(s);
  const PcmzWriteStats stats = (*writer)->stats();
  const double total = SecondsSince(start);
  const double bits = 8.0 * stats.bytes / stats.points;
  if (a.json) {
    nlohmann::json j = {{"input", a.input},
                        {"output", a.output},
                        {"points", stats.points},
                        {"blocks", stats.blocks},
                        {"bytes", stats.bytes},
                        {"bits_per_point", bits},
                        {"step", stats.step},
                        {"planes", Planes(planes)},
                        {"seconds",
                         {{"read", seconds_read},
                          {"order", seconds_sort},
                          {"encode", stats.seconds_coding},
                          {"total", total}}}};
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << fmt::format("pcm encode: {} -> {}\n", a.input, a.output)
            << fmt::format("  points      {} in {} blocks ({})\n", stats.points, stats.blocks,
                           Planes(planes))
            << fmt::format("  size        {} bytes, {:.3f} bits a point\n", stats.bytes, bits)
            << fmt::format("  grid step   {:.6g}\n", stats.step)
            << fmt::format("  time        {:.3f} s ({:.3f} s coding: {:.2f} M points/s)\n", total,
                           stats.seconds_coding, stats.points / stats.seconds_coding / 1e6);
  return 0;
}

int RunDecode(const auto& a, const std::atomic<bool>* cancelled) {
  const Clock::time_point start = Clock::now();
  if (Status writable = CheckOutputPath(a.output); !writable.ok()) return Fail(writable);
  auto source = OpenPcmzFile(a.input);
  if (!source.ok()) return Fail(source.status());
  const CloudInfo& info = (*source)->info();
  auto sink = OpenPlyWriter(a.output, PlyWriteOptions{info.attributes, info.comments, info.origin});
  if (!sink.ok()) return Fail(sink.status());
  uint64_t points = 0;
  for (;;) {
    if (Status s = StopIfCancelled(cancelled, "decode cancelled"); !s.ok()) return Fail(s);
    auto block = (*source)->Next();
    if (!block.ok()) return Fail(block.status());
    if (block->empty()) break;
    if (Status s = (*sink)->Write(*block); !s.ok()) return Fail(s);
    points += block->size();
  }
  if (Status s = (*sink)->Commit(); !s.ok()) return Fail(s);
  const double total = SecondsSince(start);
  const double decode = (*source)->seconds_decoding();
  if (a.json) {
    nlohmann::json j = {{"input", a.input},
                        {"output", a.output},
                        {"points", points},
                        {"bytes", (*source)->file_bytes()},
                        {"bits_per_point", 8.0 * (*source)->file_bytes() / points},
                        {"seconds", {{"decode", decode}, {"total", total}}}};
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << fmt::format("pcm decode: {} -> {}\n", a.input, a.output)
            << fmt::format("  points      {}\n", points)
            << fmt::format("  time        {:.3f} s ({:.3f} s decoding: {:.2f} M points/s)\n", total,
                           decode, points / decode / 1e6);
  return 0;
}

}  // namespace

CodecCommands::CodecCommands(CLI::App& app)
    : encode_args_(std::make_shared<EncodeArgs>()), decode_args_(std::make_shared<DecodeArgs>()) {
  EncodeArgs& e = *encode_args_;
  encode_ = app.add_subcommand("encode", "Code any cloud as .pcmz, pcm's bitstream");
  encode_->add_option("input", e.input, "Cloud: PLY, XYZ, OFF or .pcmz")->required();
  encode_->add_option("output", e.output, ".pcmz file to write")->required()->check(NonEmptyPath());
  encode_->add_option("--precision", e.flags.precision,
                      "Grid step positions are kept on, in the cloud's units (default: 1/10 of "
                      "the median point spacing)");
  encode_
      ->add_option("--normal-tolerance", e.flags.normal_tolerance,
                   "Largest angle, in degrees, between a stored normal and the true one")
      ->capture_default_str();
  encode_->add_flag("--no-normals", e.no_normals, "Leave the normals out");
  encode_->add_flag("--no-tags", e.no_tags, "Leave the feature tags out");
  AddCountOption(*encode_, "--block-points", e.block_points, "Points a block (default 65536)",
                 codec::kMaxBlockPoints);
  encode_->add_flag("--json", e.json, "Print the summary as JSON on stdout");

  DecodeArgs& d = *decode_args_;
  decode_ = app.add_subcommand("decode", "Decode a .pcmz file to binary PLY");
  decode_->add_option("input", d.input, ".pcmz file")->required();
  decode_->add_option("output", d.output, "PLY file to write")->required()->check(NonEmptyPath());
  decode_->add_flag("--json", d.json, "Print the summary as JSON on stdout");
}

bool CodecCommands::selected() const { return encode_->parsed() || decode_->parsed(); }

int CodecCommands::Run(const std::atomic<bool>* cancelled) {
  if (encode_->parsed()) return RunEncode(*encode_args_, cancelled);
  if (decode_->parsed()) return RunDecode(*decode_args_, cancelled);
  return 1;
}

}  // namespace pcm::client
