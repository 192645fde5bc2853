// The ROS node's parts that need no master: image messages in, parameters,
// the velocity command.
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "agronav/error.hpp"
#include "agronav/ground_steering.hpp"
#include "image_message.hpp"
#include "node_parameters.hpp"
#include "test_support.hpp"
#include "velocity_command.hpp"

namespace agronav::ros_node {
namespace {
using ::testing::HasSubstr;

sensor_msgs::Image Message(const std::string& encoding, uint32_t width, uint32_t height, uint32_t step,
                           std::vector<uint8_t> data) {
  sensor_msgs::Image m;
  m.encoding = encoding;
  m.width = width;
  m.height = height;
  m.step = step;
  m.data = std::move(data);
  return m;
}

TEST(ImageMessage, EachEncodingBecomesBgr) {
  // Two pixels a row, two rows, a padding byte after each row of rgb8.
  const DecodedImage rgb = BgrFromMessage(Message("rgb8", 2, 2, 7, {1, 2, 3, 4, 5, 6, 0, 7, 8, 9, 10, 11, 12, 0}));
  ASSERT_TRUE(rgb.problem.empty()) << rgb.problem;
  EXPECT_EQ(rgb.bgr.type(), CV_8UC3);
  EXPECT_EQ(rgb.bgr.at<cv::Vec3b>(0, 0), cv::Vec3b(3, 2, 1));
  EXPECT_EQ(rgb.bgr.at<cv::Vec3b>(1, 1), cv::Vec3b(12, 11, 10));
  const DecodedImage bgr = BgrFromMessage(Message("bgr8", 1, 1, 3, {1, 2, 3}));
  EXPECT_EQ(bgr.bgr.at<cv::Vec3b>(0, 0), cv::Vec3b(1, 2, 3));
  const DecodedImage mono = BgrFromMessage(Message("mono8", 2, 1, 2, {9, 200}));
  EXPECT_EQ(mono.bgr.at<cv::Vec3b>(0, 1), cv::Vec3b(200, 200, 200));
  const DecodedImage rgba = BgrFromMessage(Message("rgba8", 1, 1, 4, {1, 2, 3, 4}));
  EXPECT_EQ(rgba.bgr.at<cv::Vec3b>(0, 0), cv::Vec3b(3, 2, 1));
}

TEST(ImageMessage, MalformedMessagesAreRefusedWithTheReason) {
  const auto problem = [](const sensor_msgs::Image& m) {
    const DecodedImage d = BgrFromMessage(m);
    EXPECT_TRUE(d.bgr.empty());
    return d.problem;
  };
  EXPECT_THAT(problem(Message("32FC1", 1, 1, 4, {0, 0, 0, 0})), HasSubstr("encoding '32FC1'"));
  EXPECT_THAT(problem(Message("rgb8", 4, 4, 12, std::vector<uint8_t>(20))), HasSubstr("20 bytes of data"));
  EXPECT_THAT(problem(Message("rgb8", 4, 1, 8, std::vector<uint8_t>(12))), HasSubstr("step 8"));
  EXPECT_THAT(problem(Message("bgr8", 0, 4, 0, {})), HasSubstr("empty"));
}

TEST(NodeParameters, TheFileWithTheParametersOverIt) {
  const std::string dir = test::ScratchDir();
  std::ofstream(dir + "/run.yaml") << "method: classical\ntracking:\n  mode: on\n  coast_s: 1.5\n";
  XmlRpc::XmlRpcValue p;
  p["config"] = dir + "/run.yaml";
  p["speed_mps"] = 0.8;
  p["threads"] = 2;
  p["tracking"]["mode"] = std::string("off");  // over the file's; its coast_s stays
  p["stops"]["lookahead_m"] = 7;                // an int where the field is a double
  const Parameters r = ReadParameters(p, "/agronav");
  EXPECT_EQ(r.node.config, dir + "/run.yaml");
  EXPECT_DOUBLE_EQ(r.node.speed_mps, 0.8);
  EXPECT_EQ(r.node.threads, 2);
  EXPECT_FALSE(r.node.publish_cmd_vel);
  EXPECT_EQ(r.navigator.pipeline.method, Method::kClassical);
  EXPECT_EQ(r.navigator.tracking, Tracking::kOff);
  EXPECT_DOUBLE_EQ(r.navigator.tracker.coast_s, 1.5);
  EXPECT_DOUBLE_EQ(r.navigator.stops.lookahead_m, 7.0);
  EXPECT_FALSE(r.navigator.camera);
}

TEST(NodeParameters, NoParametersAreTheDefaults) {
  const Parameters r = ReadParameters(XmlRpc::XmlRpcValue(), "/agronav");
  EXPECT_TRUE(r.node.config.empty());
  EXPECT_EQ(r.navigator.pipeline.method, NavigatorOptions().pipeline.method);
  EXPECT_EQ(r.navigator.tracking, Tracking::kAuto);
}

TEST(NodeParameters, MistakesNameTheParameter) {
  const auto error = [](XmlRpc::XmlRpcValue p) {
    try {
      ReadParameters(p, "/agronav");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  XmlRpc::XmlRpcValue typo;
  typo["methd"] = std::string("classical");
  EXPECT_THAT(error(typo), HasSubstr("methd"));
  XmlRpc::XmlRpcValue speed;
  speed["speed_mps"] = std::string("fast");
  EXPECT_THAT(error(speed), HasSubstr("/agronav/speed_mps"));
  XmlRpc::XmlRpcValue drive;
  drive["publish_cmd_vel"] = true;
  EXPECT_THAT(error(drive), HasSubstr("calibrated camera"));
  XmlRpc::XmlRpcValue missing;
  missing["config"] = std::string("/no/such/run.yaml");
  EXPECT_THAT(error(missing), HasSubstr("/no/such/run.yaml"));
}

TEST(NodeParameters, CmdVelWithACalibratedCamera) {
  XmlRpc::XmlRpcValue p;
  p["publish_cmd_vel"] = true;
  XmlRpc::XmlRpcValue& camera = p["camera"];
  camera["width"] = 640;
  camera["height"] = 360;
  camera["fx"] = 450.0;
  camera["fy"] = 450.0;
  camera["cx"] = 320.0;
  camera["cy"] = 180.0;
  camera["height_m"] = 1.2;
  camera["pitch_deg"] = 30.0;
  const Parameters r = ReadParameters(p, "/agronav");
  EXPECT_TRUE(r.node.publish_cmd_vel);
  ASSERT_TRUE(r.navigator.camera);
  EXPECT_DOUBLE_EQ(r.navigator.camera->fx, 450.0);
}

TEST(VelocityCommand, PursuitWhileFollowingHeldWhileCoastingZeroOnAStop) {
  VelocityCommand command(0.5, 1.5);
  NavState follow;
  follow.state = DriveState::kFollow;
  follow.ground = GroundSteering{0.1, 0.0};  // the lane centre 0.1 m to the right
  const geometry_msgs::Twist t = command.Update(follow);
  EXPECT_DOUBLE_EQ(t.linear.x, 0.5);
  EXPECT_NEAR(t.angular.z, -0.5 * PursuitCurvature(*follow.ground, 1.5), 1e-12);
  EXPECT_LT(t.angular.z, 0);  // turning right is clockwise
  NavState coast;
  coast.state = DriveState::kCoast;
  EXPECT_DOUBLE_EQ(command.Update(coast).angular.z, t.angular.z);
  NavState stop;
  stop.state = DriveState::kStop;
  stop.ground = follow.ground;
  EXPECT_DOUBLE_EQ(command.Update(stop).linear.x, 0.0);
  EXPECT_DOUBLE_EQ(command.Update(coast).linear.x, 0.0);  // a coast after a stop holds the stop
  NavState blind;
  blind.state = DriveState::kFollow;  // no ground lane
  EXPECT_DOUBLE_EQ(command.Update(blind).linear.x, 0.0);
}

}  // namespace
}  // namespace agronav::ros_node
