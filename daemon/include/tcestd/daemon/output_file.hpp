// The files a command writes (replay's --out and --csv, calibrate's -o), written so that a
// user never loses a file of their own (docs/files.md):
// - a regular file (or a name not taken yet) is written to a temporary file beside it,
//   created exclusively (mkstemp: O_CREAT|O_EXCL, which never follows a link), and renamed
//   into place only by commit(); a run that fails or is interrupted leaves the old file as
//   it was and removes its temporary;
// - "-" is standard output, a character device or a pipe is written in place (there is no
//   file to lose); a folder or anything else is refused before the run starts;
// - a symbolic link is followed: the file it names is replaced, the link stays.
// An output that is the same file as an input, or as another output, is refused before
// anything starts (check_distinct_files).
#pragma once

#include <sys/types.h>

#include <cerrno>
#include <cstdio>
#include <string>
#include <vector>

namespace tcestd::daemon {

class OutputFile {
 public:
  OutputFile() = default;
  ~OutputFile();  ///< discards what was not committed
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  /// Opens `path` for writing (see above). `buffer_bytes` sizes the stdio buffer. False with
  /// `error` set (`path: what was expected`) when the path cannot be written.
  bool open(const std::string& path, std::string& error, std::size_t buffer_bytes = 1 << 16);
  bool is_open() const { return f_ != nullptr; }
  std::FILE* get() const { return f_; }
  const std::string& path() const { return path_; }
  /// Remembers the first write error (errno at the failed call) for commit() to report.
  void note_write_error(int err) {
    if (write_errno_ == 0) write_errno_ = err != 0 ? err : EIO;
  }
  /// Flushes, syncs and puts the file in place. False with `error` naming the file and the
  /// reason; the temporary is removed then, and an old file at the path stays as it was.
  bool commit(std::string& error) { return commit_all({this}, error); }
  /// The same for several files as one step: each is flushed and synced first, and only when
  /// all of them are whole are they renamed into place, with the interrupting signals
  /// blocked, so that a failure or a signal leaves either none or all of them replaced.
  static bool commit_all(const std::vector<OutputFile*>& files, std::string& error);
  /// Removes the temporary (an old file at the path stays as it was).
  void discard();

 private:
  std::string path_;   ///< as the user gave it
  std::string final_;  ///< where the file goes (links followed); "" when written in place
  std::string tmp_;    ///< the temporary beside final_
  std::FILE* f_ = nullptr;
  bool is_stdout_ = false;
  int slot_ = -1;  ///< in the table of pending temporaries (interrupt handling)
  int write_errno_ = 0;
  std::vector<char> buf_;

  bool finish(std::string& error);  ///< flush, sync, close; the temporary stays
  bool place(std::string& error);   ///< rename the finished temporary into place
};

/// What a file of this mode is, in the words of the messages ("a folder", "a character
/// device", ...), for the checks of outputs, logs and the learned-state file.
const char* file_kind(mode_t mode);

/// One file a command reads or writes, with what it is to the user (for the messages).
struct NamedPath {
  std::string what;  ///< e.g. "the log", "the configuration", "--csv"
  std::string path;
};

/// "" when every output is a file distinct from every input and from every other output
/// (device and inode, links followed; names not taken yet compared by their resolved
/// folder), else one line naming both: "--out in.log is the same file as the log (in.log)".
/// "-" is the file behind standard input (an input) or standard output (an output), so
/// `--out - >> in.log` is refused and `replay - --out -` through pipes is not. Character
/// devices (/dev/null) may be named more than once.
std::string check_distinct_files(const std::vector<NamedPath>& inputs,
                                 const std::vector<NamedPath>& outputs);

/// For replay and calibrate: on SIGINT, SIGTERM, SIGHUP or SIGPIPE (a reader of standard
/// output gone), the pending temporaries are removed, one line names the outputs not
/// written, and the process exits 128 + the signal number (130, 143, 129, 141). SIGXFSZ is ignored
/// so that a file-size limit is a write error with its file name, not a silent kill.
void remove_outputs_on_interrupt();

}  // namespace tcestd::daemon
