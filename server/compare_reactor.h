// The reactor of one Compare call (a client stream). Its gRPC callbacks only record what arrived
// and wake the job; they never block. The job runs on a worker thread: it reads the upload
// (CompareUpload: header, mesh into the job's work directory, both clouds, end marker) through a
// ReadAhead, runs core Compare with a JobContext the call's cancellation stops, and answers with
// the report as JSON and text.
#pragma once

#include <grpcpp/grpcpp.h>

#include "pcm/v1/point_cloud.grpc.pb.h"
#include "server/service.h"

namespace pcm::server {

// Checks the token, admits the job (or finishes the call with UNAUTHENTICATED,
// RESOURCE_EXHAUSTED or UNAVAILABLE before reading anything) and starts it. `response` is
// gRPC's, filled before the call finishes OK. The reactor deletes itself when the call is done.
grpc::ServerReadReactor<v1::CompareRequest>* NewCompareReactor(grpc::CallbackServerContext* context,
                                                               v1::CompareResponse* response,
                                                               const JobEnvironment& environment);

}  // namespace pcm::server
