#include "core/fs.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <cerrno>

namespace station {
namespace {

// Closes a file descriptor on scope exit.
struct FdGuard {
  int fd;
  ~FdGuard() {
    if (fd >= 0) ::close(fd);
  }
};

Status writeAll(int fd, std::string_view data, const std::string& name) {
  const char* p = data.data();
  std::size_t left = data.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      return Error::fromErrno("could not write " + name);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  return ok();
}

}  // namespace

Result<std::string> readFile(const std::filesystem::path& path, std::uintmax_t maxBytes) {
  const std::string name = path.string();
  const int fd = ::open(name.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    const int e = errno;
    return Error(e == ENOENT ? ErrorCode::kNotFound : ErrorCode::kIo, "cannot open " + name, e);
  }
  FdGuard guard{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) return Error::fromErrno("cannot stat " + name);
  if (S_ISDIR(st.st_mode)) return Error(ErrorCode::kInvalidArgument, name + " is a directory, not a file");
  if (static_cast<std::uintmax_t>(st.st_size) > maxBytes) {
    return Error(ErrorCode::kInvalidArgument, name + " is " + std::to_string(st.st_size) +
                                                  " bytes, more than the limit of " +
                                                  std::to_string(maxBytes));
  }
  std::string data;
  data.resize(static_cast<std::size_t>(st.st_size));
  std::size_t got = 0;
  while (got < data.size()) {
    const ssize_t n = ::read(fd, data.data() + got, data.size() - got);
    if (n < 0) {
      if (errno == EINTR) continue;
      return Error::fromErrno("cannot read " + name);
    }
    if (n == 0) break;  // file shrank while reading
    got += static_cast<std::size_t>(n);
  }
  data.resize(got);
  return data;
}

Status writeFileAtomic(const std::filesystem::path& path, std::string_view data) {
  std::error_code ec;
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  std::filesystem::create_directories(dir, ec);
  if (ec) return Error(ErrorCode::kIo, "cannot create directory " + dir.string() + ": " + ec.message());
  const std::string tmp = path.string() + ".tmp." + std::to_string(::getpid());
  {
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) return Error::fromErrno("cannot create " + tmp);
    FdGuard guard{fd};
    STATION_TRY(writeAll(fd, data, tmp));
    if (::fsync(fd) != 0) return Error::fromErrno("cannot flush " + tmp);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    return Error(ErrorCode::kIo, "cannot rename " + tmp + " to " + path.string(), e);
  }
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    FdGuard guard{dfd};
    ::fsync(dfd);  // best effort: some file systems refuse fsync on directories
  }
  return ok();
}

Result<std::string> gunzip(std::string_view data, const std::string& name, std::uintmax_t maxBytes) {
  z_stream stream{};
  if (inflateInit2(&stream, 16 + MAX_WBITS) != Z_OK) {
    return Error(ErrorCode::kInternal, name + ": zlib inflateInit failed");
  }
  stream.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  stream.avail_in = static_cast<uInt>(data.size());
  std::string out;
  char buffer[1 << 16];
  int rc = Z_OK;
  while (rc != Z_STREAM_END) {
    stream.next_out = reinterpret_cast<Bytef*>(buffer);
    stream.avail_out = sizeof buffer;
    rc = inflate(&stream, Z_NO_FLUSH);
    if (rc != Z_OK && rc != Z_STREAM_END) {
      const std::string why =
          stream.msg ? stream.msg : (rc == Z_BUF_ERROR ? "truncated data" : "corrupt data");
      const auto offset = stream.total_in;
      inflateEnd(&stream);
      return Error(ErrorCode::kParse, name + ": gzip data broken at compressed byte " +
                                          std::to_string(offset) + " (" + why + ")");
    }
    out.append(buffer, sizeof buffer - stream.avail_out);
    if (out.size() > maxBytes) {
      inflateEnd(&stream);
      return Error(ErrorCode::kInvalidArgument,
                   name + ": inflates to more than " + std::to_string(maxBytes) + " bytes; refusing");
    }
    if (rc == Z_STREAM_END && stream.avail_in > 0) {
      // Concatenated gzip members: continue with the next one.
      if (inflateReset(&stream) != Z_OK) break;
      rc = Z_OK;
    }
  }
  inflateEnd(&stream);
  return out;
}

Result<std::string> readMaybeGzip(const std::filesystem::path& path, std::uintmax_t maxBytes) {
  auto data = readFile(path, maxBytes);
  if (!data) return data.error();
  if (data->size() >= 2 && static_cast<unsigned char>((*data)[0]) == 0x1f &&
      static_cast<unsigned char>((*data)[1]) == 0x8b) {
    return gunzip(*data, path.string(), maxBytes);
  }
  return data;
}

}  // namespace station
