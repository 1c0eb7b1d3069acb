# The orchestrator's storage engines: SQLite (the default, a file) and PostgreSQL (libpq, a
# server several orchestrators share).
losae_library(NAME store SOURCES database.cc sqlite_database.cc postgres_database.cc
              DEPS absl::status absl::statusor absl::strings absl::time
              PRIVATE_DEPS SQLite::SQLite3 PkgConfig::LIBPQ)
