# Helpers for tests that run real processes: child processes with captured output, HTTP scrapes,
# a PostgreSQL server.
losae_library(NAME test_support SOURCES subprocess.cc http_get.cc postgres_server.cc
              DEPS absl::status absl::statusor absl::strings absl::time CURL::libcurl
                   nlohmann_json::nlohmann_json PkgConfig::LIBPQ)
