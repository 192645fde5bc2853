// The other end of the ROS node's test (ros_node_test.sh): publishes two
// malformed image messages and then real field frames on `image`, and counts
// the node's records on `agronav/nav`.
//   frame_publisher_check FRAMES_DIR COUNT
// Each frame is published once the record of the one before came back, so
// that no frame waits in the node's queue of one, however slow the node is
// (a sanitized build's frame takes seconds). Exit 0 when every frame gave one
// well-formed record: the node lived through the malformed messages. While a
// slow node works on a frame, the camera is silent for it: the stop records
// of its watchdog (reason "no frame") are counted apart.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/String.h>

namespace {

sensor_msgs::Image ToMessage(const cv::Mat& bgr, int seq) {
  sensor_msgs::Image m;
  m.header.seq = seq;
  m.header.stamp = ros::Time::now();
  m.header.frame_id = "camera";
  m.encoding = "bgr8";
  m.width = bgr.cols;
  m.height = bgr.rows;
  m.step = bgr.cols * 3;
  m.data.assign(bgr.data, bgr.data + bgr.total() * 3);
  return m;
}

bool WaitFor(const std::function<bool()>& ready, double seconds) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
  while (ros::ok() && !ready()) {
    if (ros::WallTime::now() > end) return false;
    ros::spinOnce();
    ros::WallDuration(0.05).sleep();
  }
  return ros::ok();
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "agronav_test_camera");
  if (argc != 3) {
    std::fprintf(stderr, "usage: frame_publisher_check FRAMES_DIR COUNT\n");
    return 2;
  }
  const std::string dir = argv[1];
  const int count = std::stoi(argv[2]);
  std::vector<std::string> paths;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".png" || e.path().extension() == ".jpg") paths.push_back(e.path().string());
  std::sort(paths.begin(), paths.end());
  if (paths.empty()) {
    std::fprintf(stderr, "%s: no frames\n", dir.c_str());
    return 2;
  }

  ros::NodeHandle node;
  int records = 0, bad_records = 0, states = 0, watchdog_stops = 0;
  long long last_frame = -1;
  ros::Subscriber sub = node.subscribe<std_msgs::String>("agronav/nav", 100, [&](const std_msgs::String::ConstPtr& m) {
    try {
      const nlohmann::json r = nlohmann::json::parse(m->data);
      if (r.value("reason", nlohmann::json()) == "no frame") {
        ++watchdog_stops;
        return;
      }
      ++records;
      if (r.contains("state") && r.contains("status")) ++states;
      last_frame = r.value("frame", -1LL);
    } catch (const nlohmann::json::exception&) {
      ++bad_records;
    }
  });
  ros::Publisher pub = node.advertise<sensor_msgs::Image>("image", 1);
  if (!WaitFor([&] { return pub.getNumSubscribers() > 0 && sub.getNumPublishers() > 0; }, 120)) {
    std::fprintf(stderr, "the node never connected to image and agronav/nav\n");
    return 1;
  }
  // Malformed: an encoding the node cannot read, and rgb8 with too few bytes.
  sensor_msgs::Image wrong_encoding = ToMessage(cv::imread(paths[0]), 0);
  wrong_encoding.encoding = "32FC1";
  pub.publish(wrong_encoding);
  sensor_msgs::Image short_data = ToMessage(cv::imread(paths[0]), 1);
  short_data.encoding = "rgb8";
  short_data.data.resize(short_data.data.size() / 2);
  pub.publish(short_data);
  ros::WallDuration(0.3).sleep();

  for (int i = 0; i < count && ros::ok(); ++i) {
    const cv::Mat frame = cv::imread(paths[static_cast<size_t>(i) % paths.size()]);
    pub.publish(ToMessage(frame, i + 2));
    if (!WaitFor([&] { return records + bad_records > i; }, 60)) {
      std::fprintf(stderr, "no record for frame %d within 60 s\n", i);
      break;
    }
  }
  WaitFor([&] { return records + bad_records > count; }, 1);  // a record too many would show here
  std::printf("%d records (%d with a state), %d malformed records, for %d frames; last frame %lld; %d watchdog stops\n",
              records, states, bad_records, count, last_frame, watchdog_stops);
  return records == count && states == records && bad_records == 0 ? 0 : 1;
}
