// Issue 14, item 3: saves survive being killed. A child process rewrites a map, a calibration
// and a figure directory in a loop, alternating two versions; the parent SIGKILLs it at a
// random moment, many times, and after each kill every file must be the old version or the
// new one, byte for byte, and load. Never empty, never a mixture.
#include <poll.h>
#include <signal.h>
#include <sys/inotify.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "gtest/gtest.h"
#include "omniguide/app/support.h"
#include "omniguide/calib/calibration_io.h"
#include "omniguide/core/text_io.h"
#include "omniguide/nav/path_map.h"
#include "testing/perception_rig.h"
#include "testing/test_support.h"

namespace omniguide {
namespace {

namespace fs = std::filesystem;

/// Kills per file kind: the 200; a quarter under the sanitizers (same code paths).
int KillCount() { return testing::SampleStride() > 1 ? 50 : 200; }

/// One kind of save: `write(version)` saves version 0 or 1 of every file it owns; `check`
/// says whether the files on disk are each one of the two versions and load.
struct SaveKind {
  std::string name;
  std::function<Status(int version)> write;
  std::function<::testing::AssertionResult()> check;
};

/// A map of `nodes` nodes along a straight route, with the shipped camera's text (as a taught
/// map carries it), so the file is a realistic size.
nav::PathMap MapWithNodes(int nodes, const std::string& camera_yaml) {
  nav::PathMap map;
  map.camera_yaml = camera_yaml;
  map.odometer_coefficients_m = {0.0, 0.01, -0.002};
  for (int i = 0; i < nodes; ++i) {
    nav::PathNode node;
    node.type = i == 0           ? nav::NodeType::kStart
                : i == nodes - 1 ? nav::NodeType::kEnd
                                 : nav::NodeType::kGeneral;
    node.position = {0.5 * i, 0.01 * (i % 7)};
    node.travelled = 0.5 * i;
    node.guide_distance = 1.0 + 0.001 * i;
    map.nodes.push_back(node);
    map.guide_line.push_back({node.position, 0.0, 0.01 * (i % 5), 1.0});
    map.truth_path.push_back(node.position);
  }
  map.planned = map.nodes;
  return map;
}

::testing::AssertionResult IsOneOf(const fs::path& path, const std::string& a,
                                   const std::string& b) {
  const Expected<std::string> text = ReadFile(path);
  if (!text) return ::testing::AssertionFailure() << text.error().message;
  if (text->empty()) return ::testing::AssertionFailure() << path << " is empty";
  if (*text != a && *text != b) {
    return ::testing::AssertionFailure()
           << path << " is neither version (" << text->size() << " bytes; the versions have "
           << a.size() << " and " << b.size() << ")";
  }
  return ::testing::AssertionSuccess();
}

/// Temporaries a killed writer left in `dir`.
int Temporaries(const fs::path& dir) {
  int count = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    count += entry.path().filename().string().find(".tmp-") != std::string::npos;
  }
  return count;
}

/// Waits (at most `timeout_us`) until a file is created in the directory `watch` (an inotify
/// descriptor watching IN_CREATE) reports; true if one was.
bool AwaitCreation(int watch, double timeout_us) {
  pollfd ready{watch, POLLIN, 0};
  if (::poll(&ready, 1, static_cast<int>(std::ceil(timeout_us / 1000.0))) <= 0) return false;
  alignas(inotify_event) char events[4096];
  return ::read(watch, events, sizeof events) > 0;
}

/// Runs `kind.write` alternately with versions 0 and 1 in a child, kills it, checks; `kills`
/// times, and on (up to 5 × kills in all) until a tenth of them caught the child mid-write.
/// Every other kill comes after a random delay in [0, 2 × one write's duration], anywhere in
/// a save; the others as soon as a save's temporary appears, so that kills land mid-write
/// however much of a save is spent before its temporary exists (serialising a map, slower
/// under the sanitizers and load). Returns how many kills caught the child mid-write (a
/// temporary was left behind); *done is how many in all.
int KillWhileWriting(const SaveKind& kind, const fs::path& dir, int kills, std::mt19937& rng,
                     int* done) {
  // Both versions once, in this process: the file exists before the first kill, and the time
  // of one write sets the range of the kill moments.
  const auto start = std::chrono::steady_clock::now();
  EXPECT_TRUE(kind.write(1).ok());
  EXPECT_TRUE(kind.write(0).ok());
  const double write_us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count() /
      2.0;
  std::uniform_real_distribution<double> delay_us(0.0, 2.0 * write_us);
  const int watch = ::inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
  EXPECT_GE(watch, 0) << "inotify_init1 failed";
  if (watch < 0) return 0;
  const struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } close_watch{watch};
  EXPECT_GE(::inotify_add_watch(watch, dir.c_str(), IN_CREATE), 0) << "inotify_add_watch failed";
  int mid_write = 0;
  *done = 0;
  for (int k = 0; k < kills || (mid_write < kills / 10 && k < 5 * kills); ++k) {
    *done = k + 1;
    // The delay counts from when the child starts writing: forking a sanitizer build under
    // load can take longer than a write, and kills before the first write prove nothing.
    int ready[2];
    if (::pipe(ready) != 0) {
      ADD_FAILURE() << "pipe failed";
      return mid_write;
    }
    // Creations seen so far belong to earlier writers: the next kill waits for this one's.
    alignas(inotify_event) char stale[4096];
    while (::read(watch, stale, sizeof stale) > 0) {
    }
    const pid_t child = ::fork();
    if (child == 0) {
      ::close(ready[0]);
      const char go = 1;
      if (::write(ready[1], &go, 1) != 1) ::_exit(4);
      for (int version = 1;; version ^= 1) {
        if (!kind.write(version).ok()) ::_exit(3);
      }
    }
    ::close(ready[1]);
    EXPECT_GT(child, 0) << "fork failed";
    if (child <= 0) {
      ::close(ready[0]);
      return mid_write;
    }
    char go = 0;
    EXPECT_EQ(::read(ready[0], &go, 1), 1) << kind.name << ": the writer never started";
    ::close(ready[0]);
    if (k % 2 == 0) {
      std::this_thread::sleep_for(std::chrono::duration<double, std::micro>(delay_us(rng)));
    } else {
      AwaitCreation(watch, 4.0 * write_us);
    }
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)
        << kind.name << ": the writer ended on its own (status " << status << ")";
    mid_write += Temporaries(dir) > 0;
    const ::testing::AssertionResult ok = kind.check();
    EXPECT_TRUE(ok) << kind.name << ", kill " << k + 1;
    if (!ok) return mid_write;
  }
  // The next save clears what the killed writers left.
  EXPECT_TRUE(kind.write(0).ok());
  EXPECT_EQ(Temporaries(dir), 0) << kind.name << ": temporaries left behind";
  EXPECT_TRUE(kind.check());
  return mid_write;
}

class CrashSafeSaveTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("omniguide_crash_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  void Run(const SaveKind& kind) {
    std::mt19937 rng(14);
    const int kills = KillCount();
    int done = 0;
    const int mid_write = KillWhileWriting(kind, dir_, kills, rng, &done);
    if (!HasFailure()) {
      std::printf("%s: %d kills, %d of them mid-write, 0 torn or empty files\n", kind.name.c_str(),
                  done, mid_write);
    }
    EXPECT_GE(done, kills) << kind.name;
    // The kills must land in writes, or this proves nothing.
    EXPECT_GE(mid_write, kills / 10) << kind.name;
  }
  fs::path dir_;
};

TEST_F(CrashSafeSaveTest, MapIsOldOrNewAfterEveryKill) {
  const std::string camera_yaml = *ReadFile(testing::SourcePath("config/thesis_camera.yaml"));
  const std::array<nav::PathMap, 2> maps = {MapWithNodes(400, camera_yaml),
                                            MapWithNodes(600, camera_yaml)};
  const std::array<std::string, 2> texts = {nav::ToJson(maps[0]), nav::ToJson(maps[1])};
  const fs::path file = dir_ / "map.json";
  Run({"map.json", [&](int v) { return nav::SaveMap(maps[v], file); },
       [&]() -> ::testing::AssertionResult {
         if (::testing::AssertionResult r = IsOneOf(file, texts[0], texts[1]); !r) return r;
         const Expected<nav::PathMap> loaded = nav::LoadMap(file);
         if (!loaded) return ::testing::AssertionFailure() << loaded.error().message;
         return ::testing::AssertionSuccess();
       }});
}

TEST_F(CrashSafeSaveTest, CalibrationIsOldOrNewAfterEveryKill) {
  std::array<calib::CameraCalibration, 2> calibrations;
  const optics::TwoMirrorCameraConfig built = testing::AsBuiltThesisConfig();
  for (int v = 0; v < 2; ++v) {
    calibrations[v].width = 1600;
    calibrations[v].height = 1200;
    calibrations[v].mirror1 = built.mirror1;
    calibrations[v].mirror2 = built.mirror2;
    calibrations[v].model = built;
  }
  calibrations[1].model->principal_point += Eigen::Vector2d(0.75, -0.5);
  const std::array<std::string, 2> texts = {calib::ToCalibrationYaml(calibrations[0]),
                                            calib::ToCalibrationYaml(calibrations[1])};
  ASSERT_NE(texts[0], texts[1]);
  const fs::path file = dir_ / "calibration.yaml";
  Run({"calibration.yaml", [&](int v) { return calib::SaveCalibrationYaml(file, calibrations[v]); },
       [&]() -> ::testing::AssertionResult {
         if (::testing::AssertionResult r = IsOneOf(file, texts[0], texts[1]); !r) return r;
         const Expected<calib::CameraCalibration> loaded = calib::LoadCalibrationYaml(file);
         if (!loaded) return ::testing::AssertionFailure() << loaded.error().message;
         return ::testing::AssertionSuccess();
       }});
}

TEST_F(CrashSafeSaveTest, FigureDirectoryFilesAreOldOrNewAfterEveryKill) {
  // Six figures of two versions each, noisy so PNG cannot squeeze them to nothing.
  constexpr int kFigures = 6;
  std::array<std::vector<cv::Mat>, 2> images;
  cv::RNG noise(14);
  for (int v = 0; v < 2; ++v) {
    for (int f = 0; f < kFigures; ++f) {
      cv::Mat image(180 + 20 * v, 240, CV_8UC3);
      noise.fill(image, cv::RNG::UNIFORM, 0, 256);
      images[v].push_back(image);
    }
  }
  std::array<std::vector<std::string>, 2> encoded;
  for (int v = 0; v < 2; ++v) {
    for (const cv::Mat& image : images[v]) {
      std::vector<uchar> bytes;
      ASSERT_TRUE(cv::imencode(".png", image, bytes, {cv::IMWRITE_PNG_COMPRESSION, 6}));
      encoded[v].emplace_back(bytes.begin(), bytes.end());
    }
  }
  const auto figure = [&](int f) { return dir_ / ("figure_" + std::to_string(f) + ".png"); };
  Run({"figure directory",
       [&](int v) {
         for (int f = 0; f < kFigures; ++f) {
           if (Status s = app::support::WriteImage(figure(f).string(), images[v][f]); !s) return s;
         }
         return Status::Ok();
       },
       [&]() -> ::testing::AssertionResult {
         for (int f = 0; f < kFigures; ++f) {
           if (::testing::AssertionResult r = IsOneOf(figure(f), encoded[0][f], encoded[1][f]); !r)
             return r;
           if (cv::imread(figure(f).string(), cv::IMREAD_COLOR).empty())
             return ::testing::AssertionFailure() << figure(f) << " does not decode";
         }
         return ::testing::AssertionSuccess();
       }});
}

}  // namespace
}  // namespace omniguide
