#pragma once
// One test of this test binary run in a fresh image (fork, then execv of /proc/self/exe),
// whose libraries start from the environment the parent sets: libgomp reads OMP_* only as it
// loads, and binds the initial thread then.
#include <gtest/gtest.h>
#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>

#include <functional>
#include <string>

namespace silodem::test {

/// Runs test `name` (a gtest filter) in a re-executed child once `environment()` has set the
/// child's variables; expects the child to exit with 0.
inline void run_in_reexecuted_child(const std::string& name,
                                    const std::function<void()>& environment) {
  const pid_t pid = fork();
  if (pid == 0) {
    environment();
    std::string self = "test", filter = "--gtest_filter=" + name;
    char* argv[] = {self.data(), filter.data(), nullptr};
    execv("/proc/self/exe", argv);
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << name << ": child status " << status;
}

/// The CPUs this (unbound) test process may run on, which a child's count is checked against.
inline int process_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return -1;
  return CPU_COUNT(&set);
}

}  // namespace silodem::test
