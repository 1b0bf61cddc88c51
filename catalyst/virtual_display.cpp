#include "catalyst/virtual_display.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <string>

#include "common/error.hpp"

namespace demvof::catalyst {

std::unique_ptr<VirtualDisplay> VirtualDisplay::start_if_needed(const std::string& log_file) {
  if (const char* d = std::getenv("DISPLAY"); d && *d) return nullptr;
  int fds[2];
  if (pipe(fds) != 0) throw IoError("cannot create a pipe to start Xvfb");
  const pid_t pid = fork();
  if (pid < 0) throw IoError("cannot fork to start Xvfb");
  if (pid == 0) {
    // the child: Xvfb writes the display number it chose to fds[1] (-displayfd)
    close(fds[0]);
    prctl(PR_SET_PDEATHSIG, SIGTERM);  // never outlive the run
    const int log = open(log_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (log >= 0) dup2(log, STDERR_FILENO), dup2(log, STDOUT_FILENO);
    const std::string fd = std::to_string(fds[1]);
    execlp("Xvfb", "Xvfb", "-displayfd", fd.c_str(), "-screen", "0", "1920x1080x24", "-nolisten", "tcp", "-noreset",
           static_cast<char*>(nullptr));
    _exit(127);
  }
  close(fds[1]);
  std::string number;
  pollfd p{fds[0], POLLIN, 0};
  char c = 0;
  // Xvfb reports within a second; allow a loaded machine 20 s
  while (poll(&p, 1, 20000) > 0 && read(fds[0], &c, 1) == 1 && c != '\n') number += c;
  close(fds[0]);
  if (number.empty()) {
    kill(pid, SIGTERM);
    int status = 0;
    waitpid(pid, &status, 0);
    throw IoError("no DISPLAY is set and the virtual X server Xvfb did not start (is the xvfb package installed? "
                  "its messages are in " + log_file + ")");
  }
  std::string display = ":" + number;
  setenv("DISPLAY", display.c_str(), 1);
  return std::unique_ptr<VirtualDisplay>(new VirtualDisplay(pid, display));
}

VirtualDisplay::~VirtualDisplay() {
  kill(pid_, SIGTERM);
  int status = 0;
  waitpid(pid_, &status, 0);
  unsetenv("DISPLAY");
}

}  // namespace demvof::catalyst
