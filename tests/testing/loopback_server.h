// A gRPC server on a free loopback port, for the integration tests that call a service over the
// wire (header only: the tests that use it link gRPC already; test_support does not).
#ifndef LOSAE_TESTS_TESTING_LOOPBACK_SERVER_H_
#define LOSAE_TESTS_TESTING_LOOPBACK_SERVER_H_

#include <memory>
#include <string>

#include "grpcpp/channel.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "grpcpp/security/server_credentials.h"
#include "grpcpp/server.h"
#include "grpcpp/server_builder.h"

namespace losae::testing {

struct LoopbackServer {
  std::unique_ptr<grpc::Server> server;  // null when it could not start
  std::shared_ptr<grpc::Channel> channel;  // to it, insecure
};

inline LoopbackServer StartLoopbackServer(grpc::Service* service) {
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
  builder.RegisterService(service);
  LoopbackServer started;
  started.server = builder.BuildAndStart();
  if (started.server == nullptr || port <= 0) {
    started.server.reset();
    return started;
  }
  started.channel = grpc::CreateChannel("127.0.0.1:" + std::to_string(port),
                                        grpc::InsecureChannelCredentials());
  return started;
}

}  // namespace losae::testing

#endif  // LOSAE_TESTS_TESTING_LOOPBACK_SERVER_H_
