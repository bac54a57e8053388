// The huge-page heap: a real re-execution of this test binary (fork, then
// reexec_with_huge_page_heap in the child), which reports the GLIBC_TUNABLES it runs with.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

#include "huge_page_heap.hpp"
#include "reexec_child.hpp"
#include "team_cpus.hpp"

namespace silodem {
namespace {

constexpr const char* kReportEnv = "SILODEM_TEST_TUNABLES_REPORT";
constexpr const char* kNotReexecuted = "(not re-executed)";

void write_report(const char* path, const std::string& text) {
  std::ofstream(path) << text;
}

// Runs only in the re-executed child: writes the tunables it was started with.
TEST(HugePageHeapChild, WritesItsTunables) {
  const char* report = std::getenv(kReportEnv);
  if (!report) GTEST_SKIP() << "runs only in the re-executed child of HugePageHeap tests";
  const char* t = std::getenv("GLIBC_TUNABLES");
  write_report(report, t ? t : "");
}

// Runs only in the re-executed child: writes how many CPUs its OpenMP places hold.
TEST(HugePageHeapChild, WritesItsTeamCpus) {
  const char* report = std::getenv(kReportEnv);
  if (!report) GTEST_SKIP() << "runs only in the re-executed child of HugePageHeap tests";
  write_report(report, std::to_string(team_cpus()));
}

/// Forks a child with the given GLIBC_TUNABLES and SILODEM_HUGE_PAGES (nullopt: unset) that
/// calls reexec_with_huge_page_heap; returns what the child reported.
std::string child_tunables(std::optional<std::string> tunables, std::optional<std::string> switch_,
                           const char* preload = nullptr) {
  const std::string report = ::testing::TempDir() + "huge_page_report.txt";
  std::remove(report.c_str());
  const pid_t pid = fork();
  if (pid == 0) {
    setenv(kReportEnv, report.c_str(), 1);
    tunables ? setenv("GLIBC_TUNABLES", tunables->c_str(), 1) : unsetenv("GLIBC_TUNABLES");
    switch_ ? setenv(kHugePagesEnv, switch_->c_str(), 1) : unsetenv(kHugePagesEnv);
    if (preload) setenv("LD_PRELOAD", preload, 1);
    std::string filter = "--gtest_filter=HugePageHeapChild.WritesItsTunables";
    char* argv[] = {const_cast<char*>("huge_page_heap_test"), filter.data(), nullptr};
    reexec_with_huge_page_heap(argv);
    write_report(report.c_str(), kNotReexecuted);
    _exit(0);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  std::ifstream in(report);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(HugePageHeap, ReexecutesWithTheTunable) {
  if (!kernel_offers_huge_pages()) GTEST_SKIP() << "transparent huge pages are off here";
  EXPECT_EQ(child_tunables(std::nullopt, std::nullopt), "glibc.malloc.hugetlb=1");
  // Other tunables are kept.
  EXPECT_EQ(child_tunables("glibc.malloc.arena_max=2", std::nullopt),
            "glibc.malloc.arena_max=2:glibc.malloc.hugetlb=1");
}

TEST(HugePageHeap, LeavesAChosenTunableAndTheSwitchAlone) {
  // The user's own choice of the tunable, even 0, stands (and stops a second re-execution).
  EXPECT_EQ(child_tunables("glibc.malloc.hugetlb=0", std::nullopt), kNotReexecuted);
  EXPECT_EQ(child_tunables(std::nullopt, "0"), kNotReexecuted);
  // Under valgrind (seen by its preloaded library) the new image would run outside it.
  EXPECT_EQ(child_tunables(std::nullopt, std::nullopt, "/usr/libexec/valgrind/vgpreload_core-amd64-linux.so"),
            kNotReexecuted);
}

// Runs only in a child started bound (OMP_PROC_BIND in its environment from the start, so
// libgomp has bound its initial thread): re-executes it into WritesItsTeamCpus.
TEST(HugePageHeapChild, ReexecutesBound) {
  if (!std::getenv(kReportEnv) || !std::getenv("OMP_PROC_BIND"))
    GTEST_SKIP() << "runs only in the bound child of HugePageHeap.KeepsEveryPlaceOfABoundTeam";
  std::string filter = "--gtest_filter=HugePageHeapChild.WritesItsTeamCpus";
  char* argv[] = {const_cast<char*>("huge_page_heap_test"), filter.data(), nullptr};
  reexec_with_huge_page_heap(argv);
  write_report(std::getenv(kReportEnv), kNotReexecuted);
}

TEST(HugePageHeap, KeepsEveryPlaceOfABoundTeam) {
  if (!kernel_offers_huge_pages()) GTEST_SKIP() << "transparent huge pages are off here";
  // libgomp binds the initial thread to the first place as the program loads; the new image
  // must still see every place's CPU, or its whole team would run on one.
  const std::string report = ::testing::TempDir() + "huge_page_team_cpus.txt";
  std::remove(report.c_str());
  test::run_in_reexecuted_child("HugePageHeapChild.ReexecutesBound", [&] {
    setenv(kReportEnv, report.c_str(), 1);
    setenv("OMP_PROC_BIND", "true", 1);
    setenv("OMP_PLACES", "threads", 1);
    unsetenv("GLIBC_TUNABLES");
    unsetenv(kHugePagesEnv);
  });
  std::ifstream in(report);
  std::string cpus;
  in >> cpus;
  EXPECT_EQ(cpus, std::to_string(test::process_cpus()));
}

}  // namespace
}  // namespace silodem
