// NodeIo's wall-clock ticker (the stall watchdog's), through a real ROS master this test
// starts on a free loopback port: ticks come on the spinner until the ticker is destroyed,
// its destruction waits for a tick in progress, and none runs after it. omniguide_ros once
// died at exit of a tick that ran after the objects it used were destroyed. And the clock
// requests' delivery to a simulator that subscribes after they were made (the lockstep's start).
#include "node_io.h"
#include "robot_handle.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <thread>

namespace omniguide::ros_adapter {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

NodeIo* g_io = nullptr;

// Waits (≤ `timeout`) until `done` holds; its last value.
template <class Predicate>
bool WaitFor(Predicate done, milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (!done() && Clock::now() < deadline) std::this_thread::sleep_for(milliseconds(2));
  return done();
}

TEST(NodeIoTickerTest, TicksOnTheSpinnerUntilDestroyedAndNeverAfter) {
  ASSERT_NE(g_io, nullptr);
  std::atomic<int> ticks{0};
  std::optional<NodeIo::Ticker> ticker = g_io->EveryWall(0.01, [&] { ++ticks; });
  ASSERT_TRUE(WaitFor([&] { return ticks.load() >= 3; }, milliseconds(5000)))
      << "the ticker did not tick 3 times at 100 Hz in 5 s";
  ticker.reset();
  const int at_destruction = ticks.load();
  std::this_thread::sleep_for(milliseconds(100));  // ten periods
  EXPECT_EQ(ticks.load(), at_destruction) << "a tick ran after the ticker was destroyed";
}

TEST(NodeIoTickerTest, DestructionWaitsForATickInProgress) {
  ASSERT_NE(g_io, nullptr);
  std::atomic<bool> started{false}, finished{false};
  std::optional<NodeIo::Ticker> ticker = g_io->EveryWall(0.01, [&] {
    if (started.exchange(true)) return;  // the first tick only
    std::this_thread::sleep_for(milliseconds(150));
    finished = true;
  });
  ASSERT_TRUE(WaitFor([&] { return started.load(); }, milliseconds(5000)));
  ASSERT_FALSE(finished.load());
  ticker.reset();  // the tick is sleeping: this must wait for it
  EXPECT_TRUE(finished.load()) << "the ticker's destructor returned while its tick still ran";
}

// The lockstep's start: the simulator holds t = 0 until the node's first clock request, so
// a request made before the simulator's subscription connected must still reach it.
TEST(ClockRequestTest, ARequestMadeBeforeTheSimulatorSubscribesReachesIt) {
  ASSERT_NE(g_io, nullptr);
  RosRobotOptions options;
  options.topics = {"/clock_request_test/image", "/clock_request_test/odometry",
                    "/clock_request_test/sonar", "/clock_request_test/cmd_vel",
                    "/clock_request_test/exposure"};
  options.inputs_topic = "";
  options.clock_request_topic = "clock_request";
  std::unique_ptr<RosRobotHandle> robot = MakeRosRobot(options);
  robot->Advance(0.01, 0.2);  // a sub-step: one request, 10 ms ahead, waited out in wall time
  SimOutputs simulator(*g_io, options.topics, /*wall_stamps=*/true, "/node_io_test/clock_request");
  ASSERT_TRUE(WaitFor([&] { return simulator.LatestRequest().count >= 1; }, milliseconds(5000)))
      << "the request made before the simulator subscribed never reached it";
  EXPECT_NE(simulator.LatestRequest().json.find("until_ns"), std::string::npos)
      << simulator.LatestRequest().json;
}

TEST(NodeIoTickerTest, AMovedTickerStillStopsOnce) {
  ASSERT_NE(g_io, nullptr);
  std::atomic<int> ticks{0};
  std::optional<NodeIo::Ticker> moved;
  {
    NodeIo::Ticker first = g_io->EveryWall(0.01, [&] { ++ticks; });
    moved.emplace(std::move(first));
  }  // the moved-from ticker's destruction must not stop the ticking
  EXPECT_TRUE(WaitFor([&] { return ticks.load() >= 3; }, milliseconds(5000)));
  moved.reset();
  const int at_destruction = ticks.load();
  std::this_thread::sleep_for(milliseconds(100));
  EXPECT_EQ(ticks.load(), at_destruction);
}

// A free TCP port on the loopback interface.
int FreePort() {
  const int s = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t length = sizeof(a);
  const bool ok = bind(s, reinterpret_cast<sockaddr*>(&a), sizeof(a)) == 0 &&
                  getsockname(s, reinterpret_cast<sockaddr*>(&a), &length) == 0;
  close(s);
  return ok ? ntohs(a.sin_port) : -1;
}

bool Accepts(int port) {
  const int s = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<uint16_t>(port));
  const bool ok = connect(s, reinterpret_cast<sockaddr*>(&a), sizeof(a)) == 0;
  close(s);
  return ok;
}

}  // namespace
}  // namespace omniguide::ros_adapter

int main(int argc, char** argv) {
  using namespace omniguide::ros_adapter;
  testing::InitGoogleTest(&argc, argv);
  if (testing::GTEST_FLAG(list_tests)) return RUN_ALL_TESTS();  // test discovery: no master

  const int port = FreePort();
  if (port <= 0) {
    std::fprintf(stderr, "node_io_test: no free loopback port\n");
    return 1;
  }
  char home_template[] = "/tmp/omniguide_node_io_test.XXXXXX";
  const char* home = mkdtemp(home_template);
  if (!home) {
    std::perror("node_io_test: mkdtemp");
    return 1;
  }
  const std::string uri = "http://127.0.0.1:" + std::to_string(port);
  setenv("ROS_MASTER_URI", uri.c_str(), 1);
  setenv("ROS_IP", "127.0.0.1", 1);
  setenv("ROS_HOME", home, 1);
  setenv("ROS_LOG_DIR", home, 1);
  const pid_t master = fork();
  if (master == 0) {
    prctl(PR_SET_PDEATHSIG, SIGTERM);  // no master left behind if the test dies
    if (freopen("/dev/null", "w", stdout) == nullptr ||
        freopen("/dev/null", "w", stderr) == nullptr) {
      _exit(127);
    }
    const std::string port_text = std::to_string(port);
    execlp("rosmaster", "rosmaster", "--core", "-p", port_text.c_str(),
           static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 1;
  if (master < 0) {
    std::perror("node_io_test: fork");
  } else if (!WaitFor([&] { return Accepts(port); }, milliseconds(20000))) {
    std::fprintf(stderr, "node_io_test: rosmaster on port %d did not come up in 20 s\n", port);
  } else {
    char name[] = "node_io_test";
    char* ros_argv[] = {name, nullptr};
    int ros_argc = 1;
    {
      NodeIo io(ros_argc, ros_argv, "node_io_test", 2);
      g_io = &io;
      status = RUN_ALL_TESTS();
      g_io = nullptr;
    }
  }
  if (master > 0) {
    kill(master, SIGINT);
    waitpid(master, nullptr, 0);
  }
  std::error_code ignored;
  std::filesystem::remove_all(home, ignored);
  return status;
}
