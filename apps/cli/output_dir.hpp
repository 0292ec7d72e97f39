#pragma once
// All-or-nothing output directories (plan --out DIR): the files are written into a private
// temporary directory next to DIR and moved into place only when every one of them has been
// written, flushed and closed without error. A failure (an exception, a full disk, SIGTERM or
// Ctrl-C while writing) leaves DIR exactly as it was: nothing new, nothing half-written. A
// commit also removes the files of an earlier run that this run did not write, so DIR never
// mixes two runs.
#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include <signal.h>
#include <sys/stat.h>
#include <stdlib.h>
#include <unistd.h>

#include "cli_common.hpp"

namespace ccplan::cli {

namespace detail {
// What a signal handler must remove: fixed buffers, since it may only make async-signal-safe
// calls (unlink, rmdir) and must not allocate.
constexpr int kMaxOutputFiles = 8;
constexpr std::size_t kMaxOutputPath = 4096;
inline char gTempDir[kMaxOutputPath];
inline char gTempFiles[kMaxOutputFiles][kMaxOutputPath];
inline volatile std::sig_atomic_t gNumTempFiles = 0;
inline volatile std::sig_atomic_t gTempActive = 0;
constexpr int kCleanupSignals[] = {SIGTERM, SIGINT, SIGHUP, SIGQUIT, SIGPIPE};

inline void removeTempFiles() {
  if (!gTempActive) return;
  for (int i = 0; i < gNumTempFiles; ++i) ::unlink(gTempFiles[i]);
  ::rmdir(gTempDir);
  gTempActive = 0;
}

extern "C" inline void cleanupOnSignal(int sig) {
  removeTempFiles();
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}
}  // namespace detail

/// A directory written all at once. Names passed to file() become the files of the output;
/// `known` lists every name a run may write (those not written this time are removed on
/// commit).
class OutputDir {
 public:
  OutputDir(const std::string& target, std::vector<std::string> known) : known_(std::move(known)) {
    namespace fs = std::filesystem;
    if (target == "-") throw InputError("--out -: writing to standard output is not supported; give a directory");
    target_ = fs::path(target).lexically_normal();
    if (target_.filename().empty()) target_ = target_.parent_path();  // "dir/"
    std::error_code ec;
    const fs::file_status st = fs::status(target_, ec);
    if (fs::exists(st) && !fs::is_directory(st))
      throw InputError("--out: " + target + " exists and is not a directory");
    fs::path parent = target_.parent_path();
    if (parent.empty()) parent = ".";
    fs::create_directories(parent, ec);
    if (ec) throw InputError("--out: cannot create " + parent.string() + ": " + ec.message());
    // Next to the target, so the final renames stay on one file system.
    std::string pattern = (parent / ("." + target_.filename().string() + ".ccplan-tmp-XXXXXX")).string();
    if (pattern.size() + 64 >= detail::kMaxOutputPath) throw InputError("--out: path too long: " + target);
    std::vector<char> buf(pattern.begin(), pattern.end());
    buf.push_back('\0');
    if (!::mkdtemp(buf.data()))
      throw InputError("--out: cannot create a directory next to " + target + ": " + std::strerror(errno));
    temp_ = fs::path(buf.data());
    const mode_t mask = ::umask(0);  // mkdtemp makes it 0700; the output gets the usual mode
    ::umask(mask);
    ::chmod(buf.data(), 0777 & ~mask);
    std::strcpy(detail::gTempDir, buf.data());
    detail::gNumTempFiles = 0;
    detail::gTempActive = 1;
    for (int sig : detail::kCleanupSignals) previous_.push_back(std::signal(sig, detail::cleanupOnSignal));
    // A file-size limit (ulimit -f) then fails the write (EFBIG), reported like a full disk.
    previousXfsz_ = std::signal(SIGXFSZ, SIG_IGN);
  }

  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  ~OutputDir() {
    if (!committed_) discard();
    restoreSignals();
  }

  /// The path to write `name` at (inside the temporary directory).
  std::string file(const std::string& name) {
    if (detail::gNumTempFiles >= detail::kMaxOutputFiles) throw std::logic_error("OutputDir: too many files");
    const std::string p = (temp_ / name).string();
    std::strcpy(detail::gTempFiles[detail::gNumTempFiles], p.c_str());
    detail::gNumTempFiles = detail::gNumTempFiles + 1;
    names_.push_back(name);
    return p;
  }

  /// Takes back a name given by file() whose writer chose not to write it after all (an
  /// optional file such as view.html): the commit then removes an earlier run's copy instead.
  void drop(const std::string& name) {
    names_.erase(std::remove(names_.begin(), names_.end(), name), names_.end());
  }

  /// Moves the written files into the target (signals held off meanwhile, so a SIGTERM lands
  /// before or after, never in the middle), removes stale ones, and the temporary directory.
  void commit() {
    namespace fs = std::filesystem;
    sigset_t block, old;
    sigemptyset(&block);
    for (int sig : detail::kCleanupSignals) sigaddset(&block, sig);
    ::sigprocmask(SIG_BLOCK, &block, &old);
    std::error_code ec;
    std::string failure;
    if (!fs::exists(target_, ec)) {
      fs::rename(temp_, target_, ec);  // one rename: the directory appears complete
      if (ec) failure = "cannot create " + target_.string() + ": " + ec.message();
    } else {
      for (const std::string& n : names_) {
        fs::rename(temp_ / n, target_ / n, ec);
        if (ec) {
          failure = "cannot move " + n + " into " + target_.string() + ": " + ec.message();
          break;
        }
      }
      if (failure.empty())
        for (const std::string& k : known_)
          if (std::find(names_.begin(), names_.end(), k) == names_.end()) fs::remove(target_ / k, ec);
      fs::remove_all(temp_, ec);
    }
    committed_ = failure.empty();
    if (committed_) detail::gTempActive = 0;
    ::sigprocmask(SIG_SETMASK, &old, nullptr);
    if (!failure.empty()) throw std::runtime_error("--out: " + failure);
  }

 private:
  void discard() {
    std::error_code ec;
    detail::gTempActive = 0;
    std::filesystem::remove_all(temp_, ec);
  }
  void restoreSignals() {
    for (std::size_t i = 0; i < previous_.size(); ++i) std::signal(detail::kCleanupSignals[i], previous_[i]);
    std::signal(SIGXFSZ, previousXfsz_);
  }

  std::filesystem::path target_, temp_;
  std::vector<std::string> known_, names_;
  std::vector<void (*)(int)> previous_;
  void (*previousXfsz_)(int) = SIG_DFL;
  bool committed_ = false;
};

/// Writes text to a file and checks the write, the flush and the close.
inline void writeTextFile(const std::string& path, const std::string& text) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw std::runtime_error("cannot open " + path + " for writing");
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size() && std::fflush(f) == 0;
  const bool closed = std::fclose(f) == 0;
  if (!ok || !closed) throw std::runtime_error("cannot write " + path + " (disk full or file too large?)");
}

}  // namespace ccplan::cli
