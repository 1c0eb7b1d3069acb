// Starts a real server built on the shared runtime and checks what every LOSAE server promises:
// health, reflection, /metrics in Prometheus format, graceful shutdown on SIGTERM.
#include <signal.h>

#include <cstdio>
#include <fstream>
#include <atomic>
#include <memory>
#include <set>
#include <string>
#include <thread>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "gmock/gmock.h"
#include "google/protobuf/descriptor.h"
#include "google/protobuf/descriptor.pb.h"
#include "google/protobuf/descriptor_database.h"
#include "grpc/reflection/v1alpha/reflection.grpc.pb.h"
#include "grpcpp/client_context.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "gtest/gtest.h"
#include "losae/testing/echo.grpc.pb.h"
#include "tests/testing/error_details.h"
#include "tests/testing/http_get.h"
#include "tests/testing/subprocess.h"
#include "tests/testing/timing.h"

namespace losae {
namespace {

using ::testing::HasSubstr;
using ::testing::IsSupersetOf;

using RunningServer = testing::RunningService;

RunningServer StartServer(const std::vector<std::string>& extra = {}) {
  absl::StatusOr<RunningServer> server = testing::StartService(LOSAE_RUNTIME_TEST_SERVER, extra);
  EXPECT_TRUE(server.ok()) << server.status();
  EXPECT_GT(server->metrics_port, 0);
  return *std::move(server);
}

int Probe(const RunningServer& server, const std::string& service = "") {
  std::vector<std::string> argv = {LOSAE_HEALTH_PROBE, "--addr", server.address()};
  if (!service.empty()) argv.insert(argv.end(), {"--service", service});
  return testing::RunCommand(argv).exit_code;
}

std::unique_ptr<losae::testing::Echo::Stub> EchoStub(const RunningServer& server) {
  return losae::testing::Echo::NewStub(
      grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials()));
}

grpc::Status CallEcho(losae::testing::Echo::Stub& stub, const std::string& text) {
  grpc::ClientContext context;
  context.set_deadline(absl::ToChronoTime(absl::Now() + absl::Seconds(5)));
  losae::testing::EchoRequest request;
  request.set_text(text);
  losae::testing::EchoResponse response;
  return stub.Echo(&context, request, &response);
}

TEST(RuntimeIntegrationTest, HealthProbeReportsServingForServerAndService) {
  RunningServer server = StartServer();
  EXPECT_EQ(Probe(server), 0);
  EXPECT_EQ(Probe(server, "losae.testing.Echo"), 0);
  EXPECT_NE(Probe(server, "no.such.Service"), 0);
}

TEST(RuntimeIntegrationTest, ReflectionListsAndDescribesEveryService) {
  RunningServer server = StartServer();
  auto stub = grpc::reflection::v1alpha::ServerReflection::NewStub(
      grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  context.set_deadline(absl::ToChronoTime(absl::Now() + absl::Seconds(10)));
  auto stream = stub->ServerReflectionInfo(&context);

  grpc::reflection::v1alpha::ServerReflectionRequest list;
  list.set_list_services("*");
  ASSERT_TRUE(stream->Write(list));
  grpc::reflection::v1alpha::ServerReflectionResponse listed;
  ASSERT_TRUE(stream->Read(&listed));
  std::vector<std::string> names;
  for (const auto& service : listed.list_services_response().service()) {
    names.push_back(service.name());
  }
  EXPECT_THAT(names, IsSupersetOf({"losae.testing.Echo", "grpc.health.v1.Health",
                                   "grpc.reflection.v1alpha.ServerReflection"}));

  // Describe each one as grpcurl does: the file containing the symbol, plus its dependencies.
  google::protobuf::SimpleDescriptorDatabase database;
  std::set<std::string> added_files;
  for (const std::string& name : names) {
    grpc::reflection::v1alpha::ServerReflectionRequest describe;
    describe.set_file_containing_symbol(name);
    ASSERT_TRUE(stream->Write(describe));
    grpc::reflection::v1alpha::ServerReflectionResponse described;
    ASSERT_TRUE(stream->Read(&described));
    ASSERT_FALSE(described.has_error_response())
        << name << ": " << described.error_response().error_message();
    for (const std::string& bytes : described.file_descriptor_response().file_descriptor_proto()) {
      google::protobuf::FileDescriptorProto file;
      ASSERT_TRUE(file.ParseFromString(bytes));
      if (added_files.insert(file.name()).second) database.Add(file);
    }
  }
  stream->WritesDone();
  google::protobuf::DescriptorPool pool(&database);
  for (const std::string& name : names) {
    const google::protobuf::ServiceDescriptor* service = pool.FindServiceByName(name);
    ASSERT_NE(service, nullptr) << "cannot describe " << name;
    EXPECT_GT(service->method_count(), 0) << name;
  }
  const auto* health = pool.FindServiceByName("grpc.health.v1.Health");
  ASSERT_NE(health, nullptr);
  EXPECT_NE(health->FindMethodByName("Check"), nullptr);
}

// Lists the services over reflection, without a token: OK, or why not.
grpc::StatusCode ListByReflection(const RunningServer& server) {
  auto stub = grpc::reflection::v1alpha::ServerReflection::NewStub(
      grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  context.set_deadline(absl::ToChronoTime(absl::Now() + absl::Seconds(10)));
  auto stream = stub->ServerReflectionInfo(&context);
  grpc::reflection::v1alpha::ServerReflectionRequest list;
  list.set_list_services("*");
  stream->Write(list);
  grpc::reflection::v1alpha::ServerReflectionResponse listed;
  const bool answered = stream->Read(&listed);
  stream->WritesDone();
  const grpc::StatusCode code = stream->Finish().error_code();
  return answered ? grpc::StatusCode::OK : code;
}

std::string TokensFile() {
  const std::string path = ::testing::TempDir() + "/runtime-tokens";
  std::ofstream(path) << "tablet:a-long-enough-test-token-0123456789\n";
  return path;
}

grpc::Status CallEchoWithToken(losae::testing::Echo::Stub& stub, const std::string& token) {
  grpc::ClientContext context;
  context.set_deadline(absl::ToChronoTime(absl::Now() + absl::Seconds(5)));
  context.AddMetadata("authorization", "Bearer " + token);
  losae::testing::EchoRequest request;
  request.set_text("hi");
  losae::testing::EchoResponse response;
  return stub.Echo(&context, request, &response);
}

TEST(RuntimeIntegrationTest, WithTokensReflectionIsClosedUnlessAllowed) {
  RunningServer closed = StartServer({"--auth_tokens_file=" + TokensFile()});
  EXPECT_EQ(ListByReflection(closed), grpc::StatusCode::UNIMPLEMENTED);
  RunningServer open =
      StartServer({"--auth_tokens_file=" + TokensFile(), "--reflection_without_token"});
  EXPECT_EQ(ListByReflection(open), grpc::StatusCode::OK);
}

TEST(RuntimeIntegrationTest, FailedAuthenticationsAreThrottledPerHost) {
  RunningServer server = StartServer({"--auth_tokens_file=" + TokensFile(),
                                      "--auth_failure_burst=3", "--auth_failures_per_second=1"});
  auto echo = EchoStub(server);
  const std::string right = "a-long-enough-test-token-0123456789";
  const std::string unused = "another-long-enough-token-9876543210";
  for (int i = 0; i < 3; ++i) {
    const grpc::Status wrong = CallEchoWithToken(*echo, "guess-" + std::to_string(i));
    EXPECT_EQ(wrong.error_code(), grpc::StatusCode::UNAUTHENTICATED);
    std::optional<google::rpc::ErrorInfo> why =
        losae::testing::DetailOf<google::rpc::ErrorInfo>(wrong);
    EXPECT_EQ(why.has_value() ? why->reason() : "", "TOKEN_INVALID");
  }
  // Over the burst: refused before the token is looked at, a right one not seen before too (it
  // reads as one more guess), for a while.
  const grpc::Status throttled = CallEchoWithToken(*echo, "guess-3");
  EXPECT_EQ(throttled.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_THAT(throttled.error_message(), HasSubstr("failed authentications"));
  // What a client acts on: the reason, and when to come back (a token a second: about 1 s).
  std::optional<google::rpc::ErrorInfo> why =
      losae::testing::DetailOf<google::rpc::ErrorInfo>(throttled);
  ASSERT_TRUE(why.has_value());
  EXPECT_EQ(why->reason(), "AUTH_THROTTLED");
  std::optional<google::rpc::RetryInfo> retry =
      losae::testing::DetailOf<google::rpc::RetryInfo>(throttled);
  ASSERT_TRUE(retry.has_value());
  EXPECT_GE(retry->retry_delay().seconds(), 1);
  EXPECT_LE(retry->retry_delay().seconds(), 2);
  EXPECT_EQ(CallEchoWithToken(*echo, right).error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_EQ(CallEchoWithToken(*echo, unused).error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  absl::SleepFor(absl::Milliseconds(1500));
  EXPECT_TRUE(CallEchoWithToken(*echo, right).ok());
}

// Over its rate a client is told when to come back (RetryInfo), and why (ErrorInfo RATE_LIMITED).
TEST(RuntimeIntegrationTest, ARateLimitedCallSaysWhenToRetry) {
  RunningServer server = StartServer({"--auth_tokens_file=" + TokensFile(), "--rate_limit=true",
                                      "--rate_limit_rps=2", "--rate_limit_burst=2"});
  auto echo = EchoStub(server);
  const std::string right = "a-long-enough-test-token-0123456789";
  grpc::Status limited;
  for (int i = 0; i < 4 && limited.ok(); ++i) limited = CallEchoWithToken(*echo, right);
  ASSERT_EQ(limited.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << limited.error_message();
  std::optional<google::rpc::ErrorInfo> why =
      losae::testing::DetailOf<google::rpc::ErrorInfo>(limited);
  ASSERT_TRUE(why.has_value());
  EXPECT_EQ(why->reason(), "RATE_LIMITED");
  EXPECT_EQ(why->metadata().at("client"), "tablet");
  std::optional<google::rpc::RetryInfo> retry =
      losae::testing::DetailOf<google::rpc::RetryInfo>(limited);
  ASSERT_TRUE(retry.has_value());
  const double delay_s = retry->retry_delay().seconds() + retry->retry_delay().nanos() * 1e-9;
  EXPECT_GT(delay_s, 0);
  EXPECT_LE(delay_s, 0.5);  // a token every half second
  absl::SleepFor(absl::Seconds(delay_s) + absl::Milliseconds(50));
  EXPECT_TRUE(CallEchoWithToken(*echo, right).ok());
}

// Behind one NAT the farm is one host: a neighbour sending wrong tokens at 10/s does not lock out
// the tablet, whose token authenticated before.
TEST(RuntimeIntegrationTest, AClientKeepsItsCallsWhileAnotherOnItsHostSendsWrongTokens) {
  RunningServer server = StartServer({"--auth_tokens_file=" + TokensFile(), "--rate_limit=false"});
  auto echo = EchoStub(server);
  const std::string right = "a-long-enough-test-token-0123456789";
  ASSERT_TRUE(CallEchoWithToken(*echo, right).ok());
  std::atomic<bool> done{false};
  std::atomic<int> wrong_sent{0}, wrong_throttled{0};
  std::thread attacker([&] {
    auto attacker_echo = EchoStub(server);
    for (int i = 0; !done.load(); ++i) {
      if (CallEchoWithToken(*attacker_echo, "guess-" + std::to_string(i)).error_code() ==
          grpc::StatusCode::RESOURCE_EXHAUSTED)
        ++wrong_throttled;
      ++wrong_sent;
      absl::SleepFor(absl::Milliseconds(100));  // 10 a second
    }
  });
  int ok = 0;
  constexpr int kCalls = 40;
  for (int i = 0; i < kCalls; ++i) {
    if (CallEchoWithToken(*echo, right).ok()) ++ok;
    absl::SleepFor(absl::Milliseconds(100));
  }
  done = true;
  attacker.join();
  std::printf("tablet: %d of %d calls served; neighbour: %d wrong tokens, %d refused unchecked\n",
              ok, kCalls, wrong_sent.load(), wrong_throttled.load());
  EXPECT_GE(wrong_sent.load(), 20);
  EXPECT_GE(ok, kCalls * 95 / 100) << ok << " of " << kCalls;
  // The attacker is held to the failure rate: after its burst, most of its guesses are refused
  // unchecked.
  EXPECT_GE(wrong_throttled.load(), wrong_sent.load() / 2)
      << wrong_throttled.load() << " of " << wrong_sent.load();
}

TEST(RuntimeIntegrationTest, ReflectionCanBeTurnedOff) {
  RunningServer server = StartServer({"--reflection=false"});
  EXPECT_EQ(ListByReflection(server), grpc::StatusCode::UNIMPLEMENTED);
  // The service itself and its health check are unaffected.
  auto echo = EchoStub(server);
  EXPECT_TRUE(CallEcho(*echo, "hi").ok());
  EXPECT_EQ(Probe(server), 0);
}

TEST(RuntimeIntegrationTest, MetricsCountCallsByCodeAndPassPromtool) {
  RunningServer server = StartServer();
  auto stub = EchoStub(server);
  ASSERT_TRUE(CallEcho(*stub, "hello").ok());
  grpc::Status invalid = CallEcho(*stub, "");
  EXPECT_EQ(invalid.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(invalid.error_message(), HasSubstr("text must not be empty"));

  absl::StatusOr<std::string> metrics =
      testing::HttpGet(absl::StrCat("http://127.0.0.1:", server.metrics_port, "/metrics"));
  ASSERT_TRUE(metrics.ok()) << metrics.status();
  EXPECT_THAT(*metrics, HasSubstr("grpc_server_handled_total{grpc_code=\"OK\",grpc_method=\"Echo\","
                                  "grpc_service=\"losae.testing.Echo\",grpc_type=\"unary\"} 1"));
  EXPECT_THAT(*metrics,
              HasSubstr("grpc_server_handled_total{grpc_code=\"InvalidArgument\",grpc_method="
                        "\"Echo\",grpc_service=\"losae.testing.Echo\",grpc_type=\"unary\"} 1"));
  EXPECT_THAT(*metrics, HasSubstr("grpc_server_started_total{grpc_method=\"Echo\","
                                  "grpc_service=\"losae.testing.Echo\",grpc_type=\"unary\"} 2"));
  EXPECT_THAT(*metrics, HasSubstr("grpc_server_handling_seconds_bucket{grpc_method=\"Echo\","
                                  "grpc_service=\"losae.testing.Echo\",grpc_type=\"unary\","
                                  "le=\"600\"} 2"));
  // Codes never returned are there from the start at 0, for every method: the first burst of
  // them is an increase an alert sees.
  EXPECT_THAT(*metrics,
              HasSubstr("grpc_server_handled_total{grpc_code=\"ResourceExhausted\",grpc_method="
                        "\"Echo\",grpc_service=\"losae.testing.Echo\",grpc_type=\"unary\"} 0"));
  EXPECT_THAT(*metrics,
              HasSubstr("grpc_server_handled_total{grpc_code=\"Unavailable\",grpc_method="
                        "\"Count\",grpc_service=\"losae.testing.Echo\",grpc_type=\"server_stream\"} 0"));
  EXPECT_THAT(*metrics, HasSubstr("process_resident_memory_bytes"));
  EXPECT_THAT(*metrics, HasSubstr("losae_build_info{"));

  const std::string path = absl::StrCat(::testing::TempDir(), "/metrics.txt");
  std::ofstream(path) << *metrics;
  testing::CommandResult check =
      testing::RunCommand({"/bin/sh", "-c", absl::StrCat("promtool check metrics < ", path)});
  EXPECT_EQ(check.exit_code, 0) << check.output;
}

TEST(RuntimeIntegrationTest, SigtermLetsInFlightCallsFinishAndExitsZero) {
  RunningServer server = StartServer({"--shutdown_grace=5s"});
  auto stub = EchoStub(server);
  grpc::ClientContext context;
  context.set_deadline(absl::ToChronoTime(absl::Now() + absl::Seconds(20)));
  losae::testing::CountRequest request;
  request.set_count(10);
  request.set_interval_ms(100);
  auto reader = stub->Count(&context, request);
  losae::testing::CountResponse value;
  ASSERT_TRUE(reader->Read(&value));  // the call is in flight

  const absl::Time signalled = absl::Now();
  server.process.Signal(SIGTERM);
  int received = 1;
  while (reader->Read(&value)) ++received;
  EXPECT_TRUE(reader->Finish().ok());
  EXPECT_EQ(received, 10);

  std::optional<int> code = server.process.WaitExit(absl::Seconds(8));
  ASSERT_TRUE(code.has_value()) << "still running 8 s after SIGTERM";
  EXPECT_EQ(*code, 0) << server.process.Output();
  EXPECT_LT(absl::Now() - signalled, testing::Bound(absl::Seconds(7)));
  EXPECT_THAT(server.process.Output(), HasSubstr("\"msg\":\"shutting down\""));
  EXPECT_NE(Probe(server), 0);
}

TEST(RuntimeIntegrationTest, SigtermCancelsCallsThatOutliveTheGrace) {
  RunningServer server = StartServer({"--shutdown_grace=500ms"});
  auto stub = EchoStub(server);
  grpc::ClientContext context;
  context.set_deadline(absl::ToChronoTime(absl::Now() + absl::Seconds(30)));
  losae::testing::CountRequest request;
  request.set_count(1000);
  request.set_interval_ms(50);
  auto reader = stub->Count(&context, request);
  losae::testing::CountResponse value;
  ASSERT_TRUE(reader->Read(&value));

  const absl::Time signalled = absl::Now();
  server.process.Signal(SIGTERM);
  while (reader->Read(&value)) {
  }
  EXPECT_FALSE(reader->Finish().ok());
  std::optional<int> code = server.process.WaitExit(absl::Seconds(5));
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 0);
  EXPECT_LT(absl::Now() - signalled, testing::Bound(absl::Seconds(4)));
}

TEST(RuntimeIntegrationTest, InvalidFlagsExitWithUsageError) {
  testing::CommandResult bad = testing::RunCommand({LOSAE_RUNTIME_TEST_SERVER, "--port=abc"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.output, HasSubstr("--port"));
  testing::CommandResult help = testing::RunCommand({LOSAE_RUNTIME_TEST_SERVER, "--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_THAT(help.output, HasSubstr("LOSAE_METRICS_PORT"));
  testing::CommandResult range = testing::RunCommand({LOSAE_RUNTIME_TEST_SERVER, "--port=70000"});
  EXPECT_EQ(range.exit_code, 2);
  EXPECT_THAT(range.output, HasSubstr("outside 0..65535"));
}

}  // namespace
}  // namespace losae
