losae_library(NAME sqlite SOURCES database.cc DEPS absl::status absl::statusor absl::strings
              PRIVATE_DEPS SQLite::SQLite3)
