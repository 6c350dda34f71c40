#include "subprocess.hpp"

#include <spawn.h>
#include <sys/wait.h>

#include <cerrno>
#include <csignal>

extern char** environ;

namespace hf::cli {

namespace {

volatile sig_atomic_t gChild = 0;

// `kill hierface` must not leave its child running (a server would keep the
// port): SIGTERM is passed on. Ctrl-C reaches the child without help, being
// sent to the whole foreground process group.
void forwardTerm(int)
{
    if (gChild > 0) kill(pid_t(gChild), SIGTERM);
}

}  // namespace

int runProgram(const std::vector<std::string>& argv)
{
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    pid_t pid = 0;
    if (posix_spawn(&pid, args[0], nullptr, nullptr, args.data(), environ) != 0) return -1;
    gChild = pid;
    struct sigaction forward {}, previous {};
    forward.sa_handler = forwardTerm;
    sigemptyset(&forward.sa_mask);
    sigaction(SIGTERM, &forward, &previous);
    int status = 0;
    int rc = 0;
    while ((rc = waitpid(pid, &status, 0)) < 0 && errno == EINTR) {
    }
    sigaction(SIGTERM, &previous, nullptr);
    gChild = 0;
    if (rc < 0) return -1;
    if (WIFEXITED(status)) return WEXITSTATUS(status);
    return WIFSIGNALED(status) ? 128 + WTERMSIG(status) : -1;
}

}  // namespace hf::cli
