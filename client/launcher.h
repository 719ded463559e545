// The embedded `pcm` carries no gRPC: its memory and start-up are those of the core alone. The
// commands that talk to a server (serve, health, --server ADDR) run in `pcm-net`, the same CLI
// with the network parts, installed beside it; `pcm` hands such a command line over to it.
#pragma once

namespace pcm::client {

// Whether the command line asks for the network: `serve`, `health`, or a --server option.
bool WantsNetwork(int argc, char** argv);

// Replaces this process with pcm-net (next to this executable) on the same arguments. Returns
// only on failure, with an exit code after printing why.
int RunNetworked(char** argv);

}  // namespace pcm::client
