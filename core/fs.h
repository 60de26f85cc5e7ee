#pragma once
// File helpers: whole-file reads with clear errors, and atomic writes (temp file, fsync, rename, dir fsync).

#include <filesystem>
#include <string>
#include <string_view>

#include "core/result.h"

namespace station {

// Largest file readFile accepts (guards against absurd sizes): 4 GiB.
inline constexpr std::uintmax_t kMaxReadBytes = 4ull << 30;

// Reads a whole file into memory. Errors name the path and carry errno.
Result<std::string> readFile(const std::filesystem::path& path, std::uintmax_t maxBytes = kMaxReadBytes);

// Writes data to path so that a crash leaves either the old file or the new one: writes path.tmp.<pid>,
// fsyncs it, renames it over path and fsyncs the directory. Creates parent directories.
Status writeFileAtomic(const std::filesystem::path& path, std::string_view data);

// Reads a gzip (or plain) file, inflating if it starts with the gzip magic; bounded by maxBytes inflated.
Result<std::string> readMaybeGzip(const std::filesystem::path& path, std::uintmax_t maxBytes = kMaxReadBytes);
// Inflates gzip data held in memory (name used in errors); bounded by maxBytes inflated.
Result<std::string> gunzip(std::string_view data, const std::string& name,
                           std::uintmax_t maxBytes = kMaxReadBytes);

}  // namespace station
