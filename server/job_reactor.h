// The reactor of one Simplify or Refine stream. Its gRPC callbacks only record what happened,
// start the next read or write and wake the job; they never block. The job runs on a worker
// thread and pulls input messages through an UploadSource (chunks or .pcmz pieces); the reactor
// reads at most 4 messages ahead of it and queues at most 4 output messages behind the one gRPC
// is sending, so a slow peer on either side makes the other wait (HTTP/2 flow control) and the
// server buffers a few messages, never the cloud.
#pragma once

#include <grpcpp/grpcpp.h>

#include "pcm/v1/point_cloud.grpc.pb.h"
#include "server/service.h"
#include "server/stream_source.h"

namespace pcm::server {

// Checks the token, admits the job (or finishes the call with UNAUTHENTICATED,
// RESOURCE_EXHAUSTED or UNAVAILABLE before reading anything) and starts it. The
// reactor deletes itself when the call is done.
grpc::ServerBidiReactor<v1::JobRequest, v1::JobResponse>* NewJobReactor(
    grpc::CallbackServerContext* context, JobKind kind, const JobEnvironment& environment);

}  // namespace pcm::server
