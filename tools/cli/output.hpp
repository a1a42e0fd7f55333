// The command line's outputs: every write checked, whole files replaced atomically, streamed
// files locked, and no output path allowed to be one of the command's inputs.
//
// One mechanism for every subcommand (and for tools that write files, such as robustness):
//   - refuse_output_over_input(out, inputs): a UsageError when `out` is (or would overwrite)
//     one of the inputs -- the same file (device and inode), or the same path;
//   - write_file_atomic(path, text) / AtomicFile: a file replaced whole is written to a temporary
//     file beside it (PATH.tmp.PID.N), flushed, fsync'ed and renamed over PATH; on any error
//     the temporary file is removed, PATH is left as it was, and std::runtime_error is thrown;
//   - LockedOutput: a streamed output (batch's results.jsonl, perceive's atoms.jsonl) opened
//     without truncating, locked with flock(LOCK_EX | LOCK_NB) -- a second run on the same file
//     refuses at once ("another strata run is writing it") instead of interleaving -- then
//     truncated or appended to; every line is written whole and flushed, and a failed write
//     (a full disk) throws;
//   - check_stdout(): whether standard output took everything written to it (the CLI's main
//     calls it last, so `strata prove ... > /dev/full` exits 2).
#pragma once

#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

namespace strata::cli {

/// Throws UsageError when `out` names one of `inputs` (an input folder counts too when `out` is
/// inside it and is one of its files: callers pass the files they read).
void refuse_output_over_input(const std::string& out, const std::vector<std::string>& inputs);

/// A whole file written to a temporary beside `path` and renamed over it by commit().
class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();  ///< removes the temporary file unless committed
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  void write(std::string_view bytes);  ///< throws std::runtime_error on a failed write
  void commit();                        ///< flush, fsync, rename; throws on failure
  const std::string& temp_path() const { return tmp_; }

 private:
  std::string path_, tmp_;
  std::FILE* f_ = nullptr;
  bool committed_ = false;
  bool direct_ = false;  ///< the path is a device or a pipe: written in place
};

/// Writes `text` to `path` atomically (AtomicFile).
void write_file_atomic(const std::string& path, std::string_view text);

/// A streamed, locked output file (see the header comment).
class LockedOutput {
 public:
  /// Opens (creating) `path` and locks it; then truncates it unless `append`. Throws
  /// std::runtime_error when it cannot be opened or another process holds the lock.
  LockedOutput(const std::string& path, bool append);
  ~LockedOutput();
  LockedOutput(const LockedOutput&) = delete;
  LockedOutput& operator=(const LockedOutput&) = delete;
  /// Cuts the file to its first `size` bytes (a partial last line of a killed run).
  void truncate(size_t size);
  /// Writes the bytes whole and flushes them; throws std::runtime_error on failure.
  void write(std::string_view bytes);
  /// Flushes, syncs and closes; throws std::runtime_error on failure.
  void close();
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
  bool regular_ = false;
};

/// Flushes std::cout and stdout; false when either lost output (errno describes why).
bool check_stdout();

}  // namespace strata::cli
