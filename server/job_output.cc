#include "server/job_output.h"

#include <algorithm>
#include <vector>

#include <fmt/format.h>

#include "core/codec/pcmz_stream.h"
#include "server/wire.h"

namespace pcm::server {
namespace {

// Both jobs write positions, normals and feature tags.
constexpr Attributes kOutputPlanes{.normals = true, .features = true};

// Room a JobResponse needs around a piece's bytes (its tag and length).
constexpr size_t kResponseOverhead = 16;

// Sends each chunk as JobResponse.chunk messages.
class ChunkSink final : public PointSink {
 public:
  explicit ChunkSink(ResponseWriter& writer) : writer_(writer) {}
  Status Write(const PointBatch& chunk) override {
    for (size_t begin = 0; begin < chunk.size(); begin += wire::kChunkPoints) {
      v1::JobResponse message;
      wire::EncodeChunk(chunk, begin, std::min(chunk.size(), begin + wire::kChunkPoints),
                        kOutputPlanes, message.mutable_chunk());
      if (!writer_.SendOutput(std::move(message))) return writer_.Stopped();
    }
    return Status::Ok();
  }
  Status Commit() override { return Status::Ok(); }

 private:
  ResponseWriter& writer_;
};

// Codes the points and sends each piece the encoder emits as a JobResponse.pcmz message.
class PcmzSink final : public PointSink {
 public:
  PcmzSink(ResponseWriter& writer, codec::PcmzEncodeOptions options)
      : writer_(writer),
        encoder_(std::move(options), [this](std::vector<uint8_t> piece) { return Send(piece); }) {}
  Status Write(const PointBatch& chunk) override { return encoder_.Add(chunk); }
  Status Commit() override { return encoder_.Finish(); }

 private:
  Status Send(const std::vector<uint8_t>& piece) {
    if (piece.size() + kResponseOverhead > static_cast<size_t>(wire::kMaxMessageBytes)) {
      return ResourceExhaustedError(
          fmt::format("block {} of the output is coded in {} bytes, over the {} a message may "
                      "carry",
                      encoder_.blocks(), piece.size(), wire::kMaxMessageBytes));
    }
    v1::JobResponse message;
    message.set_pcmz(piece.data(), piece.size());
    if (!writer_.SendOutput(std::move(message))) return writer_.Stopped();
    return Status::Ok();
  }

  ResponseWriter& writer_;
  codec::PcmzEncoder encoder_;
};

v1::JobResponse OutputHeaderMessage(const OutputHeader& header) {
  v1::JobResponse message;
  v1::OutputHeader* out = message.mutable_output_header();
  *out->mutable_attributes() = wire::ToProto(kOutputPlanes);
  for (const std::string& c : header.comments) out->add_comments(c);
  *out->mutable_origin() = wire::ToProto(header.origin);
  return message;
}

}  // namespace

SinkFactory OpenResponseSink(ResponseWriter& writer, std::optional<PcmzCoding> pcmz) {
  return [&writer, pcmz](const OutputHeader& header) -> Result<std::unique_ptr<PointSink>> {
    std::optional<codec::PcmzEncodeOptions> encode;
    if (pcmz) {
      Result<codec::PcmzEncodeOptions> options = PcmzEncodeOptionsFor(
          PcmzWriteOptionsFor(*pcmz, kOutputPlanes, header.comments, header.origin));
      if (!options.ok()) return options.status().WithContext("pcmz output");
      encode = std::move(*options);
    }
    if (!writer.SendOutput(OutputHeaderMessage(header))) return writer.Stopped();
    if (encode) return std::unique_ptr<PointSink>(std::make_unique<PcmzSink>(writer, *encode));
    return std::unique_ptr<PointSink>(std::make_unique<ChunkSink>(writer));
  };
}

}  // namespace pcm::server
