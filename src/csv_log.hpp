#pragma once
#include <cstdio>
#include <string>

namespace silodem {

/// An append-only CSV file whose first column is the step; every row is flushed as written.
class CsvLog {
 public:
  CsvLog() = default;
  CsvLog(const CsvLog&) = delete;
  CsvLog& operator=(const CsvLog&) = delete;
  ~CsvLog();

  /// Opens path; writes the header if the file is new or empty.
  void open(const std::string& path, const std::string& header);
  void row(const std::string& line);

 private:
  std::FILE* f_ = nullptr;
  std::string path_;
};

/// Keeps the header and the rows whose first column (a step) is <= last_step; atomic rewrite.
void truncate_csv_after(const std::string& path, long long last_step);

}  // namespace silodem
