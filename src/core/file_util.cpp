#include "dishload/core/file_util.h"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <filesystem>
#include <system_error>

#include <fcntl.h>
#include <unistd.h>

#include "dishload/core/error.h"

namespace dishload {

namespace {

// A hidden name beside `path` (rename is atomic only within one file system), unique per process and call.
std::string TemporaryPath(const std::string& path) {
  static std::atomic<unsigned long> counter{0};
  const std::filesystem::path p(path);
  const std::string name = "." + p.filename().string() + ".tmp." + std::to_string(static_cast<long>(::getpid())) +
                           "." + std::to_string(counter.fetch_add(1));
  return (p.parent_path() / name).string();
}

void RemoveQuietly(const std::string& file) {
  std::error_code ignored;
  std::filesystem::remove(file, ignored);
}

}  // namespace

void WriteFileAtomically(const std::string& path, const std::function<void(const std::string& tmp_path)>& write) {
  DISHLOAD_THROW_UNLESS(static_cast<bool>(write), "WriteFileAtomically(" << path << "): no writer given");
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (!parent.empty() && !std::filesystem::is_directory(parent, ec)) {
    throw FileError(path, "the directory " + parent.string() + " does not exist");
  }
  if (std::filesystem::is_directory(path, ec)) throw FileError(path, "is a directory; cannot write a file over it");
  const std::string tmp = TemporaryPath(path);
  try {
    write(tmp);
  } catch (...) {
    RemoveQuietly(tmp);
    throw;
  }
  // On the disk before the rename makes it visible.
  const int fd = ::open(tmp.c_str(), O_RDONLY);
  if (fd < 0) {
    RemoveQuietly(tmp);
    throw FileError(path, "the writer did not create its temporary file " + tmp + ": " + std::strerror(errno));
  }
  const bool synced = ::fsync(fd) == 0;
  const int sync_errno = errno;
  ::close(fd);
  if (!synced) {
    RemoveQuietly(tmp);
    throw FileError(path, "cannot flush the temporary file " + tmp + " to the disk: " + std::strerror(sync_errno));
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    RemoveQuietly(tmp);
    throw FileError(path, "cannot rename the temporary file " + tmp + " into place: " + ec.message());
  }
}

void WriteFileAtomically(const std::string& path, const std::string& contents) {
  WriteFileAtomically(path, [&](const std::string& tmp) {
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (f == nullptr) throw FileError(path, "cannot open the temporary file " + tmp + ": " + std::strerror(errno));
    const bool written = std::fwrite(contents.data(), 1, contents.size(), f) == contents.size() && std::fflush(f) == 0;
    const int write_errno = errno;
    const bool closed = std::fclose(f) == 0;
    if (!written || !closed) {
      throw FileError(path, "write to the temporary file " + tmp + " failed (" + std::strerror(write_errno) +
                                "; disk full or not writable?)");
    }
  });
}

std::string FormatRoundTrip(double v) {
  char buf[64];
  for (int digits = 15; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof(buf), "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

}  // namespace dishload
