losae_executable(NAME losae-health-probe INSTALL SOURCES main.cc
                 DEPS losae::config losae::channel losae::proto gRPC::grpc++ absl::strings absl::time)
