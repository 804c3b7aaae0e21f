#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <hyfrac/base/input_error.h>
#include <hyfrac/base/run_program.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

extern char **environ;

namespace hyfrac
{
  namespace
  {
    /// posix_spawn's file actions, destroyed however the call ends.
    struct FileActions
    {
      posix_spawn_file_actions_t actions;
      FileActions()
      {
        posix_spawn_file_actions_init(&actions);
      }
      ~FileActions()
      {
        posix_spawn_file_actions_destroy(&actions);
      }
    };
  } // namespace

  int
  run_program(const std::vector<std::string> &arguments,
              const std::string              &log_file)
  {
    const std::string &program = arguments.at(0);
    // The log is opened here, not in the child, so that a directory that
    // cannot be written is reported as such.
    const int log = ::open(log_file.c_str(),
                           O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC,
                           0644);
    if (log < 0)
      throw InputError(log_file + ": cannot write the log of " + program + " ("
                       + std::strerror(errno) + ")");
    FileActions files;
    posix_spawn_file_actions_addopen(
      &files.actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_adddup2(&files.actions, log, STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(&files.actions, log, STDERR_FILENO);

    std::vector<char *> argv;
    for (const std::string &a : arguments)
      argv.push_back(const_cast<char *>(a.c_str()));
    argv.push_back(nullptr);
    pid_t     pid;
    const int spawned = posix_spawnp(
      &pid, program.c_str(), &files.actions, nullptr, argv.data(), environ);
    ::close(log);
    if (spawned != 0)
      throw InputError(
        "cannot run " + program + " (" + std::strerror(spawned)
        + (spawned == ENOENT ? ": is it installed and on PATH?" : "") + ")");
    // A signal handler (the stop request) may interrupt the wait.
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0)
      if (errno != EINTR)
        throw InputError("cannot wait for " + program + " ("
                         + std::strerror(errno) + ")");
    if (WIFEXITED(status))
      return WEXITSTATUS(status);
    return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  }
} // namespace hyfrac
