// A real PostgreSQL server for tests: Debian's initdb into a temporary folder and pg_ctl on a
// free loopback port (as the postgres user when the tests run as root, which initdb refuses),
// with trust authentication for the user "losae". Stopped and removed when destroyed.
#ifndef LOSAE_TESTS_TESTING_POSTGRES_SERVER_H_
#define LOSAE_TESTS_TESTING_POSTGRES_SERVER_H_

#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace losae::testing {

class PostgresServer {
 public:
  static absl::StatusOr<std::unique_ptr<PostgresServer>> Start();
  ~PostgresServer();

  int port() const { return port_; }
  // postgresql://losae@127.0.0.1:PORT/DATABASE
  std::string Uri(const std::string& database) const;
  // A new, empty database; its URI.
  absl::StatusOr<std::string> CreateDatabase(const std::string& name);

  // The server stopped (fast shutdown: connections are cut) and started again on the same port.
  absl::Status Stop();
  absl::Status StartAgain();

 private:
  PostgresServer(std::string bin_dir, std::string data_dir, int port, bool as_postgres_user)
      : bin_dir_(std::move(bin_dir)),
        data_dir_(std::move(data_dir)),
        port_(port),
        as_postgres_user_(as_postgres_user) {}
  absl::Status PgCtl(const std::string& action);

  std::string bin_dir_;
  std::string data_dir_;
  int port_;
  bool as_postgres_user_;
  bool running_ = false;
};

}  // namespace losae::testing

#endif  // LOSAE_TESTS_TESTING_POSTGRES_SERVER_H_
