#include "huge_page_heap.hpp"

#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

#include "team_cpus.hpp"

namespace silodem {

namespace {

constexpr const char* kTunable = "glibc.malloc.hugetlb";

}  // namespace

bool kernel_offers_huge_pages() {
  std::ifstream f("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string modes;
  std::getline(f, modes);
  return modes.find("[always]") != std::string::npos ||
         modes.find("[madvise]") != std::string::npos;
}

bool huge_pages_switched_off() {
  const char* off = std::getenv(kHugePagesEnv);
  return off != nullptr && std::strcmp(off, "0") == 0;
}

void reexec_with_huge_page_heap(char** argv) {
  if (huge_pages_switched_off()) return;
  const char* set = std::getenv("GLIBC_TUNABLES");
  const std::string tunables = set ? set : "";
  // Set already: by the user (who may have chosen 0) or by the re-execution itself.
  if (tunables.find(kTunable) != std::string::npos) return;
  if (!kernel_offers_huge_pages()) return;
  // Under valgrind the new image would run outside it (valgrind preloads its vgpreload_*).
  const char* preload = std::getenv("LD_PRELOAD");
  if (preload && std::strstr(preload, "vgpreload")) return;
  const std::string with = (tunables.empty() ? "" : tunables + ":") + kTunable + "=1";
  // The program's own path, not /proc/self/exe: the process keeps its name (ps, top).
  char self[4096];
  const ssize_t len = readlink("/proc/self/exe", self, sizeof self - 1);
  if (len <= 0) return;
  self[len] = '\0';
  if (setenv("GLIBC_TUNABLES", with.c_str(), 1) != 0) return;
  // With OMP_PROC_BIND, libgomp has bound this thread to the first place: the new image
  // would inherit that one place and run the whole team on it.
  unbind_for_exec();
  execv(self, argv);
  // Only on failure (no /proc, say): go on as started, without the tunable in the way.
  if (set)
    setenv("GLIBC_TUNABLES", set, 1);
  else
    unsetenv("GLIBC_TUNABLES");
}

}  // namespace silodem
