// OpenVDB .vdb frames through libopenvdb (Debian libopenvdb-dev).
//
// The grid is the one named by FrameReadOptions::vdb_grid, else the first float,
// double or bool grid in name order (the order openvdb::io::File lists them). Its points are the centres of its active
// voxels (active tiles expanded to their voxels); for a level set (grid class
// "level set") the interior (value < 0, from tools::sdfInteriorMask) instead,
// since a level set's active voxels are only a narrow band around the surface.
// World positions come from the grid's transform (index ijk is a voxel centre).
//
// libopenvdb trusts its input: a byte-mutated file can corrupt its heap
// ("malloc(): invalid size", abort). So a file is read in two steps. First its
// header and grid descriptors are checked here, with bounds (magic, version,
// string lengths, grid offsets inside the file): a truncated or garbled file is
// "corrupt" before libopenvdb sees it. Then libopenvdb reads it in a forked
// child process with an address-space limit and a CPU-time limit
// (vdb_cpu_seconds, vdb_reader.hpp), which sends the points back through a
// pipe: whatever a hostile grid does to that child's heap, the caller's
// process is untouched, and a crash, a memory bomb or an endless loop (found by
// fuzz_vdb: a 722-byte file kept libopenvdb's readGrid busy for minutes)
// becomes an InputError naming the file.
//
// libopenvdb itself is in the module libkcgmm_openvdb.so (vdb_module.hpp),
// opened in this process before the first fork, so that a program that reads no
// .vdb file does not load OpenVDB and its libraries (io/module_loader.hpp).
#include "io/file_util.hpp"
#include "io/module_loader.hpp"
#include "vdb/vdb_module.hpp"
#include "vdb/vdb_reader.hpp"

#include <kcgmm/vdb/vdb.hpp>

#include <kcgmm/core/error.hpp>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace kcgmm::io {
namespace {

// --- The header, checked with bounds (OpenVDB's io::Archive::readHeader,
// MetaMap::readMeta and GridDescriptor::read, file format versions >= 222).

class BoundedReader {
 public:
  BoundedReader(const std::string& path, std::uint64_t size) : path_(path), size_(size), in_(path, std::ios::binary) {
    if (!in_) throw InputError(path, "cannot open: " + errno_text());
  }
  [[noreturn]] void corrupt(const std::string& what) const {
    throw InputError(path_, "corrupt or truncated OpenVDB file: " + what + " (at byte " + std::to_string(offset_) +
                                " of " + std::to_string(size_) + ")");
  }
  void bytes(void* out, std::uint64_t n, const char* what) {
    if (n > size_ - offset_) corrupt(std::string(what) + " runs past the end of the file");
    if (!in_.read(static_cast<char*>(out), std::streamsize(n))) corrupt(std::string("cannot read ") + what);
    offset_ += n;
  }
  template <class T>
  T value(const char* what) {
    T v;
    bytes(&v, sizeof v, what);
    return v;
  }
  void skip(std::uint64_t n, const char* what) {
    if (n > size_ - offset_) corrupt(std::string(what) + " runs past the end of the file");
    in_.seekg(std::streamoff(n), std::ios::cur);
    offset_ += n;
  }
  std::string text(const char* what) {
    const auto length = value<std::uint32_t>(what);
    if (length > (1u << 20)) corrupt(std::string(what) + " of " + std::to_string(length) + " bytes");
    std::string s(length, '\0');
    bytes(s.data(), length, what);
    return s;
  }
  std::uint64_t offset() const { return offset_; }
  std::uint64_t size() const { return size_; }

 private:
  const std::string& path_;
  std::uint64_t size_, offset_ = 0;
  std::ifstream in_;
};

void check_header(const std::string& path) {
  const std::uint64_t size = file_size_or_throw(path);
  BoundedReader r(path, size);
  if (size < 8) throw InputError(path, "not an OpenVDB file (" + std::to_string(size) + " bytes)");
  if (r.value<std::int64_t>("magic") != 0x56444220) throw InputError(path, "not an OpenVDB file (bad magic number)");
  const auto version = r.value<std::uint32_t>("file version");
  if (version < 222 || version > 1000) return;  // older or unknown layouts: left to the sandboxed reader
  r.value<std::uint32_t>("library major version");
  r.value<std::uint32_t>("library minor version");
  const bool offsets = r.value<char>("grid offsets flag") != 0;
  r.skip(36, "UUID");
  const auto meta = r.value<std::uint32_t>("metadata count");
  if (meta > 100000) r.corrupt(std::to_string(meta) + " file metadata entries");
  for (std::uint32_t m = 0; m < meta; ++m) {
    r.text("metadata name");
    r.text("metadata type");
    r.skip(r.value<std::uint32_t>("metadata size"), "metadata value");
  }
  if (!offsets) return;
  const auto grids = r.value<std::int32_t>("grid count");
  if (grids < 0 || grids > 100000) r.corrupt("grid count " + std::to_string(grids));
  for (std::int32_t g = 0; g < grids; ++g) {
    const std::string name = r.text("grid name");
    r.text("grid type");
    r.text("grid instance parent");
    const auto grid_pos = r.value<std::int64_t>("grid offset");
    const auto block_pos = r.value<std::int64_t>("grid block offset");
    const auto end_pos = r.value<std::int64_t>("grid end offset");
    if (grid_pos < std::int64_t(r.offset()) || block_pos < grid_pos || end_pos < block_pos)
      r.corrupt("grid " + io::quoted(name) + " has offsets out of order");
    if (std::uint64_t(end_pos) > size)
      r.corrupt("grid " + io::quoted(name) + " ends at byte " + std::to_string(end_pos));
    r.skip(std::uint64_t(end_pos) - r.offset(), "grid data");
  }
}

// --- The sandbox: libopenvdb in a forked child, the points back through a pipe.

bool write_all(int fd, const void* data, std::size_t n) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    p += w;
    n -= std::size_t(w);
  }
  return true;
}

struct ChildHeader {
  std::int32_t ok = 0;      // 1: points follow; 0: message follows
  std::uint64_t count = 0;  // points, or message bytes
  double voxel_size = 0;
};

[[noreturn]] void run_child(int fd, const std::string& path, const FrameReadOptions& options, double cpu_seconds,
                            const vdb_module::Entry& openvdb) {
  // Bound the child's memory: what it maps now plus twice the budget.
  long pages = 0;
  if (std::ifstream statm("/proc/self/statm"); statm >> pages) {
    const rlim_t limit =
        rlim_t(pages) * rlim_t(sysconf(_SC_PAGESIZE)) + 2 * rlim_t(options.limits.max_bytes) + (rlim_t(512) << 20);
    const rlimit r{limit, limit};
    setrlimit(RLIMIT_AS, &r);
  }
  // SIGXCPU at the limit, SIGKILL a second later (the parent names both).
  const rlim_t cpu = rlim_t(std::ceil(cpu_seconds));
  const rlimit c{cpu, cpu + 1};
  setrlimit(RLIMIT_CPU, &c);
  ChildHeader h;
  std::string message;
  PointSet points;
  try {
    points = openvdb.read(path, options);
    check_memory(path, point_bytes(points.size()), options.limits, std::to_string(points.size()) + " active voxels");
    h.ok = 1;
    h.count = points.size();
    h.voxel_size = points.voxel_size;
  } catch (const InputError& e) {
    message = e.reason();
  } catch (const std::bad_alloc&) {
    message = "cannot read OpenVDB file: out of memory (corrupt sizes?)";
  } catch (const std::exception& e) {
    message = std::string("cannot read OpenVDB file: ") + e.what();
  }
  if (!h.ok) h.count = message.size();
  bool sent = write_all(fd, &h, sizeof h);
  if (h.ok) {
    sent = sent && write_all(fd, points.x.data(), points.size() * sizeof(float)) &&
           write_all(fd, points.y.data(), points.size() * sizeof(float)) &&
           write_all(fd, points.z.data(), points.size() * sizeof(float));
  } else {
    sent = sent && write_all(fd, message.data(), message.size());
  }
  ::_exit(sent ? 0 : 3);
}

bool read_all(int fd, void* data, std::size_t n) {
  char* p = static_cast<char*>(data);
  while (n > 0) {
    const ssize_t r = ::read(fd, p, n);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    p += r;
    n -= std::size_t(r);
  }
  return true;
}

}  // namespace

double vdb_cpu_seconds_override = 0;

double vdb_cpu_seconds(std::uintmax_t file_bytes) {
  if (vdb_cpu_seconds_override > 0) return vdb_cpu_seconds_override;
  return 10.0 + double(file_bytes) / double(1 << 20);
}

PointSet read_vdb_points(const std::string& path, const FrameReadOptions& options) {
  check_header(path);
  // Before the fork: loaded once, not per child.
  const auto& openvdb = module_entry<vdb_module::Entry>(path, "reading an OpenVDB file");
  std::error_code size_error;
  const std::uintmax_t file_bytes = std::filesystem::file_size(path, size_error);
  const double cpu_seconds = vdb_cpu_seconds(size_error ? 0 : file_bytes);
  int fds[2];
  if (::pipe(fds) != 0) throw InputError(path, "cannot create a pipe for the OpenVDB reader: " + errno_text());
  const pid_t child = ::fork();
  if (child < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    throw InputError(path, "cannot start the OpenVDB reader: " + errno_text());
  }
  if (child == 0) {
    ::close(fds[0]);
    run_child(fds[1], path, options, cpu_seconds, openvdb);
  }
  ::close(fds[1]);
  ChildHeader h;
  PointSet points;
  points.source = path;
  std::string message;
  bool complete = read_all(fds[0], &h, sizeof h);
  if (complete && h.ok == 1) {
    check_memory(path, point_bytes(h.count), options.limits, std::to_string(h.count) + " active voxels");
    points.voxel_size = h.voxel_size;
    points.x.resize(h.count);
    points.y.resize(h.count);
    points.z.resize(h.count);
    complete = read_all(fds[0], points.x.data(), h.count * sizeof(float)) &&
               read_all(fds[0], points.y.data(), h.count * sizeof(float)) &&
               read_all(fds[0], points.z.data(), h.count * sizeof(float));
  } else if (complete && h.count <= (1u << 20)) {
    message.resize(h.count);
    complete = read_all(fds[0], message.data(), h.count);
  } else {
    complete = false;
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFSIGNALED(status) && (WTERMSIG(status) == SIGXCPU || WTERMSIG(status) == SIGKILL))
    throw InputError(path, "corrupt OpenVDB file: the OpenVDB reader ran over its CPU-time limit of " +
                               format_double(std::ceil(cpu_seconds)) + " s on it");
  if (WIFSIGNALED(status))
    throw InputError(path, std::string("corrupt OpenVDB file: the OpenVDB reader crashed on it (") +
                               strsignal(WTERMSIG(status)) + ")");
  if (!complete || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw InputError(path, "corrupt OpenVDB file: the OpenVDB reader failed on it");
  if (h.ok != 1) throw InputError(path, message);
  return points;
}

}  // namespace kcgmm::io

namespace kcgmm {

void register_vdb_frames() { register_frame_reader(".vdb", io::read_vdb_points); }

}  // namespace kcgmm
