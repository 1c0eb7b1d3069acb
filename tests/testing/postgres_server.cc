#include "tests/testing/postgres_server.h"

#include <arpa/inet.h>
#include <libpq-fe.h>
#include <netinet/in.h>
#include <pwd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "tests/testing/subprocess.h"

namespace losae::testing {
namespace {

// Debian keeps the server's programs out of PATH, under /usr/lib/postgresql/<version>/bin.
std::string FindBinDir() {
  std::string best;
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator("/usr/lib/postgresql", error)) {
    const std::string bin = entry.path().string() + "/bin";
    if (std::filesystem::exists(bin + "/initdb") && bin > best) best = bin;
  }
  return best;
}

absl::StatusOr<int> FreeLoopbackPort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return absl::InternalError("socket");
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t length = sizeof(address);
  if (bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0 ||
      getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) != 0) {
    close(fd);
    return absl::InternalError("no free loopback port");
  }
  close(fd);
  return ntohs(address.sin_port);
}

}  // namespace

absl::StatusOr<std::unique_ptr<PostgresServer>> PostgresServer::Start() {
  const std::string bin_dir = FindBinDir();
  if (bin_dir.empty()) {
    return absl::FailedPreconditionError(
        "no PostgreSQL server under /usr/lib/postgresql (tools/setup-deps.sh installs Debian's "
        "postgresql)");
  }
  char pattern[] = "/tmp/losae-pg-XXXXXX";
  if (mkdtemp(pattern) == nullptr) return absl::InternalError("mkdtemp");
  const std::string data_dir = pattern;
  const bool as_postgres_user = geteuid() == 0;
  if (as_postgres_user) {
    const passwd* postgres = getpwnam("postgres");
    if (postgres == nullptr) {
      return absl::FailedPreconditionError("running as root and there is no postgres user");
    }
    if (chown(data_dir.c_str(), postgres->pw_uid, postgres->pw_gid) != 0) {
      return absl::InternalError(absl::StrCat("chown ", data_dir));
    }
  }
  absl::StatusOr<int> port = FreeLoopbackPort();
  if (!port.ok()) return port.status();
  std::unique_ptr<PostgresServer> server(
      new PostgresServer(bin_dir, data_dir, *port, as_postgres_user));
  std::vector<std::string> initdb = {
      "/usr/bin/env",     "-C",       "/tmp",  bin_dir + "/initdb", "-D",
      data_dir + "/data", "-U",       "losae", "--auth=trust",      "--encoding=UTF8",
      "--no-locale",      "--no-sync"};
  if (as_postgres_user)
    initdb.insert(initdb.begin(), {"/usr/sbin/runuser", "-u", "postgres", "--"});
  CommandResult made = RunCommand(initdb, absl::Seconds(60));
  if (made.exit_code != 0) {
    return absl::InternalError(absl::StrCat("initdb failed: ", made.output));
  }
  if (absl::Status started = server->StartAgain(); !started.ok()) return started;
  return server;
}

absl::Status PostgresServer::PgCtl(const std::string& action) {
  std::vector<std::string> argv = {
      "/usr/bin/env",
      "-C",
      "/tmp",
      bin_dir_ + "/pg_ctl",
      "-D",
      data_dir_ + "/data",
      "-l",
      data_dir_ + "/server.log",
      "-w",
      "-t",
      "60",
      "-m",
      "fast",
      "-o",
      absl::StrCat("-p ", port_, " -c listen_addresses=127.0.0.1 -k ", data_dir_,
                   " -c fsync=off -c full_page_writes=off -c synchronous_commit=off"),
      action};
  if (as_postgres_user_) argv.insert(argv.begin(), {"/usr/sbin/runuser", "-u", "postgres", "--"});
  CommandResult result = RunCommand(argv, absl::Seconds(90));
  if (result.exit_code != 0) {
    return absl::InternalError(absl::StrCat("pg_ctl ", action, " failed: ", result.output));
  }
  return absl::OkStatus();
}

absl::Status PostgresServer::Stop() {
  absl::Status s = PgCtl("stop");
  if (s.ok()) running_ = false;
  return s;
}

absl::Status PostgresServer::StartAgain() {
  absl::Status s = PgCtl("start");
  if (s.ok()) running_ = true;
  return s;
}

PostgresServer::~PostgresServer() {
  if (running_) (void)Stop();
  std::error_code error;
  std::filesystem::remove_all(data_dir_, error);
}

std::string PostgresServer::Uri(const std::string& database) const {
  return absl::StrCat("postgresql://losae@127.0.0.1:", port_, "/", database);
}

absl::StatusOr<std::string> PostgresServer::CreateDatabase(const std::string& name) {
  PGconn* conn = PQconnectdb(Uri("postgres").c_str());
  if (PQstatus(conn) != CONNECTION_OK) {
    const std::string message = PQerrorMessage(conn);
    PQfinish(conn);
    return absl::UnavailableError(absl::StrCat("test server: ", message));
  }
  PGresult* result = PQexec(conn, absl::StrCat("CREATE DATABASE \"", name, "\"").c_str());
  const bool ok = PQresultStatus(result) == PGRES_COMMAND_OK;
  const std::string message = PQresultErrorMessage(result);
  PQclear(result);
  PQfinish(conn);
  if (!ok) return absl::InternalError(absl::StrCat("CREATE DATABASE ", name, ": ", message));
  return Uri(name);
}

}  // namespace losae::testing
