// strata/logic/io.hpp — reading whole input files with a size cap.
//
// Every reader of a user's file (programs, ProbLog programs, Popper tasks, JSON files) goes
// through read_file, so that no input, however large or endless (/dev/zero, a FIFO that never
// ends), is read past a cap, and a directory is an error rather than an empty file.
#pragma once

#include <cstddef>
#include <string>

namespace strata::logic {

/// The default cap of read_file: 256 MiB (a Prolog text larger than this would not fit in the
/// default term heap once parsed anyway).
inline constexpr size_t kMaxFileBytes = size_t(256) << 20;

/// The whole content of the file at `path` (a regular file, a pipe or a device), read in chunks
/// and never more than `max_bytes` of it. Throws IoError (strata/logic/engine.hpp) naming the path
/// and the reason: "cannot open: <errno text>", "cannot open: is a directory", "read error: ...",
/// or "file is larger than the limit of N MB" (checked before reading for regular files).
std::string read_file(const std::string& path, size_t max_bytes = kMaxFileBytes);

}  // namespace strata::logic
