// Every field, enum value and RPC the project declares in proto/bosdyn/ must match the published
// Spot API by name, number, type and label (tests/spot/testdata/spot_api_fields.json): a subset
// may omit, never differ.
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "google/protobuf/descriptor.h"
#include "google/protobuf/descriptor.pb.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
// One message of each file, so that the linker keeps every generated descriptor.
#include "bosdyn/api/auth.pb.h"
#include "bosdyn/api/directory.pb.h"
#include "bosdyn/api/estop.pb.h"
#include "bosdyn/api/graph_nav/graph_nav.pb.h"
#include "bosdyn/api/image.pb.h"
#include "bosdyn/api/lease.pb.h"
#include "bosdyn/api/manipulation_api.pb.h"
#include "bosdyn/api/power.pb.h"
#include "bosdyn/api/robot_command.pb.h"
#include "bosdyn/api/robot_id.pb.h"
#include "bosdyn/api/robot_state.pb.h"
#include "bosdyn/api/time_sync.pb.h"

namespace {

using google::protobuf::Descriptor;
using google::protobuf::EnumDescriptor;
using google::protobuf::FieldDescriptor;
using google::protobuf::FileDescriptor;
using Json = nlohmann::json;

const Json& Facts() {
  static const Json* facts = [] {
    std::ifstream in(std::string(LOSAE_SOURCE_DIR) + "/tests/spot/testdata/spot_api_fields.json");
    return new Json(Json::parse(in));
  }();
  return *facts;
}

std::vector<const FileDescriptor*> OurFiles() {
  const FileDescriptor* anchors[] = {
      bosdyn::api::GetAuthTokenRequest::descriptor()->file(),
      bosdyn::api::ListServiceEntriesRequest::descriptor()->file(),
      bosdyn::api::GetEstopSystemStatusRequest::descriptor()->file(),
      bosdyn::api::graph_nav::NavigateToRequest::descriptor()->file(),
      bosdyn::api::GetImageRequest::descriptor()->file(),
      bosdyn::api::AcquireLeaseRequest::descriptor()->file(),
      bosdyn::api::ManipulationApiRequest::descriptor()->file(),
      bosdyn::api::PowerCommandRequest::descriptor()->file(),
      bosdyn::api::RobotCommandRequest::descriptor()->file(),
      bosdyn::api::RobotIdRequest::descriptor()->file(),
      bosdyn::api::RobotStateRequest::descriptor()->file(),
      bosdyn::api::TimeSyncUpdateRequest::descriptor()->file(),
  };
  std::vector<const FileDescriptor*> files;
  std::vector<const FileDescriptor*> queue(std::begin(anchors), std::end(anchors));
  while (!queue.empty()) {
    const FileDescriptor* file = queue.back();
    queue.pop_back();
    if (file->package().rfind("bosdyn", 0) != 0) continue;
    if (std::find(files.begin(), files.end(), file) != files.end()) continue;
    files.push_back(file);
    for (int i = 0; i < file->dependency_count(); ++i) queue.push_back(file->dependency(i));
  }
  return files;
}

void CheckEnum(const EnumDescriptor* e, int* checked) {
  SCOPED_TRACE(e->full_name());
  const Json& enums = Facts()["enums"];
  ASSERT_TRUE(enums.contains(e->full_name())) << "not in the published API";
  const Json& values = enums[e->full_name()];
  for (int i = 0; i < e->value_count(); ++i) {
    const auto* v = e->value(i);
    ASSERT_TRUE(values.contains(v->name())) << v->name();
    EXPECT_EQ(values[v->name()].get<int>(), v->number()) << v->name();
    ++*checked;
  }
}

void CheckMessage(const Descriptor* m, int* checked) {
  SCOPED_TRACE(m->full_name());
  if (m->options().map_entry()) return;  // map<K,V> entries are compared through their field
  const Json& messages = Facts()["messages"];
  ASSERT_TRUE(messages.contains(m->full_name())) << "not in the published API";
  const Json& fields = messages[m->full_name()];
  for (int i = 0; i < m->field_count(); ++i) {
    const FieldDescriptor* f = m->field(i);
    SCOPED_TRACE(f->name());
    ASSERT_TRUE(fields.contains(f->name())) << "no such field";
    const Json& fact = fields[f->name()];
    google::protobuf::FieldDescriptorProto proto;
    f->CopyTo(&proto);
    EXPECT_EQ(fact[0].get<int>(), f->number());
    EXPECT_EQ(fact[1].get<int>(), static_cast<int>(proto.type()));
    EXPECT_EQ(fact[3].get<int>(), static_cast<int>(proto.label()));
    if (f->message_type() != nullptr && f->message_type()->options().map_entry()) {
      // A map is a repeated entry message; its published name ends the same way.
      const std::string entry = fact[2].get<std::string>();
      EXPECT_NE(entry.find(f->message_type()->name()), std::string::npos) << entry;
    } else if (f->message_type() != nullptr) {
      EXPECT_EQ(fact[2].get<std::string>(), "." + f->message_type()->full_name());
    } else if (f->enum_type() != nullptr) {
      EXPECT_EQ(fact[2].get<std::string>(), "." + f->enum_type()->full_name());
    }
    ++*checked;
  }
  for (int i = 0; i < m->nested_type_count(); ++i) CheckMessage(m->nested_type(i), checked);
  for (int i = 0; i < m->enum_type_count(); ++i) CheckEnum(m->enum_type(i), checked);
}

TEST(SpotProtoFactsTest, EveryDeclaredFieldEnumValueAndRpcMatchesThePublishedApi) {
  int fields = 0, methods = 0;
  const std::vector<const FileDescriptor*> files = OurFiles();
  EXPECT_GE(files.size(), 14u);
  for (const FileDescriptor* file : files) {
    SCOPED_TRACE(file->name());
    for (int i = 0; i < file->message_type_count(); ++i)
      CheckMessage(file->message_type(i), &fields);
    for (int i = 0; i < file->enum_type_count(); ++i) CheckEnum(file->enum_type(i), &fields);
    for (int s = 0; s < file->service_count(); ++s) {
      const auto* service = file->service(s);
      SCOPED_TRACE(service->full_name());
      ASSERT_TRUE(Facts()["services"].contains(service->full_name()));
      const Json& published = Facts()["services"][service->full_name()];
      for (int i = 0; i < service->method_count(); ++i) {
        const auto* method = service->method(i);
        ASSERT_TRUE(published.contains(method->name())) << method->name();
        const Json& fact = published[method->name()];
        EXPECT_EQ(fact[0].get<std::string>(), "." + method->input_type()->full_name());
        EXPECT_EQ(fact[1].get<std::string>(), "." + method->output_type()->full_name());
        EXPECT_EQ(fact[2].get<bool>(), method->client_streaming());
        EXPECT_EQ(fact[3].get<bool>(), method->server_streaming());
        ++methods;
      }
    }
  }
  EXPECT_GT(fields, 300);
  EXPECT_GE(methods, 20);
  std::printf("checked %d fields and enum values, %d RPCs in %zu files\n", fields, methods,
              files.size());
}

// The published API's oneofs (tests/spot/testdata/spot_api_oneofs.json, from SPOT_API.md): a
// declared member must be in its oneof, and nothing else in one — BD's SDK reads the oneof case
// (a response that fills two members of one is read as neither, e.g. STATUS_UNKNOWN).
void CheckOneofs(const Descriptor* m, const Json& members, int* checked) {
  for (int i = 0; i < m->field_count(); ++i) {
    const FieldDescriptor* f = m->field(i);
    std::string expected;
    for (const Json& member : members) {
      if (member[0] == m->full_name() && member[1] == f->name()) expected = member[2];
    }
    const auto* oneof = f->real_containing_oneof();
    EXPECT_EQ(oneof == nullptr ? "" : oneof->name(), expected) << f->full_name();
    ++*checked;
  }
  for (int i = 0; i < m->nested_type_count(); ++i) CheckOneofs(m->nested_type(i), members, checked);
}

TEST(SpotProtoFactsTest, TheRealOneofsAreDeclared) {
  std::ifstream in(std::string(LOSAE_SOURCE_DIR) + "/tests/spot/testdata/spot_api_oneofs.json");
  const Json members = Json::parse(in)["oneofs"];
  int checked = 0;
  for (const FileDescriptor* file : OurFiles()) {
    for (int i = 0; i < file->message_type_count(); ++i)
      CheckOneofs(file->message_type(i), members, &checked);
  }
  EXPECT_GT(checked, 200);
}

}  // namespace
