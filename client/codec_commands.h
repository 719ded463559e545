// `pcm encode` and `pcm decode`: any cloud to .pcmz (pcm's bitstream) and back to PLY.
#pragma once

#include <memory>

#include <CLI/CLI.hpp>

namespace pcm::client {

class CodecCommands {
 public:
  explicit CodecCommands(CLI::App& app);
  bool selected() const;
  int Run();

 private:
  struct EncodeArgs;
  struct DecodeArgs;
  CLI::App* encode_ = nullptr;
  CLI::App* decode_ = nullptr;
  std::shared_ptr<EncodeArgs> encode_args_;
  std::shared_ptr<DecodeArgs> decode_args_;
};

}  // namespace pcm::client
