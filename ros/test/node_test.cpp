// canopy_ros_node end to end (ctest label `ros`): a ROS master on a free loopback port, the
// node, and this test as a ROS node that publishes a forest map, odometry and a goal, times
// the first trajectory, checks every trajectory with canopy::verify_plan, sends one bad
// message of each kind (twice), and stops everything it started. Also replays the authors'
// forest bag (skipped without ../shared/data/reference) and checks the launch file.
//
// Logs (roscore, the node, rosbag) stay in <build>/ros-test/<pid>/ when a test fails or
// CANOPY_ROS_TEST_KEEP_LOGS is set.
//
// Every process started here runs in its own process group with standard input closed and an
// environment variable naming this run; teardown stops the groups and then checks /proc that
// no process of this run is left (killing stragglers by pid).
#include <arpa/inet.h>
#include <dirent.h>
#include <fcntl.h>
#include <geometry_msgs/PoseStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <netinet/in.h>
#include <ros/ros.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <trajectory_msgs/MultiDOFJointTrajectory.h>
#include <unistd.h>
#include <visualization_msgs/MarkerArray.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr const char* kLattice = CANOPY_SOURCE_DIR "/data/lattices/test2d.yaml";
constexpr double kReplanPeriod = 0.25;  // [s] canopy's default mission
constexpr double kRobotRadius = 0.25;   // [m] canopy's default mission
constexpr int kWatchdogSeconds = 150;   // below the ctest timeout: a hang still cleans up

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

bool wait_until(double seconds, const std::function<bool()>& done) {
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return done();
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string tail(const fs::path& p, std::size_t chars = 4000) {
  const std::string s = read_text(p);
  return s.size() > chars ? "..." + s.substr(s.size() - chars) : s;
}

int count_of(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

/// A port that was free on 127.0.0.1 a moment ago.
int free_loopback_port() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof a;
  int port = -1;
  if (fd >= 0 && bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
      getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0)
    port = ntohs(a.sin_port);
  if (fd >= 0) close(fd);
  return port;
}

/// The processes whose environment holds `entry` ("NAME=value"): what this run started.
std::vector<pid_t> processes_with(const std::string& entry) {
  std::vector<pid_t> out;
  DIR* d = opendir("/proc");
  if (!d) return out;
  while (dirent* e = readdir(d)) {
    char* end = nullptr;
    const long pid = std::strtol(e->d_name, &end, 10);
    if (*end != '\0' || pid <= 0 || pid == getpid()) continue;
    std::ifstream in(std::string("/proc/") + e->d_name + "/environ", std::ios::binary);
    std::string env((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    for (std::size_t at = 0; at < env.size();) {
      const std::size_t next = env.find('\0', at);
      if (env.compare(at, (next == std::string::npos ? env.size() : next) - at, entry) == 0) {
        out.push_back(static_cast<pid_t>(pid));
        break;
      }
      if (next == std::string::npos) break;
      at = next + 1;
    }
  }
  closedir(d);
  return out;
}

/// A child in its own session and process group, standard input closed (/dev/null), standard
/// output and error into `log`.
class Process {
 public:
  Process(const std::vector<std::string>& argv, const fs::path& log) : log_(log) {
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    const int null_fd = open("/dev/null", O_RDONLY | O_CLOEXEC);
    const int log_fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    pid_ = fork();
    if (pid_ == 0) {
      setsid();
      dup2(null_fd, 0);
      dup2(log_fd, 1);
      dup2(log_fd, 2);
      execvp(args[0], args.data());
      _exit(127);
    }
    close(null_fd);
    close(log_fd);
  }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;
  ~Process() { stop(SIGKILL, 5); }

  pid_t pid() const { return pid_; }
  const fs::path& log() const { return log_; }

  bool running() {
    if (pid_ <= 0 || exited_) return false;
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      exited_ = true;
      status_ = status;
    }
    return !exited_;
  }

  /// Sends `sig` to the process group, waits up to `timeout` s, then SIGKILLs the group.
  /// Returns the exit status (as waitpid reports it).
  int stop(int sig = SIGINT, double timeout = 10) {
    if (pid_ <= 0) return -1;
    if (running()) {
      kill(-pid_, sig);
      const auto start = Clock::now();
      while (running() && seconds_since(start) < timeout) std::this_thread::sleep_for(std::chrono::milliseconds(20));
      if (running()) {
        kill(-pid_, SIGKILL);
        waitpid(pid_, &status_, 0);
        exited_ = true;
      }
    }
    kill(-pid_, SIGKILL);  // anything the child left in its group
    return status_;
  }

 private:
  pid_t pid_ = -1;
  fs::path log_;
  bool exited_ = false;
  int status_ = -1;
};

/// Trajectories of one topic with their arrival times.
class TrajectoryRecorder {
 public:
  struct Received {
    Clock::time_point at;
    trajectory_msgs::MultiDOFJointTrajectory msg;
  };
  TrajectoryRecorder(ros::NodeHandle& nh, const std::string& topic)
      : sub_(nh.subscribe(topic, 100, &TrajectoryRecorder::on_message, this)) {}
  std::size_t count() const {
    std::lock_guard<std::mutex> lk(mu_);
    return received_.size();
  }
  std::vector<Received> received() const {
    std::lock_guard<std::mutex> lk(mu_);
    return received_;
  }
  const ros::Subscriber& subscriber() const { return sub_; }

 private:
  void on_message(const trajectory_msgs::MultiDOFJointTrajectory::ConstPtr& m) {
    const auto now = Clock::now();
    std::lock_guard<std::mutex> lk(mu_);
    received_.push_back({now, *m});
  }
  mutable std::mutex mu_;
  std::vector<Received> received_;
  ros::Subscriber sub_;
};

std::vector<canopy_ros::TrajectoryPoint> points_of(const trajectory_msgs::MultiDOFJointTrajectory& m) {
  std::vector<canopy_ros::TrajectoryPoint> out;
  for (const auto& p : m.points) {
    canopy_ros::TrajectoryPoint q;
    q.time_from_start = p.time_from_start.toSec();
    q.position = {p.transforms.at(0).translation.x, p.transforms.at(0).translation.y, p.transforms.at(0).translation.z};
    q.velocity = {p.velocities.at(0).linear.x, p.velocities.at(0).linear.y, p.velocities.at(0).linear.z};
    q.acceleration = {p.accelerations.at(0).linear.x, p.accelerations.at(0).linear.y, p.accelerations.at(0).linear.z};
    out.push_back(q);
  }
  return out;
}

nav_msgs::OccupancyGrid grid_message(const canopy_ros::test::ForestMap& m, const std::string& frame) {
  nav_msgs::OccupancyGrid g;
  g.header.frame_id = frame;
  g.header.stamp = ros::Time::now();
  g.info.resolution = static_cast<float>(m.resolution);
  g.info.width = static_cast<std::uint32_t>(m.width);
  g.info.height = static_cast<std::uint32_t>(m.height);
  g.info.origin.position.x = m.origin_x;
  g.info.origin.position.y = m.origin_y;
  g.info.origin.orientation.w = 1;
  g.data = m.data;
  return g;
}

nav_msgs::Odometry odometry_at(double x, double y, const std::string& frame) {
  nav_msgs::Odometry o;
  o.header.frame_id = frame;
  o.header.stamp = ros::Time::now();
  o.child_frame_id = "base_link";
  o.pose.pose.position.x = x;
  o.pose.pose.position.y = y;
  o.pose.pose.position.z = 1.0;
  o.pose.pose.orientation.w = 1;
  return o;
}

geometry_msgs::PoseStamped goal_at(double x, double y, const std::string& frame) {
  geometry_msgs::PoseStamped g;
  g.header.frame_id = frame;
  g.header.stamp = ros::Time::now();
  g.pose.position.x = x;
  g.pose.position.y = y;
  g.pose.position.z = 1.0;
  g.pose.orientation.w = 1;
  return g;
}

/// One ROS master for the suite, this process as a ROS node, and the cleanup check.
class RosNode : public ::testing::Test {
 public:
  static void SetUpTestSuite() {
    run_dir_ = fs::path(CANOPY_BINARY_DIR) / "ros-test" / std::to_string(getpid());
    fs::create_directories(run_dir_ / "log");
    marker_ = "CANOPY_ROS_TEST_RUN=" + std::to_string(getpid()) + "-" +
              std::to_string(std::chrono::system_clock::now().time_since_epoch().count());
    const int port = free_loopback_port();
    ASSERT_GT(port, 0) << "no free port on 127.0.0.1";
    uri_ = "http://127.0.0.1:" + std::to_string(port);
    setenv("ROS_MASTER_URI", uri_.c_str(), 1);
    setenv("ROS_IP", "127.0.0.1", 1);
    unsetenv("ROS_HOSTNAME");
    unsetenv("ROS_NAMESPACE");
    setenv("ROS_HOME", run_dir_.c_str(), 1);
    setenv("ROS_LOG_DIR", (run_dir_ / "log").c_str(), 1);
    setenv("CANOPY_CACHE_DIR", CANOPY_BINARY_DIR "/lattice-cache", 1);
    setenv("ROSCONSOLE_STDOUT_LINE_BUFFERED", "1", 1);  // the node's log file is read while it runs
    const std::size_t eq = marker_.find('=');
    setenv(marker_.substr(0, eq).c_str(), marker_.substr(eq + 1).c_str(), 1);
    start_watchdog();

    master_ = new Process({"roscore", "-p", std::to_string(port)}, run_dir_ / "roscore.log");
    ros::M_string remappings{{"__master", uri_}, {"__ip", "127.0.0.1"}};
    ros::init(remappings, "canopy_ros_test", ros::init_options::NoSigintHandler | ros::init_options::AnonymousName);
    const bool up = wait_until(30, [] { return ros::master::check() || !master_->running(); });
    ASSERT_TRUE(up && master_->running()) << "roscore did not start on " << uri_
                                          << " (scripts/setup.sh installs python3-roslaunch):\n"
                                          << tail(master_->log());
    spinner_ = new ros::AsyncSpinner(2);
    spinner_->start();
  }

  static void TearDownTestSuite() {
    if (spinner_) spinner_->stop();
    delete spinner_;
    spinner_ = nullptr;
    if (ros::isStarted()) ros::shutdown();
    if (master_) {
      master_->stop(SIGINT, 15);
      delete master_;
      master_ = nullptr;
    }
    // Nothing of this run may be left (roslaunch starts rosmaster and rosout in their own
    // sessions; SIGINT to roscore stops them, this makes sure).
    std::vector<pid_t> left;
    wait_until(10, [&] { return (left = processes_with(marker_)).empty(); });
    for (pid_t p : left) kill(p, SIGKILL);
    EXPECT_TRUE(left.empty()) << left.size() << " process(es) of this run were left over and killed";
    stop_watchdog();
    if (!::testing::UnitTest::GetInstance()->Failed() && !std::getenv("CANOPY_ROS_TEST_KEEP_LOGS")) {
      std::error_code ec;
      fs::remove_all(run_dir_, ec);
    } else {
      std::fprintf(stderr, "logs of this run: %s\n", run_dir_.c_str());
    }
  }

 protected:
  static fs::path log_path(const std::string& name) { return run_dir_ / name; }
  static std::string node_exe() { return CANOPY_ROS_NODE_EXE; }

 private:
  static void start_watchdog() {
    watchdog_ = new std::thread([] {
      std::unique_lock<std::mutex> lk(watchdog_mu_);
      if (watchdog_cv_.wait_for(lk, std::chrono::seconds(kWatchdogSeconds), [] { return watchdog_done_; })) return;
      std::fprintf(stderr, "FAILED: the ROS test hung for %d s; killing what it started (logs: %s)\n", kWatchdogSeconds,
                   run_dir_.c_str());
      for (pid_t p : processes_with(marker_)) kill(p, SIGKILL);
      std::_Exit(1);
    });
  }
  static void stop_watchdog() {
    {
      std::lock_guard<std::mutex> lk(watchdog_mu_);
      watchdog_done_ = true;
    }
    watchdog_cv_.notify_all();
    if (watchdog_) watchdog_->join();
    delete watchdog_;
    watchdog_ = nullptr;
  }

  static inline fs::path run_dir_;
  static inline std::string marker_, uri_;
  static inline Process* master_ = nullptr;
  static inline ros::AsyncSpinner* spinner_ = nullptr;
  static inline std::thread* watchdog_ = nullptr;
  static inline std::mutex watchdog_mu_;
  static inline std::condition_variable watchdog_cv_;
  static inline bool watchdog_done_ = false;
};

TEST_F(RosNode, FliesAForestMapInTimeAndSurvivesBadMessages) {
  const canopy_ros::test::ForestMap map = canopy_ros::test::forest_map(3);
  Process node({node_exe(), "__name:=canopy", std::string("_lattices:=[") + kLattice + "]"}, log_path("node.log"));
  ros::NodeHandle nh;
  TrajectoryRecorder trajectories(nh, "/canopy/trajectory");
  ros::Publisher map_pub = nh.advertise<nav_msgs::OccupancyGrid>("/map", 1, /*latch=*/true);
  ros::Publisher odom_pub = nh.advertise<nav_msgs::Odometry>("/odom", 10);
  ros::Publisher goal_pub = nh.advertise<geometry_msgs::PoseStamped>("/goal", 10);
  // The node subscribes once its planner is built (the test lattice builds in about a second
  // the first time, then comes from the cache).
  ASSERT_TRUE(wait_until(60, [&] {
    return !node.running() || (map_pub.getNumSubscribers() > 0 && odom_pub.getNumSubscribers() > 0 &&
                               goal_pub.getNumSubscribers() > 0 && trajectories.subscriber().getNumPublishers() > 0);
  }) && node.running()) << "the node did not come up:\n" << tail(node.log());

  map_pub.publish(grid_message(map, "map"));
  odom_pub.publish(odometry_at(map.start_x, map.start_y, "map"));
  goal_pub.publish(goal_at(map.goal_x, map.goal_y, "map"));
  const Clock::time_point sent = Clock::now();
  ASSERT_TRUE(wait_until(10, [&] { return trajectories.count() >= 1; })) << "no trajectory:\n" << tail(node.log());
  const double first_ms = std::chrono::duration<double, std::milli>(trajectories.received().front().at - sent).count();
  std::printf("first trajectory %.1f ms after map, odometry and goal were sent (replan period %.0f ms)\n", first_ms,
              kReplanPeriod * 1000);
  RecordProperty("first_trajectory_ms", std::to_string(first_ms));
  EXPECT_LT(first_ms, kReplanPeriod * 1000) << "the first trajectory came later than one replan period";

  // Two seconds of flight: every trajectory passes the independent check, consecutive ones
  // agree where they overlap (the committed part never changes), and the robot moves.
  ASSERT_TRUE(wait_until(10, [&] { return trajectories.count() >= 9; })) << tail(node.log());
  const auto flown = trajectories.received();
  for (std::size_t i = 0; i < flown.size(); ++i) {
    const auto& m = flown[i].msg;
    EXPECT_EQ(m.header.frame_id, "map");
    ASSERT_EQ(m.joint_names.size(), 1u);
    const auto check = canopy_ros::test::check_trajectory(map, points_of(m), kRobotRadius, kLattice, i == 0, map.start_x,
                                                          map.start_y);
    EXPECT_TRUE(check.ok) << "trajectory " << i << ":\n" << check.report;
    if (i == 0) continue;
    const auto& prev = flown[i - 1].msg;
    const double dt = (m.header.stamp - prev.header.stamp).toSec();
    EXPECT_NEAR(dt, kReplanPeriod, 1e-6) << "cycles are one replan period apart";
    for (const auto& p : prev.points)
      if (std::abs(p.time_from_start.toSec() - dt) < 1e-6) {
        EXPECT_NEAR(p.transforms[0].translation.x, m.points[0].transforms[0].translation.x, 1e-5);
        EXPECT_NEAR(p.transforms[0].translation.y, m.points[0].transforms[0].translation.y, 1e-5);
      }
  }
  const auto& latest = flown.back().msg.points.front().transforms[0].translation;
  EXPECT_GT(std::hypot(latest.x - map.start_x, latest.y - map.start_y), 1.0) << "the robot does not move";

  // One bad message of each kind, twice: each reported once, all ignored.
  nav_msgs::OccupancyGrid short_map = grid_message(map, "map");
  short_map.data.pop_back();
  nav_msgs::Odometry nan_odom = odometry_at(map.start_x, map.start_y, "map");
  nan_odom.pose.pose.position.x = std::numeric_limits<double>::quiet_NaN();
  for (int twice = 0; twice < 2; ++twice) {
    map_pub.publish(short_map);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    map_pub.publish(grid_message(map, "odom"));
    odom_pub.publish(nan_odom);
    odom_pub.publish(odometry_at(map.start_x, map.start_y, "odom"));
    goal_pub.publish(goal_at(500, 500, "map"));                  // outside the map
    goal_pub.publish(goal_at(map.tree_x, map.tree_y, "map"));    // inside a tree
    goal_pub.publish(goal_at(map.goal_x, map.goal_y - 2, "odom"));  // another frame
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  const std::size_t before = trajectories.count();
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  EXPECT_TRUE(node.running()) << "the node died:\n" << tail(node.log());
  EXPECT_GE(trajectories.count(), before + 3) << "the node stopped publishing:\n" << tail(node.log());
  const auto after = trajectories.received().back().msg;
  const auto check = canopy_ros::test::check_trajectory(map, points_of(after), kRobotRadius, kLattice, false, 0, 0);
  EXPECT_TRUE(check.ok) << "after the bad messages:\n" << check.report;
  const std::string log = read_text(node.log());
  for (const char* kind : {"[map_size:", "[map_frame:", "[odometry_not_finite:", "[odometry_frame:", "[goal_outside_map:",
                           "[goal_in_obstacle:", "[goal_frame:"})
    EXPECT_EQ(count_of(log, kind), 1) << kind << " reported " << count_of(log, kind) << " times:\n" << tail(node.log());
  EXPECT_EQ(count_of(log, "mission ended"), 0) << "a bad goal changed the mission:\n" << tail(node.log());
  EXPECT_EQ(count_of(log, "mission from"), 1);

  const int status = node.stop(SIGINT, 10);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "exit status " << status << "\n" << tail(node.log());
}

TEST_F(RosNode, ReplaysTheAuthorsForestBag) {
  const fs::path bag = fs::path(CANOPY_REFERENCE_DIR) / "trees_dispersion_0.6.bag";
  const fs::path yaml = fs::path(CANOPY_REFERENCE_DIR) / "trees_dispersion_0.6.yaml";
  if (!fs::exists(bag) || !fs::exists(yaml)) GTEST_SKIP() << "reference data absent: " << bag;
  const canopy_ros::test::ForestMap map = canopy_ros::test::reference_map(yaml.string());  // the bag's cells
  Process node({node_exe(), "__name:=canopy_bag", std::string("_lattices:=[") + kLattice + "]"}, log_path("node_bag.log"));
  ros::NodeHandle nh;
  TrajectoryRecorder trajectories(nh, "/canopy_bag/trajectory");
  ros::Publisher odom_pub = nh.advertise<nav_msgs::Odometry>("/odom", 10);
  ros::Publisher goal_pub = nh.advertise<geometry_msgs::PoseStamped>("/goal", 10);
  ASSERT_TRUE(wait_until(60, [&] {
    return !node.running() || (odom_pub.getNumSubscribers() > 0 && goal_pub.getNumSubscribers() > 0 &&
                               trajectories.subscriber().getNumPublishers() > 0);
  }) && node.running()) << tail(node.log());
  odom_pub.publish(odometry_at(map.start_x, map.start_y, "map"));
  goal_pub.publish(goal_at(map.goal_x, map.goal_y, "map"));
  Process play({"rosbag", "play", "--quiet", "--keep-alive", bag.string()}, log_path("rosbag.log"));
  ASSERT_TRUE(wait_until(20, [&] { return trajectories.count() >= 6; }))
      << "no trajectories from the bag's map:\n" << tail(node.log()) << "\nrosbag:\n" << tail(play.log());
  const auto got = trajectories.received();
  for (std::size_t i = 0; i < got.size(); ++i) {
    const auto check = canopy_ros::test::check_trajectory(map, points_of(got[i].msg), kRobotRadius, kLattice, i == 0,
                                                          map.start_x, map.start_y);
    EXPECT_TRUE(check.ok) << "trajectory " << i << ":\n" << check.report;
  }
  EXPECT_EQ(count_of(read_text(node.log()), "[map_"), 0) << "the bag's VoxelMap was rejected:\n" << tail(node.log());
  play.stop(SIGINT, 10);
  node.stop(SIGINT, 10);
}

TEST_F(RosNode, LaunchFileStartsTheNodeOfTheBuildTree) {
  // roslaunch resolves package canopy_ros through ROS_PACKAGE_PATH to the build tree's copy.
  const std::string pkg = std::string(CANOPY_BINARY_DIR) + "/ros";
  const std::string cmd = "ROS_PACKAGE_PATH=" + pkg + " roslaunch --args /canopy " + pkg + "/launch/canopy.launch 2>&1 </dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  const int status = pclose(p);
  EXPECT_EQ(WEXITSTATUS(status), 0) << out;
  EXPECT_NE(out.find(node_exe()), std::string::npos) << out;
  EXPECT_NE(out.find("goal:=/move_base_simple/goal"), std::string::npos) << out;
}

}  // namespace
