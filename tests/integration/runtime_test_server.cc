// A server built with the shared runtime, serving losae.testing.Echo, for the runtime tests.
#include <chrono>
#include <thread>

#include "absl/status/status.h"
#include "common/config/flags.h"
#include "common/runtime/access_gate.h"
#include "common/runtime/grpc_status.h"
#include "common/runtime/metrics.h"
#include "common/runtime/server.h"
#include "losae/testing/echo.grpc.pb.h"

namespace {

class EchoService final : public losae::testing::Echo::Service {
 public:
  explicit EchoService(losae::runtime::AccessGate* gate) : gate_(gate) {}

 private:
  grpc::Status Echo(grpc::ServerContext* context, const losae::testing::EchoRequest* request,
                    losae::testing::EchoResponse* response) override {
    if (grpc::Status admitted = gate_->Admit(*context); !admitted.ok()) return admitted;
    if (request->text().empty()) {
      return losae::runtime::ToGrpcStatus(absl::InvalidArgumentError("text must not be empty"));
    }
    response->set_text(request->text());
    return grpc::Status::OK;
  }

  grpc::Status Count(grpc::ServerContext* context, const losae::testing::CountRequest* request,
                     grpc::ServerWriter<losae::testing::CountResponse>* writer) override {
    for (int i = 0; i < request->count(); ++i) {
      if (context->IsCancelled()) return grpc::Status::CANCELLED;
      std::this_thread::sleep_for(std::chrono::milliseconds(request->interval_ms()));
      losae::testing::CountResponse value;
      value.set_value(i);
      writer->Write(value);
    }
    return grpc::Status::OK;
  }

  losae::runtime::AccessGate* gate_;
};

}  // namespace

int main(int argc, char** argv) {
  losae::runtime::BlockShutdownSignals();
  losae::runtime::ServerOptions options =
      losae::runtime::DefaultServerOptions("runtime-test", 0, 0);
  losae::config::FlagSet flags("losae-runtime-test-server", "Echo service on the shared runtime.");
  losae::runtime::AddServerFlags(flags, &options);
  losae::runtime::AccessConfig access;
  losae::runtime::AddAccessFlags(flags, &access);
  losae::config::ParseOrExit(flags, argc, argv);
  absl::StatusOr<std::unique_ptr<losae::runtime::AccessGate>> gate =
      losae::runtime::AccessGate::Create(access, *losae::runtime::MetricsRegistry(),
                                         "losae.testing.Echo");
  if (!gate.ok()) return 2;
  EchoService service(gate->get());
  options.reflection = losae::runtime::ServeReflection(access, options.reflection);
  return losae::runtime::RunServer(options,
                                   {losae::runtime::ServiceOf<losae::testing::Echo>(&service)});
}
