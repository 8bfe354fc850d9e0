#pragma once
// A roscore of the test's own (ros_robot_test.cpp, ros_mission_test.cpp): on a free port of
// 127.0.0.1, in a process group of its own, its logs in the test's folder; stopped with the
// group. Sets ROS_MASTER_URI and ROS_IP for the test and its children, and calls ros::init.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <ros/ros.h>

#include <chrono>
#include <string>
#include <thread>

#include "test_support.hpp"

extern char** environ;

namespace vantage::ros {

inline int free_port() {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(s);
  return ntohs(a.sin_port);
}

/// roscore in a process group of its own (it starts rosmaster and rosout), its logs in the
/// test's folder; stopped with the group.
class RosCore {
 public:
  explicit RosCore(const test::TempDir& dir) {
    const int port = free_port();
    const std::string uri = "http://127.0.0.1:" + std::to_string(port);
    ::setenv("ROS_MASTER_URI", uri.c_str(), 1);
    ::setenv("ROS_IP", "127.0.0.1", 1);
    ::setenv("ROS_HOME", dir.path().c_str(), 1);
    ::setenv("ROS_LOG_DIR", dir.file("log").c_str(), 1);
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
    posix_spawnattr_setpgroup(&attr, 0);
    const std::string p = std::to_string(port);
    const char* argv[] = {"roscore", "-p", p.c_str(), nullptr};
    posix_spawn_file_actions_t files;
    posix_spawn_file_actions_init(&files);
    const std::string log = dir.file("roscore.log");
    posix_spawn_file_actions_addopen(&files, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&files, 1, 2);
    ok_ = posix_spawnp(&pid_, "roscore", &files, &attr, const_cast<char* const*>(argv), environ) == 0;
    posix_spawn_file_actions_destroy(&files);
    posix_spawnattr_destroy(&attr);
    if (!ok_) return;
    ::ros::M_string remap;
    ::ros::init(remap, "vantage_test", ::ros::init_options::NoSigintHandler | ::ros::init_options::AnonymousName);
    for (int i = 0; i < 300 && !::ros::master::check(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    ok_ = ::ros::master::check();
  }
  ~RosCore() {
    if (pid_ <= 0) return;
    ::kill(-pid_, SIGINT);
    for (int i = 0; i < 50; ++i) {
      if (::waitpid(pid_, nullptr, WNOHANG) == pid_) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    ::kill(-pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
  }
  bool ok() const { return ok_; }

 private:
  pid_t pid_ = -1;
  bool ok_ = false;
};

}  // namespace vantage::ros
