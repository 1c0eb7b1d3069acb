# Mapping between absl::Status and grpc::Status: the one place where codes are converted.
losae_library(NAME grpc_status SOURCES grpc_status.cc DEPS absl::status absl::time gRPC::grpc++
              PRIVATE_DEPS losae::proto absl::strings)

losae_library(NAME metrics SOURCES metrics.cc process_collector.cc
              DEPS losae::logging prometheus-cpp::core prometheus-cpp::pull gRPC::grpc++
                   absl::status absl::statusor absl::strings absl::time)
target_compile_definitions(losae_metrics PRIVATE
  LOSAE_VERSION="${PROJECT_VERSION}" LOSAE_GIT_COMMIT="${LOSAE_GIT_COMMIT}")

losae_library(NAME runtime SOURCES server.cc server_options.cc
              DEPS losae::config losae::logging losae::metrics losae::grpc_status losae::proto
                   gRPC::grpc++ absl::status absl::statusor absl::strings absl::time
              PRIVATE_DEPS gRPC::grpc++_reflection)

# Client side of the same: plaintext, TLS or mutual TLS, and the orchestrator's bearer token.
losae_library(NAME channel SOURCES channel.cc
              DEPS losae::config gRPC::grpc++ absl::status absl::statusor absl::strings)

# Bearer tokens and per-client rate limits in front of an API.
losae_library(NAME access_gate SOURCES access_gate.cc
              DEPS losae::config losae::security absl::statusor
              PRIVATE_DEPS losae::grpc_status losae::logging losae::metrics gRPC::grpc++ prometheus-cpp::core absl::strings
                           absl::time)
