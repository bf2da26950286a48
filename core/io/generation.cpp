#include "core/io/generation.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "core/types/error.h"

namespace vklabel::io {

namespace fs = std::filesystem;

namespace {

constexpr const char* kGenerations = ".generations";
constexpr const char* kCurrent = "current";

std::string generationName(int id) {
  char name[32];
  std::snprintf(name, sizeof name, "g-%06d", id);
  return name;
}

// The id of "g-NNNNNN", or -1.
int generationId(const std::string& name) {
  if (name.size() != 8 || name.compare(0, 2, "g-") != 0) return -1;
  if (name.find_first_not_of("0123456789", 2) != std::string::npos) return -1;
  return std::stoi(name.substr(2));
}

// What `link` points at, or empty when it is not a symlink.
std::string linkTarget(const fs::path& link) {
  std::error_code ec;
  const fs::path target = fs::read_symlink(link, ec);
  return ec ? std::string() : target.string();
}

std::string liveGeneration(const fs::path& generations) {
  const std::string target = linkTarget(generations / kCurrent);
  return generationId(target) >= 0 ? target : std::string();
}

void fsyncPath(const fs::path& p, bool directory) {
  const int fd = ::open(p.c_str(), (directory ? O_RDONLY | O_DIRECTORY : O_RDONLY) | O_CLOEXEC);
  VKL_CHECK(fd >= 0) << p.string() << ": cannot open to sync: " << std::strerror(errno);
  const int rc = ::fsync(fd);
  const int e = errno;
  ::close(fd);
  VKL_CHECK(rc == 0) << p.string() << ": cannot sync to disk: " << std::strerror(e);
}

// Every file and folder under `p` (and `p`), so that the data is on disk before a name points at it.
void fsyncTree(const fs::path& p) {
  std::error_code ec;
  if (fs::is_directory(fs::symlink_status(p, ec))) {
    for (const auto& e : fs::directory_iterator(p)) fsyncTree(e.path());
    fsyncPath(p, true);
  } else if (fs::is_regular_file(fs::symlink_status(p, ec))) {
    fsyncPath(p, false);
  }
}

// `to` as a copy of `from` (symlinks followed) sharing its files: hard links, copies where the
// file system refuses them.
void linkTree(const fs::path& from, const fs::path& to) {
  if (fs::is_directory(from)) {
    fs::create_directory(to);
    for (const auto& e : fs::directory_iterator(from)) linkTree(e.path(), to / e.path().filename());
    return;
  }
  if (::linkat(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), AT_SYMLINK_FOLLOW) == 0) return;
  std::error_code ec;
  fs::copy_file(from, to, ec);
  VKL_CHECK(!ec) << to.string() << ": cannot link or copy from " << from.string() << ": " << ec.message();
}

// Replaces (or creates) `at` by a symlink to `target`, in one rename.
void placeLink(const fs::path& at, const std::string& target) {
  const fs::path tmp = at.string() + ".link-" + std::to_string(::getpid());
  std::error_code ec;
  fs::remove(tmp, ec);
  VKL_CHECK(::symlink(target.c_str(), tmp.c_str()) == 0)
      << tmp.string() << ": cannot create a link: " << std::strerror(errno);
  if (::rename(tmp.c_str(), at.c_str()) != 0) {
    const int e = errno;
    fs::remove(tmp, ec);
    VKL_FAIL() << at.string() << ": cannot replace by a link: " << std::strerror(e);
  }
}

std::string entryLink(const std::string& name) { return std::string(kGenerations) + "/" + kCurrent + "/" + name; }

std::vector<std::string> entriesOf(const fs::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace

Generation::Generation(const std::string& folder, CarryOver carry)
    : folder_(fs::absolute(folder).lexically_normal().string()), carry_(carry) {
  const fs::path gens = fs::path(folder_) / kGenerations;
  generations_ = gens.string();
  std::error_code ec;
  fs::create_directories(gens, ec);
  VKL_CHECK(!ec) << folder_ << ": cannot create the output folder: " << ec.message();
  const std::string lock = (gens / "lock").string();
  lock_fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  VKL_CHECK(lock_fd_ >= 0) << folder_ << ": cannot write there: " << std::strerror(errno);
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(lock_fd_);
    VKL_FAIL() << folder_ << ": another vklabel command is writing this folder; wait for it to end";
  }
  // With the lock held nobody else writes here: every generation but the live one is left over.
  live_ = liveGeneration(gens);
  for (const std::string& name : entriesOf(gens)) {
    const bool stale = (generationId(name) >= 0 && name != live_) || name.rfind("current.", 0) == 0;
    if (stale) fs::remove_all(gens / name, ec);
  }
  for (const std::string& name : entriesOf(folder_)) {  // placeLink's temporary links, of a killed run
    const size_t at = name.rfind(".link-");
    if (at != std::string::npos && fs::is_symlink(fs::path(folder_) / name, ec)) fs::remove(fs::path(folder_) / name, ec);
  }
  next_id_ = live_.empty() ? 1 : generationId(live_) + 1;
  dir_ = (gens / generationName(next_id_)).string();
  fs::create_directory(dir_, ec);
  VKL_CHECK(!ec) << dir_ << ": cannot create: " << ec.message();
}

Generation::~Generation() {
  std::error_code ec;
  if (!committed_) fs::remove_all(dir_, ec);
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the lock
}

std::string Generation::path(const std::string& name) const { return (fs::path(dir_) / name).string(); }

void Generation::commit() {
  VKL_CHECK(!committed_) << folder_ << ": generation committed twice";
  try {
    switchTo();
  } catch (const fs::filesystem_error& e) {  // a full disk, a folder made read-only: one line naming the file
    VKL_FAIL() << e.path1().string() << ": " << e.code().message() << " (writing " << folder_ << ")";
  }
}

void Generation::switchTo() {
  const fs::path folder(folder_), gens(generations_), dir(dir_);
  const std::vector<std::string> old_names = live_.empty() ? std::vector<std::string>() : entriesOf(gens / live_);
  std::vector<std::string> names = entriesOf(dir);
  if (carry_ == CarryOver::Others) {
    for (const std::string& n : old_names) {
      if (std::binary_search(names.begin(), names.end(), n)) continue;
      std::error_code ec;
      const fs::path shown = folder / n;  // as readers see it: ours, or replaced since by rename
      if (fs::exists(shown, ec)) linkTree(shown, dir / n);
    }
    names = entriesOf(dir);
  }
  fsyncTree(dir);

  // Each name the new generation holds becomes a link into `current` before the switch, its
  // content unchanged: a regular file (a first run, or one replaced since) moves into the live
  // generation first. Every step leaves readers seeing the old set.
  if (live_.empty()) {
    live_ = generationName(next_id_ - 1);
    fs::create_directory(gens / live_);
    fsyncPath(gens / live_, true);
    placeLink(gens / kCurrent, live_);
    fsyncPath(gens, true);
  }
  const fs::path live = gens / live_;
  for (const std::string& n : names) {
    const fs::path at = folder / n;
    if (linkTarget(at) == entryLink(n)) continue;
    std::error_code ec;
    fs::remove_all(live / n, ec);  // not shown to readers: `at` is not a link to it
    const auto st = fs::symlink_status(at, ec);
    if (fs::is_directory(st)) {
      // A folder cannot be replaced by a link in one step: a reader may find it missing for an
      // instant (only the first time, in a folder written before generations).
      VKL_CHECK(::rename(at.c_str(), (live / n).c_str()) == 0)
          << at.string() << ": cannot move into " << live.string() << ": " << std::strerror(errno);
    } else if (fs::exists(st)) {
      linkTree(at, live / n);
      fsyncPath(live / n, false);
    }
    fsyncPath(live, true);
    placeLink(at, entryLink(n));
  }
  fsyncPath(folder, true);

  // The switch.
  placeLink(gens / kCurrent, generationName(next_id_));
  committed_ = true;
  fsyncPath(gens, true);
  std::error_code ec;
  for (const std::string& n : old_names)
    if (!std::binary_search(names.begin(), names.end(), n) && linkTarget(folder / n) == entryLink(n))
      fs::remove(folder / n, ec);
  fs::remove_all(live, ec);
  live_ = generationName(next_id_);
}

std::string currentGeneration(const std::string& folder) {
  const fs::path abs = fs::absolute(folder).lexically_normal();
  const std::string live = liveGeneration(abs / kGenerations);
  return live.empty() ? abs.string() : (abs / kGenerations / live).string();
}

std::vector<std::string> generationEntries(const std::string& folder) {
  const fs::path gens = fs::absolute(folder) / kGenerations;
  const std::string live = liveGeneration(gens);
  return live.empty() ? std::vector<std::string>() : entriesOf(gens / live);
}

}  // namespace vklabel::io
