// `pcm encode` and `pcm decode`: any cloud to .pcmz (pcm's bitstream) and back to PLY.
#pragma once

#include <atomic>
#include <memory>

#include <CLI/CLI.hpp>

namespace pcm::client {

class CodecCommands {
 public:
  explicit CodecCommands(CLI::App& app);
  bool selected() const;
  // Both stop when `cancelled` (may be null) is set, removing their temporary output.
  int Run(const std::atomic<bool>* cancelled);

 private:
  struct EncodeArgs;
  struct DecodeArgs;
  CLI::App* encode_ = nullptr;
  CLI::App* decode_ = nullptr;
  std::shared_ptr<EncodeArgs> encode_args_;
  std::shared_ptr<DecodeArgs> decode_args_;
};

}  // namespace pcm::client
