# Mapping between absl::Status and grpc::Status: the one place where codes are converted.
losae_library(NAME grpc_status SOURCES grpc_status.cc DEPS absl::status gRPC::grpc++)

losae_library(NAME metrics SOURCES metrics.cc process_collector.cc
              DEPS losae::logging prometheus-cpp::core prometheus-cpp::pull gRPC::grpc++
                   absl::status absl::statusor absl::strings absl::time)
target_compile_definitions(losae_metrics PRIVATE
  LOSAE_VERSION="${PROJECT_VERSION}" LOSAE_GIT_COMMIT="${LOSAE_GIT_COMMIT}")

losae_library(NAME runtime SOURCES server.cc server_options.cc
              DEPS losae::config losae::logging losae::metrics losae::grpc_status losae::proto
                   gRPC::grpc++ absl::status absl::statusor absl::strings absl::time
              PRIVATE_DEPS gRPC::grpc++_reflection)
