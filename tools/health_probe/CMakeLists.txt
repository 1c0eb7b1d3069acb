losae_executable(NAME losae-health-probe SOURCES main.cc
                 DEPS losae::config losae::channel losae::proto gRPC::grpc++ absl::strings absl::time)
