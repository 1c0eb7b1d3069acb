// Byte strings written by hand from SPOT_API.md's field numbers (tag = number << 3 | wire type)
// for the messages the orchestrator sends: they decode to the expected values, and the project's
// encoding of those values is exactly these bytes.
#include <cstring>
#include <string>

#include "bosdyn/api/auth.pb.h"
#include "bosdyn/api/graph_nav/graph_nav.pb.h"
#include "bosdyn/api/image.pb.h"
#include "bosdyn/api/lease.pb.h"
#include "bosdyn/api/manipulation_api.pb.h"
#include "bosdyn/api/robot_command.pb.h"
#include "google/protobuf/io/coded_stream.h"
#include "google/protobuf/io/zero_copy_stream_impl_lite.h"
#include "gtest/gtest.h"

namespace {

std::string Bytes(std::initializer_list<int> bytes) {
  std::string out;
  for (int b : bytes) out.push_back(static_cast<char>(b));
  return out;
}

// Little-endian IEEE 754 double, as wire type 1 carries it.
std::string Double(double value) {
  std::string out(8, '\0');
  std::memcpy(out.data(), &value, 8);
  return out;
}

template <typename Message>
std::string Encode(const Message& message) {
  std::string out;
  google::protobuf::io::StringOutputStream stream(&out);
  google::protobuf::io::CodedOutputStream coded(&stream);
  coded.SetSerializationDeterministic(true);
  message.SerializeToCodedStream(&coded);
  coded.Trim();
  return out;
}

TEST(WireCompatTest, GetAuthTokenRequest) {
  // header(1){client_name(2)="losae"} username(2)="user" password(3)="pass"
  const std::string wire = Bytes({0x0a, 0x07, 0x12, 0x05}) + "losae" + Bytes({0x12, 0x04}) +
                           "user" + Bytes({0x1a, 0x04}) + "pass";
  bosdyn::api::GetAuthTokenRequest decoded;
  ASSERT_TRUE(decoded.ParseFromString(wire));
  EXPECT_EQ(decoded.header().client_name(), "losae");
  EXPECT_EQ(decoded.username(), "user");
  EXPECT_EQ(decoded.password(), "pass");
  bosdyn::api::GetAuthTokenRequest ours;
  ours.mutable_header()->set_client_name("losae");
  ours.set_username("user");
  ours.set_password("pass");
  EXPECT_EQ(Encode(ours), wire);
}

TEST(WireCompatTest, AcquireLeaseRequest) {
  // resource(2)="body"
  const std::string wire = Bytes({0x12, 0x04}) + "body";
  bosdyn::api::AcquireLeaseRequest decoded;
  ASSERT_TRUE(decoded.ParseFromString(wire));
  EXPECT_EQ(decoded.resource(), "body");
  bosdyn::api::AcquireLeaseRequest ours;
  ours.set_resource("body");
  EXPECT_EQ(Encode(ours), wire);
}

TEST(WireCompatTest, NavigateToRequest) {
  // leases(2)[{resource(1)="body", epoch(2)="e", sequence(3)=[1, 2] packed}]
  // destination_waypoint_id(3)="w3" end_time(6){seconds(1)=100} clock_identifier(7)="c1"
  // command_id(9)=7
  const std::string lease = Bytes({0x0a, 0x04}) + "body" + Bytes({0x12, 0x01}) + "e" +
                            Bytes({0x1a, 0x02, 0x01, 0x02});
  const std::string wire = Bytes({0x12, static_cast<int>(lease.size())}) + lease +
                           Bytes({0x1a, 0x02}) + "w3" + Bytes({0x32, 0x02, 0x08, 0x64}) +
                           Bytes({0x3a, 0x02}) + "c1" + Bytes({0x48, 0x07});
  bosdyn::api::graph_nav::NavigateToRequest decoded;
  ASSERT_TRUE(decoded.ParseFromString(wire));
  ASSERT_EQ(decoded.leases_size(), 1);
  EXPECT_EQ(decoded.leases(0).resource(), "body");
  EXPECT_EQ(decoded.leases(0).sequence_size(), 2);
  EXPECT_EQ(decoded.destination_waypoint_id(), "w3");
  EXPECT_EQ(decoded.end_time().seconds(), 100);
  EXPECT_EQ(decoded.clock_identifier(), "c1");
  EXPECT_EQ(decoded.command_id(), 7u);
  bosdyn::api::graph_nav::NavigateToRequest ours;
  bosdyn::api::Lease* l = ours.add_leases();
  l->set_resource("body");
  l->set_epoch("e");
  l->add_sequence(1);
  l->add_sequence(2);
  ours.set_destination_waypoint_id("w3");
  ours.mutable_end_time()->set_seconds(100);
  ours.set_clock_identifier("c1");
  ours.set_command_id(7);
  EXPECT_EQ(Encode(ours), wire);
}

TEST(WireCompatTest, GetImageRequest) {
  // image_requests(2)[{image_source_name(1)="hand_depth", quality_percent(2)=75.0 (fixed64),
  //                    pixel_format(5)=PIXEL_FORMAT_DEPTH_U16 (5)}]
  const std::string request = Bytes({0x0a, 0x0a}) + "hand_depth" + Bytes({0x11}) + Double(75.0) +
                              Bytes({0x28, 0x05});
  const std::string wire = Bytes({0x12, static_cast<int>(request.size())}) + request;
  bosdyn::api::GetImageRequest decoded;
  ASSERT_TRUE(decoded.ParseFromString(wire));
  ASSERT_EQ(decoded.image_requests_size(), 1);
  EXPECT_EQ(decoded.image_requests(0).image_source_name(), "hand_depth");
  EXPECT_DOUBLE_EQ(decoded.image_requests(0).quality_percent(), 75.0);
  EXPECT_EQ(decoded.image_requests(0).pixel_format(), bosdyn::api::Image::PIXEL_FORMAT_DEPTH_U16);
  bosdyn::api::GetImageRequest ours;
  bosdyn::api::ImageRequest* r = ours.add_image_requests();
  r->set_image_source_name("hand_depth");
  r->set_quality_percent(75.0);
  r->set_pixel_format(bosdyn::api::Image::PIXEL_FORMAT_DEPTH_U16);
  EXPECT_EQ(Encode(ours), wire);
}

TEST(WireCompatTest, RobotCommandRequestStand) {
  // lease(2){resource(1)="body"} command(3){synchronized_command(3){mobility_command(2){
  //   stand_request(4){}}}} clock_identifier(4)="c1"
  const std::string wire = Bytes({0x12, 0x06, 0x0a, 0x04}) + "body" +
                           Bytes({0x1a, 0x06, 0x1a, 0x04, 0x12, 0x02, 0x22, 0x00}) +
                           Bytes({0x22, 0x02}) + "c1";
  bosdyn::api::RobotCommandRequest decoded;
  ASSERT_TRUE(decoded.ParseFromString(wire));
  EXPECT_EQ(decoded.lease().resource(), "body");
  EXPECT_TRUE(decoded.command().synchronized_command().mobility_command().has_stand_request());
  EXPECT_EQ(decoded.clock_identifier(), "c1");
  bosdyn::api::RobotCommandRequest ours;
  ours.mutable_lease()->set_resource("body");
  ours.mutable_command()->mutable_synchronized_command()->mutable_mobility_command()
      ->mutable_stand_request();
  ours.set_clock_identifier("c1");
  EXPECT_EQ(Encode(ours), wire);
}

TEST(WireCompatTest, RobotCommandRequestArmAndGripper) {
  // command(3){synchronized_command(3){arm_command(1){named_arm_position_command(5){
  //   position(1)=POSITIONS_STOW (3)}}, gripper_command(3){claw_gripper_command(1){
  //   disable_force_on_contact(6)=true}}}}
  const std::string wire =
      Bytes({0x1a, 0x0e, 0x1a, 0x0c, 0x0a, 0x04, 0x2a, 0x02, 0x08, 0x03, 0x1a, 0x04, 0x0a, 0x02,
             0x30, 0x01});
  bosdyn::api::RobotCommandRequest decoded;
  ASSERT_TRUE(decoded.ParseFromString(wire));
  const auto& sync = decoded.command().synchronized_command();
  EXPECT_EQ(sync.arm_command().named_arm_position_command().position(),
            bosdyn::api::NamedArmPositionsCommand::POSITIONS_STOW);
  EXPECT_TRUE(sync.gripper_command().claw_gripper_command().disable_force_on_contact());
  bosdyn::api::RobotCommandRequest ours;
  auto* mine = ours.mutable_command()->mutable_synchronized_command();
  mine->mutable_arm_command()->mutable_named_arm_position_command()->set_position(
      bosdyn::api::NamedArmPositionsCommand::POSITIONS_STOW);
  mine->mutable_gripper_command()->mutable_claw_gripper_command()->set_disable_force_on_contact(
      true);
  EXPECT_EQ(Encode(ours), wire);
}

TEST(WireCompatTest, ManipulationApiRequestPickObjectInImage) {
  // pick_object_in_image(11){pixel_xy(1){x(1)=320.0, y(2)=240.0},
  //                          frame_name_image_sensor(3)="hand_color_image_sensor"}
  const std::string pixel = Bytes({0x09}) + Double(320.0) + Bytes({0x11}) + Double(240.0);
  const std::string pick = Bytes({0x0a, static_cast<int>(pixel.size())}) + pixel +
                           Bytes({0x1a, 23}) + "hand_color_image_sensor";
  const std::string wire = Bytes({0x5a, static_cast<int>(pick.size())}) + pick;
  bosdyn::api::ManipulationApiRequest decoded;
  ASSERT_TRUE(decoded.ParseFromString(wire));
  EXPECT_DOUBLE_EQ(decoded.pick_object_in_image().pixel_xy().x(), 320.0);
  EXPECT_DOUBLE_EQ(decoded.pick_object_in_image().pixel_xy().y(), 240.0);
  EXPECT_EQ(decoded.pick_object_in_image().frame_name_image_sensor(), "hand_color_image_sensor");
  bosdyn::api::ManipulationApiRequest ours;
  ours.mutable_pick_object_in_image()->mutable_pixel_xy()->set_x(320.0);
  ours.mutable_pick_object_in_image()->mutable_pixel_xy()->set_y(240.0);
  ours.mutable_pick_object_in_image()->set_frame_name_image_sensor("hand_color_image_sensor");
  EXPECT_EQ(Encode(ours), wire);
}

TEST(WireCompatTest, FieldsOfTheFullApiSurviveASubsetRoundTrip) {
  // travel_params (5) is not in the subset: it must come back unchanged as an unknown field.
  const std::string wire = Bytes({0x1a, 0x02}) + "w3" + Bytes({0x2a, 0x02, 0x08, 0x01});
  bosdyn::api::graph_nav::NavigateToRequest decoded;
  ASSERT_TRUE(decoded.ParseFromString(wire));
  EXPECT_EQ(decoded.destination_waypoint_id(), "w3");
  EXPECT_EQ(Encode(decoded), wire);
}

}  // namespace
