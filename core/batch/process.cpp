#include "core/batch/process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "core/types/error.h"
#include "core/util/interrupt.h"

namespace vklabel::batch {

namespace {

std::vector<char*> cArgs(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  return args;
}

int exitStatus(int raw) { return WIFEXITED(raw) ? WEXITSTATUS(raw) : WIFSIGNALED(raw) ? 128 + WTERMSIG(raw) : 1; }

}  // namespace

pid_t spawnProcess(const std::vector<std::string>& argv, const std::string& log, ProcessGroup group) {
  VKL_CHECK(!argv.empty()) << "batch: empty command";
  int fd = -1;
  if (!log.empty()) {
    std::filesystem::create_directories(std::filesystem::path(log).parent_path());
    fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    VKL_CHECK(fd >= 0) << log << ": cannot open the log: " << std::strerror(errno);
  }
  std::vector<char*> args = cArgs(argv);
  const pid_t pid = ::fork();
  if (pid < 0) {
    if (fd >= 0) ::close(fd);
    VKL_FAIL() << "batch: cannot start " << argv[0] << ": " << std::strerror(errno);
  }
  if (pid == 0) {  // child: only async-signal-safe calls until exec
    if (group == ProcessGroup::Own) ::setpgid(0, 0);
    if (fd >= 0) {
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
    }
    ::execv(args[0], args.data());
    const char msg[] = "batch: exec failed\n";
    (void)!::write(STDERR_FILENO, msg, sizeof(msg) - 1);
    ::_exit(127);
  }
  if (group == ProcessGroup::Own) ::setpgid(pid, pid);  // also here, so the group exists before anyone signals it
  if (fd >= 0) ::close(fd);
  return pid;
}

pid_t waitProcess(pid_t pid, int* status, bool interruptible) {
  int raw = 0;
  pid_t got;
  // Interruptible waits poll: a signal may land on another thread and leave waitpid blocked.
  do {
    if (interruptible && util::interruptSignal() != 0) return 0;
    got = ::waitpid(pid, &raw, interruptible ? WNOHANG : 0);
    if (got == 0) ::usleep(50'000);
  } while (got == 0 || (got < 0 && errno == EINTR));
  VKL_CHECK(got > 0) << "batch: waitpid failed: " << std::strerror(errno);
  *status = exitStatus(raw);
  return got;
}

int runCaptured(const std::vector<std::string>& argv, std::string* out) {
  int pipefd[2];
  VKL_CHECK(::pipe2(pipefd, O_CLOEXEC) == 0) << "batch: pipe failed: " << std::strerror(errno);
  std::vector<char*> args = cArgs(argv);
  const pid_t pid = ::fork();
  VKL_CHECK(pid >= 0) << "batch: cannot start " << argv[0] << ": " << std::strerror(errno);
  if (pid == 0) {
    ::dup2(pipefd[1], STDOUT_FILENO);
    ::execvp(args[0], args.data());
    ::_exit(127);
  }
  ::close(pipefd[1]);
  char buf[4096];
  ssize_t n;
  while ((n = ::read(pipefd[0], buf, sizeof(buf))) != 0) {
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) break;
    out->append(buf, size_t(n));
  }
  ::close(pipefd[0]);
  int status = 0;
  waitProcess(pid, &status);
  return status;
}

bool processAlive(pid_t pid) { return pid > 0 && (::kill(pid, 0) == 0 || errno == EPERM); }

std::string hostName() {
  char buf[256] = {};
  ::gethostname(buf, sizeof(buf) - 1);
  return buf;
}

std::string shellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace vklabel::batch
