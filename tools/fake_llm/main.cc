// losae-fake-llm: an OpenAI-compatible test server (/v1/chat/completions, /v1/embeddings) whose
// answers are well-formed, deterministic and sensible — log-probabilities derived from the offline
// scorer — with injectable faults: latency, 429 with Retry-After, 500, 401, hangs, truncated JSON,
// missing or empty logprobs, a confident refusal ("refuse"). It answers the paper's per-object
// prompts and the numbered choice prompts (with top_logprobs, at most 20, as OpenAI). Integration
// tests and the benchmark use it; a user can run it to try the LLM path without a key.
//
// Control (JSON): POST /control {"latency_ms", "fault", "fault_count", "retry_after"};
// GET /stats → request counts; POST /reset clears the counts and faults.
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "civetweb.h"
#include "common/config/flags.h"
#include "common/logging/log.h"
#include "nlohmann/json.hpp"
#include "services/reasoning/core/embeddings.h"
#include "services/reasoning/core/label_text.h"
#include "services/reasoning/core/offline_scorer.h"

namespace {

using Json = nlohmann::json;

std::atomic<bool> stopping{false};

struct Faults {
  int latency_ms = 0;
  // none | 429 | 500 | 401 | hang | truncated | no_logprobs | empty_logprobs
  std::string fault = "none";
  // How many requests get the fault (-1: all).
  int fault_count = -1;
  std::string retry_after = "1";
  int hang_ms = 60000;
};

struct State {
  std::mutex mu;
  Faults faults;
  long requests = 0;
  long chat_requests = 0;
  long embeddings_requests = 0;
  long faulted = 0;
  losae::reasoning::OfflineScorer* scorer = nullptr;
};

std::string ReadBody(mg_connection* conn) {
  const mg_request_info* info = mg_get_request_info(conn);
  std::string body;
  if (info->content_length > 0 && info->content_length < (64 << 20)) {
    body.resize(static_cast<size_t>(info->content_length));
    const int n = mg_read(conn, body.data(), body.size());
    body.resize(n > 0 ? static_cast<size_t>(n) : 0);
  } else {
    char chunk[4096];
    int n;
    while ((n = mg_read(conn, chunk, sizeof(chunk))) > 0 && body.size() < (64u << 20)) {
      body.append(chunk, static_cast<size_t>(n));
    }
  }
  return body;
}

int Reply(mg_connection* conn, int status, const std::string& body,
          const std::string& extra_headers = "") {
  const char* reason = status == 200   ? "OK"
                       : status == 400 ? "Bad Request"
                       : status == 401 ? "Unauthorized"
                       : status == 404 ? "Not Found"
                       : status == 429 ? "Too Many Requests"
                                       : "Internal Server Error";
  mg_printf(conn,
            "HTTP/1.1 %d %s\r\nContent-Type: application/json\r\nContent-Length: %zu\r\n%s"
            "Connection: close\r\n\r\n",
            status, reason, body.size(), extra_headers.c_str());
  mg_write(conn, body.data(), body.size());
  return status;
}

int ErrorReply(mg_connection* conn, int status, const std::string& message,
               const std::string& extra_headers = "") {
  return Reply(conn, status, Json{{"error", {{"message", message}, {"type", "fake"}}}}.dump(),
               extra_headers);
}

// Takes the fault for this request, if any (and counts it down).
std::string TakeFault(State& state, Faults* now) {
  std::lock_guard<std::mutex> lock(state.mu);
  ++state.requests;
  *now = state.faults;
  if (state.faults.fault == "none" || state.faults.fault_count == 0) return "none";
  if (state.faults.fault_count > 0) --state.faults.fault_count;
  ++state.faulted;
  return now->fault;
}

// The quoted strings of a prompt, JSON-decoded, in order.
std::vector<std::string> QuotedStrings(const std::string& text) {
  std::vector<std::string> out;
  for (size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '"') continue;
    size_t j = i + 1;
    while (j < text.size() && text[j] != '"') j += text[j] == '\\' ? 2 : 1;
    if (j >= text.size()) break;
    Json decoded = Json::parse(text.substr(i, j - i + 1), nullptr, false);
    if (decoded.is_string()) out.push_back(decoded.get<std::string>());
    i = j;
  }
  return out;
}

int Chat(mg_connection* conn, State& state) {
  const std::string body = ReadBody(conn);
  Faults faults;
  const std::string fault = TakeFault(state, &faults);
  {
    std::lock_guard<std::mutex> lock(state.mu);
    ++state.chat_requests;
  }
  if (faults.latency_ms > 0)
    std::this_thread::sleep_for(std::chrono::milliseconds(faults.latency_ms));
  if (fault == "hang") {
    for (int waited = 0; waited < faults.hang_ms && !stopping; waited += 50) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return ErrorReply(conn, 500, "hung request released");
  }
  if (fault == "429") {
    return ErrorReply(conn, 429, "rate limited (fake)",
                      absl::StrCat("Retry-After: ", faults.retry_after, "\r\n"));
  }
  if (fault == "500") return ErrorReply(conn, 500, "internal error (fake)");
  if (fault == "401") {
    // As OpenAI does, the message quotes the key it got: clients must not pass it on.
    const char* auth = mg_get_header(conn, "Authorization");
    return ErrorReply(
        conn, 401, absl::StrCat("Incorrect API key provided: ", auth == nullptr ? "(none)" : auth));
  }

  Json request = Json::parse(body, nullptr, false);
  if (request.is_discarded() || !request.contains("messages") || !request["messages"].is_array()) {
    return ErrorReply(conn, 400, "expected a JSON body with messages");
  }
  if (request.contains("top_logprobs") &&
      (!request["top_logprobs"].is_number_integer() || request["top_logprobs"].get<int>() < 0 ||
       request["top_logprobs"].get<int>() > 20)) {
    return ErrorReply(conn, 400, "top_logprobs must be an integer within 0..20");
  }
  std::string system, user;
  for (const Json& m : request["messages"]) {
    if (!m.is_object() || !m.contains("content") || !m["content"].is_string()) continue;
    (m.value("role", "") == "system" ? system : user) = m["content"].get<std::string>();
  }
  const std::vector<std::string> quoted = QuotedStrings(user);
  const bool room = system.find("probability") != std::string::npos;
  std::string answer;
  double mean_logprob = -1;
  Json content;  // the answer's tokens; built from its words unless a branch sets them
  const bool numbered = user.find("\n1. ") != std::string::npos && quoted.size() >= 2;
  if (fault == "refuse") {
    // A confident refusal, as models give: it must not count as agreement.
    answer = "I cannot determine that.";
    mean_logprob = -0.01;
  } else if (numbered) {
    // "I see the following:\n1. \"a\"\n2. \"b\"\nWhere should I go to find \"t\"? ..." → the
    // option number, its alternatives in top_logprobs: a softmax of semantic relatedness.
    const std::string& target = quoted.back();
    const size_t options = quoted.size() - 1;
    std::vector<double> logits(options);
    for (size_t i = 0; i < options; ++i) {
      logits[i] = state.scorer->Relatedness(target, quoted[i]) / 0.2;
    }
    const double top = *std::max_element(logits.begin(), logits.end());
    double z = 0;
    for (double l : logits) z += std::exp(l - top);
    std::vector<std::pair<double, size_t>> ranked;
    for (size_t i = 0; i < options; ++i) ranked.push_back({logits[i] - top - std::log(z), i});
    std::sort(ranked.rbegin(), ranked.rend());
    const int wanted = std::clamp(request.value("top_logprobs", 0), 0, 20);
    Json alternatives = Json::array();
    for (size_t k = 0; k < ranked.size() && static_cast<int>(k) < wanted; ++k) {
      alternatives.push_back(
          {{"token", std::to_string(ranked[k].second + 1)}, {"logprob", ranked[k].first}});
    }
    answer = std::to_string(ranked[0].second + 1);
    mean_logprob = ranked[0].first;
    content = Json::array(
        {{{"token", answer}, {"logprob", mean_logprob}, {"top_logprobs", alternatives}}});
  } else if (room && quoted.size() >= 2) {
    // "... that {target} is in the area called {room}?"
    const double r = state.scorer->Relatedness(quoted[0], quoted[1]);
    answer = absl::StrFormat("%.2f", std::clamp(0.05 + 0.9 * (r + 0.1), 0.01, 0.99));
    mean_logprob = -0.05;
  } else if (quoted.size() >= 2) {
    // "I see the following: {seen}. Where should I go to find {target}?" → answer the seen object
    // with a confidence that follows semantic relatedness.
    const double r = state.scorer->Relatedness(quoted[1], quoted[0]);
    answer = quoted[0];
    // Relatedness runs from about 0 to 2.8 (offline_scorer.h); the log-probability stays below 0.
    mean_logprob = -4.0 * std::exp(-std::max(r, 0.0));
  } else {
    answer = "I do not know.";
    mean_logprob = -6;
  }
  const std::vector<std::string> words = losae::reasoning::SplitLabel(answer).words;
  const size_t tokens = content.is_null() ? std::max<size_t>(1, words.size()) : content.size();
  for (size_t t = 0; content.size() < tokens; ++t) {
    if (t == 0) content = Json::array();
    Json token = {{"token", t < words.size() ? words[t] : answer},
                  {"logprob", mean_logprob},
                  {"top_logprobs", Json::array()}};
    if (t % 2 == 0) token["bytes"] = Json::array();  // present on some tokens only, as in the wild
    content.push_back(token);
  }
  Json choice = {{"index", 0},
                 {"message", {{"role", "assistant"}, {"content", answer}}},
                 {"finish_reason", "stop"}};
  if (fault == "no_logprobs") {
    choice["logprobs"] = nullptr;
  } else if (fault == "empty_logprobs") {
    choice["logprobs"] = {{"content", Json::array()}};
  } else {
    choice["logprobs"] = {{"content", content}};
  }
  Json response = {{"id", "chatcmpl-fake"},
                   {"object", "chat.completion"},
                   {"model", request.value("model", "fake")},
                   {"choices", Json::array({choice})},
                   {"usage",
                    {{"prompt_tokens", static_cast<int>(user.size() / 4)},
                     {"completion_tokens", static_cast<int>(tokens)},
                     {"total_tokens", static_cast<int>(user.size() / 4 + tokens)}}}};
  std::string text = response.dump();
  if (fault == "truncated") text.resize(text.size() / 2);
  return Reply(conn, 200, text);
}

int Embeddings(mg_connection* conn, State& state) {
  const std::string body = ReadBody(conn);
  Faults faults;
  const std::string fault = TakeFault(state, &faults);
  {
    std::lock_guard<std::mutex> lock(state.mu);
    ++state.embeddings_requests;
  }
  if (faults.latency_ms > 0)
    std::this_thread::sleep_for(std::chrono::milliseconds(faults.latency_ms));
  if (fault == "500" || fault == "hang") return ErrorReply(conn, 500, "internal error (fake)");
  Json request = Json::parse(body, nullptr, false);
  if (request.is_discarded() || !request.contains("input")) {
    return ErrorReply(conn, 400, "expected input");
  }
  Json inputs = request["input"].is_array() ? request["input"] : Json::array({request["input"]});
  Json data = Json::array();
  for (size_t i = 0; i < inputs.size(); ++i) {
    std::vector<float> v = inputs[i].is_string()
                               ? state.scorer->LabelVector(inputs[i].get<std::string>())
                               : std::vector<float>();
    if (v.empty()) v.assign(100, 0.0f);
    data.push_back({{"object", "embedding"}, {"index", i}, {"embedding", v}});
  }
  return Reply(
      conn, 200,
      Json{{"object", "list"}, {"data", data}, {"model", request.value("model", "fake")}}.dump());
}

int Control(mg_connection* conn, void* data) {
  State& state = *static_cast<State*>(data);
  const std::string method = mg_get_request_info(conn)->request_method;
  const std::string uri = mg_get_request_info(conn)->local_uri;
  if (uri == "/stats") {
    std::lock_guard<std::mutex> lock(state.mu);
    return Reply(conn, 200,
                 Json{{"requests", state.requests},
                      {"chat_requests", state.chat_requests},
                      {"embeddings_requests", state.embeddings_requests},
                      {"faulted", state.faulted}}
                     .dump());
  }
  if (uri == "/reset" && method == "POST") {
    ReadBody(conn);
    std::lock_guard<std::mutex> lock(state.mu);
    state.requests = state.chat_requests = state.embeddings_requests = state.faulted = 0;
    state.faults = Faults{};
    return Reply(conn, 200, "{}");
  }
  if (uri == "/control" && method == "POST") {
    Json body = Json::parse(ReadBody(conn), nullptr, false);
    if (body.is_discarded() || !body.is_object()) return ErrorReply(conn, 400, "expected JSON");
    std::lock_guard<std::mutex> lock(state.mu);
    Faults& f = state.faults;
    f.latency_ms = body.value("latency_ms", f.latency_ms);
    f.fault = body.value("fault", f.fault);
    f.fault_count = body.value("fault_count", -1);
    f.retry_after = body.value("retry_after", f.retry_after);
    f.hang_ms = body.value("hang_ms", f.hang_ms);
    return Reply(conn, 200, "{}");
  }
  return ErrorReply(conn, 404, "unknown control endpoint");
}

int ChatHandler(mg_connection* conn, void* data) { return Chat(conn, *static_cast<State*>(data)); }
int EmbeddingsHandler(mg_connection* conn, void* data) {
  return Embeddings(conn, *static_cast<State*>(data));
}

}  // namespace

int main(int argc, char** argv) {
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  int port = 8089;
  std::string bind = "127.0.0.1";
  std::string embeddings_path;
  std::string wordnet_dir = "/usr/share/wordnet";
  Faults initial;
  losae::config::FlagSet flags("losae-fake-llm",
                               "OpenAI-compatible fake LLM with logprobs and fault injection.");
  flags.AddInt("port", &port, "HTTP port (0 = any free port; the chosen one is logged)");
  flags.AddString("bind", &bind, "address to listen on");
  flags.AddString("embeddings", &embeddings_path, "word-vector file (default: the data directory)");
  flags.AddString("wordnet_dir", &wordnet_dir, "WordNet database directory");
  flags.AddInt("latency_ms", &initial.latency_ms, "added latency of every request");
  flags.AddString("fault", &initial.fault,
                  "none | 429 | 500 | 401 | hang | truncated | no_logprobs | empty_logprobs");
  flags.AddInt("fault_count", &initial.fault_count, "requests that get the fault (-1 = all)");
  losae::config::ParseOrExit(flags, argc, argv);
  losae::log::SetServiceName("fake-llm");

  auto scorer = losae::reasoning::OfflineScorer::Load(
      embeddings_path.empty() ? losae::reasoning::DefaultEmbeddingsPath() : embeddings_path,
      wordnet_dir);
  if (!scorer.ok()) {
    losae::log::Error("cannot load the offline scorer", {{"error", scorer.status()}});
    return 1;
  }
  State state;
  state.faults = initial;
  state.scorer = scorer->get();

  const std::string listen = absl::StrCat(bind, ":", port);
  const char* options[] = {"listening_ports",    listen.c_str(), "num_threads", "64",
                           "request_timeout_ms", "300000",       nullptr};
  mg_callbacks callbacks;
  std::memset(&callbacks, 0, sizeof(callbacks));
  mg_context* context = mg_start(&callbacks, &state, options);
  if (context == nullptr) {
    losae::log::Error("cannot listen", {{"address", listen}});
    return 1;
  }
  mg_set_request_handler(context, "/v1/chat/completions", ChatHandler, &state);
  mg_set_request_handler(context, "/v1/embeddings", EmbeddingsHandler, &state);
  mg_set_request_handler(context, "/stats", Control, &state);
  mg_set_request_handler(context, "/reset", Control, &state);
  mg_set_request_handler(context, "/control", Control, &state);
  mg_server_port ports[4];
  const int count = mg_get_server_ports(context, 4, ports);
  losae::log::Info(
      "listening",
      {{"port", count > 0 ? ports[0].port : port},
       {"base_url", absl::StrCat("http://", bind, ":", count > 0 ? ports[0].port : port, "/v1")}});
  int signal_number = 0;
  sigwait(&signals, &signal_number);
  stopping = true;
  mg_stop(context);
  losae::log::Info("stopped");
  return 0;
}
