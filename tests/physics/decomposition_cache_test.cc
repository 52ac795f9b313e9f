#include "bigrasp/physics/internal/decomposition_cache.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "bigrasp/physics/convex_decomposition.h"

namespace bigrasp::physics::internal {
namespace {

namespace fs = std::filesystem;

std::string MugPath() { return std::string(BIGRASP_SOURCE_DIR) + "/assets/objects/mug.obj"; }

// A fresh directory under the build tree, removed first.
std::string FreshDir(const std::string& name) {
  const std::string dir = std::string(BIGRASP_BINARY_DIR) + "/decomposition_cache_test/" + name +
                          "." + std::to_string(::getpid());
  fs::remove_all(dir);
  return dir;
}

std::vector<TriangleMesh> TwoPieces() {
  return {MakeBoxMesh(Eigen::Vector3d(0.01, 0.02, 0.03)),
          MakeBoxMesh(Eigen::Vector3d(0.005, 0.005, 0.005))};
}

void ExpectSamePieces(const std::vector<TriangleMesh>& a, const std::vector<TriangleMesh>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].vertices.size(), b[i].vertices.size());
    ASSERT_EQ(a[i].triangles.size(), b[i].triangles.size());
    for (size_t k = 0; k < a[i].vertices.size(); ++k) {
      EXPECT_EQ(a[i].vertices[k], b[i].vertices[k]);
    }
    for (size_t k = 0; k < a[i].triangles.size(); ++k) {
      EXPECT_EQ(a[i].triangles[k], b[i].triangles[k]);
    }
  }
}

// Sets an environment variable for the scope of one test, restoring the old value.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    const char* old = std::getenv(name);
    had_ = old != nullptr;
    if (had_) old_ = old;
    if (value == nullptr) {
      ::unsetenv(name);
    } else {
      ::setenv(name, value, 1);
    }
  }
  ~ScopedEnv() {
    if (had_) {
      ::setenv(name_, old_.c_str(), 1);
    } else {
      ::unsetenv(name_);
    }
  }

 private:
  const char* name_;
  bool had_ = false;
  std::string old_;
};

TEST(DecompositionCacheTest, DirectoryFollowsTheEnvironment) {
  ScopedEnv own("BIGRASP_CACHE_DIR", "/tmp/own");
  ScopedEnv xdg("XDG_CACHE_HOME", "/tmp/xdg");
  ScopedEnv home("HOME", "/tmp/home");
  EXPECT_EQ(DecompositionCacheDir(), "/tmp/own");
  ::setenv("BIGRASP_CACHE_DIR", "", 1);
  EXPECT_EQ(DecompositionCacheDir(), "/tmp/xdg/bigrasp");
  ::unsetenv("XDG_CACHE_HOME");
  EXPECT_EQ(DecompositionCacheDir(), "/tmp/home/.cache/bigrasp");
  ::unsetenv("HOME");
  EXPECT_EQ(DecompositionCacheDir(), "");
}

TEST(DecompositionCacheTest, WrittenEntryReadsBackAndOtherKeysMiss) {
  const std::string dir = FreshDir("round_trip");
  EXPECT_FALSE(ReadCachedDecomposition(dir, 42).has_value());
  std::string why;
  ASSERT_TRUE(WriteCachedDecomposition(dir, 42, TwoPieces(), &why)) << why;
  const auto read = ReadCachedDecomposition(dir, 42);
  ASSERT_TRUE(read.has_value());
  ExpectSamePieces(*read, TwoPieces());
  EXPECT_FALSE(ReadCachedDecomposition(dir, 43).has_value());
  // An entry renamed to another key's file is refused: the key is in the header.
  fs::copy_file(DecompositionCachePath(dir, 42), DecompositionCachePath(dir, 43));
  EXPECT_FALSE(ReadCachedDecomposition(dir, 43).has_value());
}

TEST(DecompositionCacheTest, CorruptOrTruncatedEntryIsRefused) {
  const std::string dir = FreshDir("corrupt");
  std::string why;
  ASSERT_TRUE(WriteCachedDecomposition(dir, 7, TwoPieces(), &why)) << why;
  const std::string path = DecompositionCachePath(dir, 7);
  const auto size = fs::file_size(path);
  {
    // One byte of the payload changed: the checksum differs.
    std::fstream file(path, std::ios::in | std::ios::out | std::ios::binary);
    file.seekp(static_cast<std::streamoff>(size) - 5);
    file.put('\x5a');
  }
  EXPECT_FALSE(ReadCachedDecomposition(dir, 7).has_value());
  ASSERT_TRUE(WriteCachedDecomposition(dir, 7, TwoPieces(), &why)) << why;
  ASSERT_TRUE(ReadCachedDecomposition(dir, 7).has_value());
  fs::resize_file(path, size - 1);
  EXPECT_FALSE(ReadCachedDecomposition(dir, 7).has_value());
  fs::resize_file(path, 10);
  EXPECT_FALSE(ReadCachedDecomposition(dir, 7).has_value());
  std::ofstream(path, std::ios::trunc).close();
  EXPECT_FALSE(ReadCachedDecomposition(dir, 7).has_value());
}

TEST(DecompositionCacheTest, ConcurrentWritersLeaveOneValidEntry) {
  const std::string dir = FreshDir("concurrent");
  // Eight threads write the same entry, again and again, while four read it.
  std::vector<TriangleMesh> pieces = TwoPieces();
  for (int i = 0; i < 50; ++i) pieces.push_back(MakeBoxMesh(Eigen::Vector3d(0.01, 0.01, i + 1)));
  std::vector<std::thread> threads;
  std::vector<int> failures(12, 0), invalid_reads(12, 0);
  for (int t = 0; t < 12; ++t) {
    threads.emplace_back([&, t] {
      for (int round = 0; round < 20; ++round) {
        if (t < 8) {
          std::string why;
          failures[t] += WriteCachedDecomposition(dir, 99, pieces, &why) ? 0 : 1;
        } else {
          const auto read = ReadCachedDecomposition(dir, 99);
          // Absent before the first rename; whole and equal afterwards.
          if (read && read->size() != pieces.size()) ++invalid_reads[t];
        }
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  for (int t = 0; t < 12; ++t) {
    EXPECT_EQ(failures[t], 0) << t;
    EXPECT_EQ(invalid_reads[t], 0) << t;
  }
  const auto read = ReadCachedDecomposition(dir, 99);
  ASSERT_TRUE(read.has_value());
  ExpectSamePieces(*read, pieces);
  // No temporary file is left behind.
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    ++files;
    EXPECT_EQ(entry.path().string(), DecompositionCachePath(dir, 99));
  }
  EXPECT_EQ(files, 1);
}

TEST(DecompositionCacheTest, SecondLoadReadsTheEntryAndACorruptOneIsRecomputed) {
  if (!std::ifstream(MugPath())) GTEST_SKIP() << MugPath() << " not checked in";
  const std::string dir = FreshDir("decompose");
  ScopedEnv env("BIGRASP_CACHE_DIR", dir.c_str());
  const TriangleMesh mug = LoadTriangleMesh(MugPath());
  ConvexDecompositionOptions options;
  options.concavity_fraction = 0.0125;  // a key no other test uses
  forget_decompositions_in_memory = true;
  const ConvexDecomposition first = DecomposeConvex(mug, options);
  EXPECT_EQ(first.source, DecompositionSource::kComputed);
  const std::string path = DecompositionCachePath(dir, first.content_hash);
  ASSERT_TRUE(fs::exists(path));

  forget_decompositions_in_memory = true;
  const ConvexDecomposition second = DecomposeConvex(mug, options);
  EXPECT_EQ(second.source, DecompositionSource::kDiskCache);
  ExpectSamePieces(second.pieces, first.pieces);
  EXPECT_EQ(DecomposeConvex(mug, options).source, DecompositionSource::kMemoryCache);

  // Another limit is another entry.
  ConvexDecompositionOptions other = options;
  other.max_pieces_per_component = 63;
  forget_decompositions_in_memory = true;
  EXPECT_EQ(DecomposeConvex(mug, other).source, DecompositionSource::kComputed);

  fs::resize_file(path, fs::file_size(path) / 2);
  forget_decompositions_in_memory = true;
  const ConvexDecomposition third = DecomposeConvex(mug, options);
  EXPECT_EQ(third.source, DecompositionSource::kComputed);
  ExpectSamePieces(third.pieces, first.pieces);
  // ... and written again, whole.
  ASSERT_TRUE(ReadCachedDecomposition(dir, first.content_hash).has_value());
}

TEST(DecompositionCacheTest, UnwritableCacheIsAWarningNotAFailure) {
  const std::string dir = FreshDir("unwritable");
  fs::create_directories(fs::path(dir).parent_path());
  std::ofstream(dir) << "a file where the directory should be\n";
  std::string why;
  EXPECT_FALSE(WriteCachedDecomposition(dir + "/sub", 1, TwoPieces(), &why));
  EXPECT_NE(why.find(dir), std::string::npos) << why;

  ScopedEnv env("BIGRASP_CACHE_DIR", (dir + "/sub").c_str());
  TriangleMesh two = MakeBoxMesh(Eigen::Vector3d(0.01, 0.02, 0.03));
  two.vertices[0].x() -= 1e-7;  // a key no other test uses
  forget_decompositions_in_memory = true;
  testing::internal::CaptureStderr();
  const ConvexDecomposition d = DecomposeConvex(two);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(d.source, DecompositionSource::kComputed);
  EXPECT_EQ(d.pieces.size(), 1u);
  EXPECT_NE(err.find("warning: convex decomposition cache not written"), std::string::npos) << err;
}

}  // namespace
}  // namespace bigrasp::physics::internal
