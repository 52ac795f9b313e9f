#include "bigrasp/physics/internal/decomposition_cache.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <thread>

namespace bigrasp::physics::internal {
namespace {

constexpr char kMagic[8] = {'B', 'G', 'R', 'D', 'C', 'M', 'P', '1'};
constexpr std::size_t kHeaderBytes = 8 + 3 * sizeof(std::uint64_t);
// Bounds that no real decomposition reaches: a corrupt count is refused before it allocates.
constexpr std::uint32_t kMaxPieces = 1u << 20;
constexpr std::uint32_t kMaxPieceElements = 1u << 24;

std::uint64_t Checksum(const std::string& bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  return h;
}

template <class T>
void Put(std::string* out, const T& value) {
  out->append(reinterpret_cast<const char*>(&value), sizeof(T));
}

// Reads from a byte range, refusing to run past its end.
class Reader {
 public:
  Reader(const char* begin, const char* end) : at_(begin), end_(end) {}
  template <class T>
  bool Get(T* value) {
    if (static_cast<std::size_t>(end_ - at_) < sizeof(T)) return false;
    std::memcpy(value, at_, sizeof(T));
    at_ += sizeof(T);
    return true;
  }
  bool AtEnd() const { return at_ == end_; }

 private:
  const char* at_;
  const char* end_;
};

std::string Serialize(const std::vector<TriangleMesh>& pieces) {
  std::string payload;
  Put(&payload, static_cast<std::uint32_t>(pieces.size()));
  for (const TriangleMesh& piece : pieces) {
    Put(&payload, static_cast<std::uint32_t>(piece.vertices.size()));
    Put(&payload, static_cast<std::uint32_t>(piece.triangles.size()));
    for (const Eigen::Vector3d& v : piece.vertices) {
      for (int k = 0; k < 3; ++k) Put(&payload, v[k]);
    }
    for (const Eigen::Vector3i& t : piece.triangles) {
      for (int k = 0; k < 3; ++k) Put(&payload, static_cast<std::int32_t>(t[k]));
    }
  }
  return payload;
}

std::optional<std::vector<TriangleMesh>> Deserialize(const std::string& payload) {
  Reader in(payload.data(), payload.data() + payload.size());
  std::uint32_t num_pieces = 0;
  if (!in.Get(&num_pieces) || num_pieces > kMaxPieces) return std::nullopt;
  std::vector<TriangleMesh> pieces(num_pieces);
  for (TriangleMesh& piece : pieces) {
    std::uint32_t nv = 0, nt = 0;
    if (!in.Get(&nv) || !in.Get(&nt) || nv > kMaxPieceElements || nt > kMaxPieceElements) {
      return std::nullopt;
    }
    piece.vertices.resize(nv);
    for (Eigen::Vector3d& v : piece.vertices) {
      for (int k = 0; k < 3; ++k) {
        if (!in.Get(&v[k])) return std::nullopt;
      }
    }
    piece.triangles.resize(nt);
    for (Eigen::Vector3i& t : piece.triangles) {
      for (int k = 0; k < 3; ++k) {
        std::int32_t index = 0;
        if (!in.Get(&index) || index < 0 || static_cast<std::uint32_t>(index) >= nv) {
          return std::nullopt;
        }
        t[k] = index;
      }
    }
  }
  if (!in.AtEnd()) return std::nullopt;
  return pieces;
}

std::string Getenv(const char* name) {
  const char* value = std::getenv(name);
  return value == nullptr ? std::string() : std::string(value);
}

// A name no other writer uses: the process id, the thread and a counter.
std::string TemporaryName(const std::string& entry) {
  static std::atomic<unsigned long> counter{0};
  std::ostringstream name;
  name << entry << ".tmp." << ::getpid() << "." << std::this_thread::get_id() << "."
       << counter.fetch_add(1);
  return name.str();
}

bool WriteAll(int fd, const std::string& bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

std::string DecompositionCacheDir() {
  const std::string own = Getenv("BIGRASP_CACHE_DIR");
  if (!own.empty()) return own;
  const std::string xdg = Getenv("XDG_CACHE_HOME");
  if (!xdg.empty()) return xdg + "/bigrasp";
  const std::string home = Getenv("HOME");
  if (!home.empty()) return home + "/.cache/bigrasp";
  return "";
}

std::string DecompositionCachePath(const std::string& dir, std::uint64_t key) {
  char name[40];
  std::snprintf(name, sizeof(name), "decomposition-%016llx.bin",
                static_cast<unsigned long long>(key));
  return dir + "/" + name;
}

std::optional<std::vector<TriangleMesh>> ReadCachedDecomposition(const std::string& dir,
                                                                 std::uint64_t key) {
  std::ifstream file(DecompositionCachePath(dir, key), std::ios::binary);
  if (!file) return std::nullopt;
  const std::string bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  if (bytes.size() < kHeaderBytes || std::memcmp(bytes.data(), kMagic, 8) != 0) {
    return std::nullopt;
  }
  Reader header(bytes.data() + 8, bytes.data() + kHeaderBytes);
  std::uint64_t stored_key = 0, size = 0, checksum = 0;
  header.Get(&stored_key);
  header.Get(&size);
  header.Get(&checksum);
  if (stored_key != key || size != bytes.size() - kHeaderBytes) return std::nullopt;
  const std::string payload = bytes.substr(kHeaderBytes);
  if (Checksum(payload) != checksum) return std::nullopt;
  return Deserialize(payload);
}

bool WriteCachedDecomposition(const std::string& dir, std::uint64_t key,
                              const std::vector<TriangleMesh>& pieces, std::string* why) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) {
    *why = "cannot create " + dir + ": " + error.message();
    return false;
  }
  const std::string payload = Serialize(pieces);
  std::string bytes(kMagic, 8);
  Put(&bytes, key);
  Put(&bytes, static_cast<std::uint64_t>(payload.size()));
  Put(&bytes, Checksum(payload));
  bytes += payload;
  const std::string entry = DecompositionCachePath(dir, key);
  const std::string temporary = TemporaryName(entry);
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) {
    *why = "cannot write " + temporary + ": " + std::strerror(errno);
    return false;
  }
  const bool written = WriteAll(fd, bytes) && ::fsync(fd) == 0;
  const int saved_errno = errno;
  const bool closed = ::close(fd) == 0;
  if (!written || !closed || std::rename(temporary.c_str(), entry.c_str()) != 0) {
    *why = "cannot write " + entry + ": " + std::strerror(written ? errno : saved_errno);
    ::unlink(temporary.c_str());
    return false;
  }
  return true;
}

}  // namespace bigrasp::physics::internal
