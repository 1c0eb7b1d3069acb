#include "services/reasoning/core/openai_scorer.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <map>
#include <optional>
#include <thread>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "absl/strings/strip.h"
#include "common/hashing/fnv1a.h"
#include "nlohmann/json.hpp"
#include "services/reasoning/core/embeddings.h"
#include "services/reasoning/core/label_text.h"

namespace losae::reasoning {
namespace {

using Json = nlohmann::json;

// A floor for token log-probabilities: vLLM's -9999 sentinel and the like stay finite.
constexpr double kMinTokenLogprob = -100;

std::string Quote(absl::string_view label) {
  return Json(std::string(label)).dump(-1, ' ', false, Json::error_handler_t::replace);
}

}  // namespace

absl::Status OpenAiConfig::Validate() const {
  if (base_url.empty()) return absl::InvalidArgumentError("llm_base_url must be set");
  if (model.empty()) return absl::InvalidArgumentError("llm_model must be set");
  if (user_template.find("{seen}") == std::string::npos ||
      user_template.find("{target}") == std::string::npos) {
    return absl::InvalidArgumentError("the user prompt template needs {seen} and {target}");
  }
  if (room_template.find("{room}") == std::string::npos ||
      room_template.find("{target}") == std::string::npos) {
    return absl::InvalidArgumentError("the room prompt template needs {room} and {target}");
  }
  if (prompt_mode != "choice" && prompt_mode != "per_object") {
    return absl::InvalidArgumentError(
        absl::StrCat("llm_prompt_mode must be choice or per_object, got \"", prompt_mode, "\""));
  }
  if (choice_template.find("{options}") == std::string::npos ||
      choice_template.find("{target}") == std::string::npos) {
    return absl::InvalidArgumentError("the choice prompt template needs {options} and {target}");
  }
  if (choice_batch_size < 2 || choice_batch_size > 19) {
    return absl::InvalidArgumentError("llm_choice_batch_size must be within 2..19");
  }
  if (max_tokens < 1 || max_tokens > 4096) {
    return absl::InvalidArgumentError("llm_max_tokens must be within 1..4096");
  }
  if (max_in_flight < 1 || max_in_flight > 256) {
    return absl::InvalidArgumentError("llm_max_in_flight must be within 1..256");
  }
  return absl::OkStatus();
}

std::string OpenAiConfig::TemplateHash() const {
  // Over the prompts and generation settings: stable across builds and machines.
  std::vector<std::string> parts = {system_prompt,
                                    user_template,
                                    room_system_prompt,
                                    room_template,
                                    std::to_string(max_tokens),
                                    std::to_string(seed)};
  // The per-object mode keeps the hash it always had, so its cached answers stay valid.
  if (prompt_mode != "per_object") {
    parts.insert(parts.end(), {prompt_mode, choice_system_prompt, choice_template,
                               std::to_string(choice_batch_size)});
  }
  const uint64_t hash = hashing::Fnv1aParts(parts);
  char text[17];
  std::snprintf(text, sizeof(text), "%016llx", static_cast<unsigned long long>(hash));
  return text;
}

namespace {

// A Chat Completions body, its first choice and that choice's text.
struct ChatReply {
  Json root;
  std::string content;
  const Json& choice() const { return root["choices"][0]; }
  int Usage(const char* field) const {
    if (!root.contains("usage") || !root["usage"].is_object()) return 0;
    const Json& usage = root["usage"];
    return usage.contains(field) && usage[field].is_number_integer() ? usage[field].get<int>() : 0;
  }
};

absl::StatusOr<ChatReply> ParseReply(absl::string_view body) {
  ChatReply reply;
  reply.root = Json::parse(body.begin(), body.end(), nullptr, false);
  const Json& root = reply.root;
  if (root.is_discarded()) {
    return absl::InvalidArgumentError(
        absl::StrCat("malformed JSON from the LLM endpoint (", body.size(), " bytes)"));
  }
  if (!root.is_object() || !root.contains("choices") || !root["choices"].is_array() ||
      root["choices"].empty() || !root["choices"][0].is_object()) {
    return absl::InvalidArgumentError("LLM response has no choices");
  }
  const Json& choice = root["choices"][0];
  if (choice.contains("message") && choice["message"].is_object() &&
      choice["message"].contains("content") && choice["message"]["content"].is_string()) {
    reply.content = choice["message"]["content"].get<std::string>();
  }
  return reply;
}

}  // namespace

absl::StatusOr<ChatAnswer> ParseChatResponse(absl::string_view body) {
  absl::StatusOr<ChatReply> reply = ParseReply(body);
  if (!reply.ok()) return reply.status();
  const Json& choice = reply->choice();
  ChatAnswer answer;
  answer.answer = reply->content;
  if (!choice.contains("logprobs") || !choice["logprobs"].is_object() ||
      !choice["logprobs"].contains("content") || !choice["logprobs"]["content"].is_array()) {
    return absl::InvalidArgumentError(
        "LLM response has no logprobs (is logprobs supported by this endpoint and model?)");
  }
  const Json& tokens = choice["logprobs"]["content"];
  if (tokens.empty()) return absl::InvalidArgumentError("LLM response has an empty logprobs list");
  double sum = 0;
  for (const Json& token : tokens) {
    if (!token.is_object() || !token.contains("logprob") || !token["logprob"].is_number()) {
      return absl::InvalidArgumentError("LLM response has a token without a numeric logprob");
    }
    const double logprob = token["logprob"].get<double>();
    if (!std::isfinite(logprob) || logprob > 1e-9) {
      return absl::InvalidArgumentError("LLM response has a logprob that is not <= 0");
    }
    // vLLM reports -9999 for a probability that underflowed: a token as good as impossible.
    sum += std::max(logprob, kMinTokenLogprob);
  }
  answer.token_count = static_cast<int>(tokens.size());
  answer.mean_logprob = sum / static_cast<double>(tokens.size());  // eq. 1
  answer.prompt_tokens = reply->Usage("prompt_tokens");
  return answer;
}

namespace {

// The option number a token or answer text stands for: its first run of digits, when nothing
// but white space, punctuation or an "option"/"#" prefix comes before it.
std::optional<int> OptionNumber(absl::string_view text) {
  size_t i = 0;
  while (i < text.size() && !absl::ascii_isdigit(static_cast<unsigned char>(text[i]))) {
    if (absl::ascii_isalpha(static_cast<unsigned char>(text[i]))) {
      // "Option 3" is an answer; "I cannot tell" is not.
      if (!absl::StartsWithIgnoreCase(text.substr(i), "option")) return std::nullopt;
      i += 6;
      continue;
    }
    ++i;
  }
  int value = 0;
  size_t end = i;
  while (end < text.size() && absl::ascii_isdigit(static_cast<unsigned char>(text[end])) &&
         end - i < 4) {
    value = value * 10 + (text[end] - '0');
    ++end;
  }
  if (end == i) return std::nullopt;
  return value;
}

}  // namespace

absl::StatusOr<ChoiceAnswer> ParseChoiceResponse(absl::string_view body, int options) {
  absl::StatusOr<ChatReply> reply = ParseReply(body);
  if (!reply.ok()) return reply.status();
  const Json& choice = reply->choice();
  const std::string& content = reply->content;
  ChoiceAnswer answer;
  const std::optional<int> chosen = OptionNumber(content);
  if (!chosen.has_value() || *chosen < 1 || *chosen > options) {
    std::string quoted = content.substr(0, 80);
    return absl::InvalidArgumentError(
        absl::StrCat("the answer \"", quoted, "\" is not an option number (1..", options, ")"));
  }
  answer.chosen = *chosen;
  if (!choice.contains("logprobs") || !choice["logprobs"].is_object() ||
      !choice["logprobs"].contains("content") || !choice["logprobs"]["content"].is_array() ||
      choice["logprobs"]["content"].empty()) {
    return absl::InvalidArgumentError(
        "LLM response has no logprobs (is logprobs supported by this endpoint and model?)");
  }
  // The first token that holds a digit carries the choice; its alternatives are the other options.
  for (const Json& token : choice["logprobs"]["content"]) {
    if (!token.is_object() || !token.contains("token") || !token["token"].is_string()) continue;
    const std::optional<int> number = OptionNumber(token["token"].get<std::string>());
    if (!number.has_value()) continue;
    if (*number != answer.chosen) {
      // "12" answered as "1" then "2": the first token's alternatives are digits, not options.
      return absl::InvalidArgumentError(
          absl::StrCat("the answer \"", content.substr(0, 20), "\" begins with the token \"",
                       token["token"].get<std::string>(),
                       "\": this model's tokenizer splits option numbers into digits (set "
                       "--llm_choice_batch_size 9)"));
    }
    std::map<int, double> probability;
    auto add = [&](const Json& entry) {
      if (!entry.is_object() || !entry.contains("token") || !entry["token"].is_string() ||
          !entry.contains("logprob") || !entry["logprob"].is_number()) {
        return;
      }
      const double logprob = entry["logprob"].get<double>();
      // vLLM reports -9999 for a probability that underflowed.
      if (!std::isfinite(logprob) || logprob > 1e-9 || logprob < -1000) return;
      const std::optional<int> n = OptionNumber(entry["token"].get<std::string>());
      // " 3" and "3" are one option: their probabilities add up.
      if (n.has_value() && *n >= 1 && *n <= options) probability[*n] += std::exp(logprob);
    };
    if (token.contains("top_logprobs") && token["top_logprobs"].is_array() &&
        !token["top_logprobs"].empty()) {
      for (const Json& alternative : token["top_logprobs"]) add(alternative);
    } else {
      add(token);
    }
    for (const auto& [n, p] : probability) answer.option_logprobs.push_back({n, std::log(p)});
    break;
  }
  if (answer.option_logprobs.empty()) {
    return absl::InvalidArgumentError("LLM response has no log-probability for an option number");
  }
  answer.prompt_tokens = reply->Usage("prompt_tokens");
  answer.completion_tokens = reply->Usage("completion_tokens");
  return answer;
}

std::vector<double> ChoiceDistribution(const ChoiceAnswer& answer, int options) {
  std::vector<double> p(static_cast<size_t>(options), -1.0);
  double listed = 0;
  for (const auto& [n, logprob] : answer.option_logprobs) {
    p[static_cast<size_t>(n - 1)] = std::exp(logprob);
    listed += std::exp(logprob);
  }
  const int unlisted = static_cast<int>(std::count(p.begin(), p.end(), -1.0));
  // The mass the listed options leave, shared; never 0, so no option drops out of the search.
  const double each = unlisted == 0 ? 0 : std::max(1e-6, (1 - std::min(listed, 1.0)) / unlisted);
  double total = 0;
  for (double& x : p) {
    if (x < 0) x = each;
    total += x;
  }
  for (double& x : p) x /= total;
  return p;
}

bool AnswerNamesLabel(absl::string_view answer, absl::string_view label) {
  const std::vector<std::string> said = SplitLabel(answer).words;
  for (const std::string& word : SplitLabel(label).words) {
    const bool found = std::any_of(said.begin(), said.end(), [&](const std::string& w) {
      return w == word || w == word + "s" || w == word + "es" || word == w + "s";
    });
    if (!found) return false;
  }
  return !said.empty();
}

absl::StatusOr<double> ParseProbability(absl::string_view answer) {
  for (size_t i = 0; i < answer.size(); ++i) {
    const char c = answer[i];
    if (!absl::ascii_isdigit(static_cast<unsigned char>(c)) &&
        !(c == '.' && i + 1 < answer.size() &&
          absl::ascii_isdigit(static_cast<unsigned char>(answer[i + 1])))) {
      continue;
    }
    size_t end = i;
    while (end < answer.size() &&
           (absl::ascii_isdigit(static_cast<unsigned char>(answer[end])) || answer[end] == '.')) {
      ++end;
    }
    double value = 0;
    std::string number(answer.substr(i, end - i));
    if (number.front() == '.') number.insert(number.begin(), '0');
    if (!absl::SimpleAtod(number, &value)) continue;
    const bool percent = end < answer.size() && answer[end] == '%';
    if (percent || value > 1) value /= 100;
    if (value < 0 || value > 1) {
      return absl::InvalidArgumentError(
          absl::StrCat("probability out of range in \"", answer, "\""));
    }
    return value;
  }
  return absl::InvalidArgumentError(absl::StrCat("no number in the answer \"", answer, "\""));
}

std::string Redact(std::string text, const std::string& secret) {
  if (secret.size() < 4) return text;
  return absl::StrReplaceAll(text, {{secret, "[redacted]"}});
}

void ParallelFor(size_t n, int max_in_flight, const std::function<void(size_t)>& fn) {
  const size_t workers = std::min(n, static_cast<size_t>(std::max(1, max_in_flight)));
  std::atomic<size_t> next{0};
  auto work = [&] {
    for (size_t i = next++; i < n; i = next++) fn(i);
  };
  std::vector<std::thread> threads;
  for (size_t w = 1; w < workers; ++w) threads.emplace_back(work);
  if (workers > 0) work();
  for (std::thread& t : threads) t.join();
}

OpenAiScorer::OpenAiScorer(OpenAiConfig config, std::shared_ptr<HttpTransport> transport,
                           LlmObserver* observer)
    : config_(std::move(config)),
      transport_(std::move(transport)),
      observer_(observer != nullptr ? observer : &NoLlmObserver()) {
  while (!config_.base_url.empty() && config_.base_url.back() == '/') config_.base_url.pop_back();
}

std::string OpenAiScorer::UserPrompt(absl::string_view target, absl::string_view seen) const {
  return absl::StrReplaceAll(config_.user_template,
                             {{"{seen}", Quote(seen)}, {"{target}", Quote(target)}});
}

std::string OpenAiScorer::ChoicePrompt(absl::string_view target,
                                       const std::vector<std::string>& options) const {
  std::string listed;
  for (size_t i = 0; i < options.size(); ++i) {
    absl::StrAppend(&listed, i == 0 ? "" : "\n", i + 1, ". ", Quote(options[i]));
  }
  return absl::StrReplaceAll(config_.choice_template,
                             {{"{options}", listed}, {"{target}", Quote(target)}});
}

std::string OpenAiScorer::ChatRequestBody(const std::string& system, const std::string& user,
                                          int top_logprobs) const {
  Json body = {{"model", config_.model},
               {"messages", Json::array({{{"role", "system"}, {"content", system}},
                                         {{"role", "user"}, {"content", user}}})},
               {"temperature", 0},
               {"logprobs", true},
               {"max_tokens", config_.max_tokens},
               {"seed", config_.seed},
               {"n", 1}};
  if (top_logprobs > 0) body["top_logprobs"] = top_logprobs;
  return body.dump(-1, ' ', false, Json::error_handler_t::replace);
}

absl::StatusOr<HttpResponse> OpenAiScorer::PostJson(const std::string& path,
                                                    const std::string& body, absl::Time deadline) {
  HttpRequest request;
  request.url = absl::StrCat(config_.base_url, path);
  request.headers = {{"Content-Type", "application/json"}};
  if (!config_.api_key.empty()) {
    request.headers.emplace_back("Authorization", absl::StrCat("Bearer ", config_.api_key));
  }
  request.body = body;
  request.deadline = deadline;
  absl::StatusOr<HttpResponse> response = transport_->Post(request);
  if (!response.ok()) {
    return absl::Status(response.status().code(),
                        Redact(std::string(response.status().message()), config_.api_key));
  }
  return response;
}

std::string OpenAiScorer::HttpError(const HttpResponse& response) const {
  std::string detail;
  Json body = Json::parse(response.body, nullptr, false);
  if (!body.is_discarded() && body.is_object() && body.contains("error")) {
    const Json& error = body["error"];
    if (error.is_object() && error.contains("message") && error["message"].is_string()) {
      detail = error["message"].get<std::string>();
    } else if (error.is_string()) {
      detail = error.get<std::string>();
    }
  }
  if (detail.size() > 300) detail.resize(300);
  return Redact(absl::StrCat("HTTP ", response.status, detail.empty() ? "" : ": ", detail),
                config_.api_key);
}

absl::StatusOr<HttpResponse> OpenAiScorer::Chat(const std::string& system, const std::string& user,
                                                int top_logprobs, absl::Time deadline) {
  absl::StatusOr<HttpResponse> response =
      PostJson("/chat/completions", ChatRequestBody(system, user, top_logprobs), deadline);
  if (!response.ok()) return response.status();
  if (response->status != 200) {
    const absl::StatusCode code = response->status == 401 || response->status == 403
                                      ? absl::StatusCode::kPermissionDenied
                                  : response->status == 429 ? absl::StatusCode::kResourceExhausted
                                  : response->status >= 500 ? absl::StatusCode::kUnavailable
                                                            : absl::StatusCode::kFailedPrecondition;
    return absl::Status(code, HttpError(*response));
  }
  return response;
}

absl::StatusOr<std::vector<double>> OpenAiScorer::Choose(absl::string_view target,
                                                         const std::vector<std::string>& options,
                                                         absl::Time deadline, std::string* reply) {
  absl::StatusOr<HttpResponse> response =
      Chat(config_.choice_system_prompt, ChoicePrompt(target, options), 20, deadline);
  if (!response.ok()) return response.status();
  absl::StatusOr<ChoiceAnswer> answer =
      ParseChoiceResponse(response->body, static_cast<int>(options.size()));
  if (!answer.ok()) {
    observer_->Request("bad_response", 0);
    return answer.status();
  }
  observer_->Tokens(answer->prompt_tokens, answer->completion_tokens);
  *reply = options[static_cast<size_t>(answer->chosen - 1)];
  return ChoiceDistribution(*answer, static_cast<int>(options.size()));
}

absl::StatusOr<ScoreResult> OpenAiScorer::ScoreObjectsByChoice(
    absl::string_view target, const std::vector<std::string>& labels, absl::Time deadline) {
  ScoreResult result;
  result.backend = std::string(name());
  result.model = config_.model;
  result.scores.resize(labels.size());
  for (size_t i = 0; i < labels.size(); ++i) result.scores[i].label = labels[i];
  const size_t batch = static_cast<size_t>(config_.choice_batch_size);
  std::vector<std::string> first(
      labels.begin(), labels.begin() + static_cast<long>(std::min(batch, labels.size())));
  std::string reply;
  absl::StatusOr<std::vector<double>> p0 = Choose(target, first, deadline, &reply);
  if (!p0.ok()) return p0.status();
  size_t anchor = 0;
  for (size_t i = 0; i < first.size(); ++i) {
    result.scores[i].mean_logprob = std::log((*p0)[i]);
    result.scores[i].answer = reply;
    result.scores[i].token_count = 1;
    if ((*p0)[i] > (*p0)[anchor]) anchor = i;
  }
  // The rest, batch - 1 at a time, each with the anchor as its last option; all concurrently.
  std::vector<std::pair<size_t, size_t>> rest;  // [begin, end) into labels
  for (size_t begin = first.size(); begin < labels.size(); begin += batch - 1) {
    rest.push_back({begin, std::min(labels.size(), begin + batch - 1)});
  }
  ParallelFor(rest.size(), config_.max_in_flight, [&](size_t b) {
    const auto [begin, end] = rest[b];
    std::vector<std::string> options(labels.begin() + static_cast<long>(begin),
                                     labels.begin() + static_cast<long>(end));
    options.push_back(labels[anchor]);
    std::string batch_reply;
    absl::StatusOr<std::vector<double>> p = Choose(target, options, deadline, &batch_reply);
    for (size_t i = begin; i < end; ++i) {
      LabelScore& score = result.scores[i];
      if (!p.ok()) {
        score.error = std::string(p.status().message());
        continue;
      }
      // On the first batch's scale: the anchor's probability agrees.
      score.mean_logprob =
          std::log((*p)[i - begin]) - std::log(p->back()) + std::log((*p0)[anchor]);
      score.answer = batch_reply;
      score.token_count = 1;
    }
  });
  if (absl::Status status = NormalizeScores(result.scores); !status.ok()) return status;
  return result;
}

absl::StatusOr<ChatAnswer> OpenAiScorer::Ask(const std::string& system, const std::string& user,
                                             absl::Time deadline) {
  absl::StatusOr<HttpResponse> response = Chat(system, user, 0, deadline);
  if (!response.ok()) return response.status();
  absl::StatusOr<ChatAnswer> answer = ParseChatResponse(response->body);
  if (!answer.ok()) {
    observer_->Request("bad_response", 0);
    return answer.status();
  }
  answer->answer = Redact(answer->answer, config_.api_key);
  observer_->Tokens(answer->prompt_tokens, answer->token_count);
  return answer;
}

absl::StatusOr<ScoreResult> OpenAiScorer::ScoreObjects(absl::string_view target,
                                                       const std::vector<std::string>& labels,
                                                       absl::Time deadline) {
  if (config_.prompt_mode == "choice") return ScoreObjectsByChoice(target, labels, deadline);
  ScoreResult result;
  result.backend = std::string(name());
  result.model = config_.model;
  result.scores.resize(labels.size());
  ParallelFor(labels.size(), config_.max_in_flight, [&](size_t i) {
    LabelScore& score = result.scores[i];
    score.label = labels[i];
    absl::StatusOr<ChatAnswer> answer =
        Ask(config_.system_prompt, UserPrompt(target, labels[i]), deadline);
    if (!answer.ok()) {
      score.error = std::string(answer.status().message());
      return;
    }
    score.answer = answer->answer;
    score.token_count = answer->token_count;
    score.mean_logprob = answer->mean_logprob;
    if (!AnswerNamesLabel(answer->answer, labels[i])) {
      // A refusal or another object: its confidence is confidence that this is not the place.
      score.mean_logprob = std::log(std::max(1 - std::exp(answer->mean_logprob), 1e-6));
    }
  });
  if (absl::Status status = NormalizeScores(result.scores); !status.ok()) return status;
  return result;
}

absl::StatusOr<ScoreResult> OpenAiScorer::ScoreRooms(absl::string_view target,
                                                     const std::vector<std::string>& rooms,
                                                     absl::Time deadline) {
  ScoreResult result;
  result.backend = std::string(name());
  result.model = config_.model;
  result.scores.resize(rooms.size());
  ParallelFor(rooms.size(), config_.max_in_flight, [&](size_t i) {
    LabelScore& score = result.scores[i];
    score.label = rooms[i];
    const std::string user = absl::StrReplaceAll(
        config_.room_template, {{"{room}", Quote(rooms[i])}, {"{target}", Quote(target)}});
    absl::StatusOr<ChatAnswer> answer = Ask(config_.room_system_prompt, user, deadline);
    if (!answer.ok()) {
      score.error = std::string(answer.status().message());
      return;
    }
    score.answer = answer->answer;
    score.token_count = answer->token_count;
    absl::StatusOr<double> p = ParseProbability(answer->answer);
    if (!p.ok()) {
      score.error = std::string(p.status().message());
      return;
    }
    // A stated probability of 0 still leaves the room searchable last.
    score.mean_logprob = std::log(std::max(*p, 1e-6));
  });
  if (absl::Status status = NormalizeScores(result.scores); !status.ok()) return status;
  return result;
}

absl::StatusOr<SimilarityResult> OpenAiScorer::Similarity(absl::string_view target,
                                                          const std::vector<std::string>& labels,
                                                          absl::Time deadline) {
  if (config_.embeddings_model.empty()) {
    return absl::UnimplementedError("no embeddings model configured (llm_embeddings_model)");
  }
  Json input = Json::array({std::string(target)});
  for (const std::string& label : labels) input.push_back(label);
  Json body = {{"model", config_.embeddings_model}, {"input", input}};
  absl::StatusOr<HttpResponse> response =
      PostJson("/embeddings", body.dump(-1, ' ', false, Json::error_handler_t::replace), deadline);
  if (!response.ok()) return response.status();
  if (response->status != 200) return absl::UnavailableError(HttpError(*response));
  Json root = Json::parse(response->body, nullptr, false);
  if (root.is_discarded() || !root.contains("data") || !root["data"].is_array() ||
      root["data"].size() != labels.size() + 1) {
    return absl::UnavailableError("malformed embeddings response");
  }
  std::vector<std::vector<float>> vectors;
  for (const Json& item : root["data"]) {
    if (!item.is_object() || !item.contains("embedding") || !item["embedding"].is_array()) {
      return absl::UnavailableError("malformed embeddings response");
    }
    std::vector<float> v;
    for (const Json& x : item["embedding"]) {
      if (!x.is_number()) return absl::UnavailableError("malformed embeddings response");
      v.push_back(x.get<float>());
    }
    vectors.push_back(std::move(v));
  }
  SimilarityResult result;
  result.backend = std::string(name());
  result.model = config_.embeddings_model;
  for (size_t i = 0; i < labels.size(); ++i) {
    result.similarities.push_back({labels[i], Cosine(vectors[0], vectors[i + 1])});
  }
  return result;
}

}  // namespace losae::reasoning
