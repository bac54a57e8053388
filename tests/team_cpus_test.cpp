// team_cpus under real OpenMP binding: the test binary re-executes itself
// (reexec_child.hpp) with OMP_PROC_BIND and OMP_PLACES set, so that libgomp binds the child's
// threads as it would a user's, and the child reports what a bound worker thread counts.
#include <gtest/gtest.h>
#include <omp.h>
#include <sched.h>

#include <cstdlib>
#include <fstream>
#include <string>

#include "reexec_child.hpp"
#include "team_cpus.hpp"

namespace silodem {
namespace {

constexpr const char* kReportEnv = "SILODEM_TEST_TEAM_CPUS_REPORT";

// Runs only in the re-executed child: a team of two, the count taken on a worker thread
// (bound to its place when OMP_PROC_BIND is on).
TEST(TeamCpusChild, ReportsFromABoundWorker) {
  const char* report = std::getenv(kReportEnv);
  if (!report) GTEST_SKIP() << "runs only in the re-executed child of TeamCpus tests";
  int seen = 0, threads = 0;
#pragma omp parallel num_threads(2)
  {
#pragma omp single
    threads = omp_get_num_threads();
    if (omp_get_thread_num() == threads - 1) seen = team_cpus();
  }
  std::ofstream(report) << seen;
}

/// team_cpus() as the re-executed child counts it with these OpenMP variables (-1: no report).
int child_count(const char* bind, const char* places) {
  const std::string report = ::testing::TempDir() + "team_cpus_report.txt";
  std::remove(report.c_str());
  test::run_in_reexecuted_child("TeamCpusChild.ReportsFromABoundWorker", [&] {
    setenv(kReportEnv, report.c_str(), 1);
    setenv("OMP_PROC_BIND", bind, 1);
    places ? setenv("OMP_PLACES", places, 1) : unsetenv("OMP_PLACES");
  });
  int n = -1;
  std::ifstream(report) >> n;
  return n;
}

TEST(TeamCpus, CountsEveryPlaceOfABoundTeam) {
  // Places of one CPU each over the whole mask: a bound worker sees one CPU of its own, but
  // the team can run on all of them (a team of two on two CPUs is not oversubscribed).
  EXPECT_EQ(child_count("true", "threads"), test::process_cpus());
  EXPECT_EQ(child_count("close", "cores"), test::process_cpus());
}

TEST(TeamCpus, CountsTheMaskOfAnUnboundTeam) {
  EXPECT_EQ(child_count("false", nullptr), test::process_cpus());
}

TEST(TeamCpus, OnePlaceIsOneCpu) {
  // Both threads bound to the first CPU this process may use: two threads, one CPU.
  cpu_set_t set;
  CPU_ZERO(&set);
  ASSERT_EQ(sched_getaffinity(0, sizeof set, &set), 0);
  int first = 0;
  while (!CPU_ISSET(first, &set)) ++first;
  // Appended, not "{" + ...: g++ 12 warns (-Wrestrict) about the operator+ of a literal.
  std::string place = "{";
  place += std::to_string(first);
  place += '}';
  EXPECT_EQ(child_count("true", place.c_str()), 1);
}

}  // namespace
}  // namespace silodem
