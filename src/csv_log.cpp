#include "csv_log.hpp"

#include "atomic_file.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

namespace silodem {

CsvLog::~CsvLog() {
  if (f_) std::fclose(f_);
}

void CsvLog::open(const std::string& path, const std::string& header) {
  if (f_) std::fclose(f_);
  f_ = std::fopen(path.c_str(), "a");
  if (!f_) throw std::runtime_error(fmt::format("{}: cannot open: {}", path, std::strerror(errno)));
  path_ = path;
  if (std::ftell(f_) == 0) row(header);
}

void CsvLog::row(const std::string& line) {
  if (std::fputs(line.c_str(), f_) < 0 || std::fputc('\n', f_) < 0 || std::fflush(f_) != 0)
    throw std::runtime_error(fmt::format("{}: write failed: {}", path_, std::strerror(errno)));
}

void truncate_csv_after(const std::string& path, long long last_step) {
  std::ifstream in(path);
  if (!in) return;
  std::string out, line;
  bool first = true;
  while (std::getline(in, line)) {
    if (first) {
      out += line + "\n";
      first = false;
      continue;
    }
    try {
      if (std::stoll(line.substr(0, line.find(','))) > last_step) continue;
    } catch (const std::exception&) {
      continue;  // a partial last row from a kill
    }
    out += line + "\n";
  }
  in.close();
  write_file_atomically(path, out);
}

}  // namespace silodem
