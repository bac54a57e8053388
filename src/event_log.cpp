#include "event_log.hpp"

#include "atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>

namespace silodem {

EventLog::~EventLog() {
  if (fd_ >= 0) ::close(fd_);
}

void EventLog::open(const std::string& path, long next_seq) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw std::runtime_error(fmt::format("{}: cannot open event log: {}", path, std::strerror(errno)));
  path_ = path;
  next_seq_ = next_seq;
}

long EventLog::write(const std::string& kind, nlohmann::json fields) {
  nlohmann::json line = nlohmann::json::object();
  line["seq"] = next_seq_;
  line["event"] = kind;
  for (auto& [k, v] : fields.items()) line[k] = v;
  const std::string text = line.dump() + "\n";
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t w = ::write(fd_, text.data() + done, text.size() - done);
    if (w < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(fmt::format("{}: write failed: {}", path_, std::strerror(errno)));
    }
    done += static_cast<std::size_t>(w);
  }
  return next_seq_++;
}

std::vector<nlohmann::json> read_event_log(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot open event log", path));
  std::vector<std::string> lines;
  std::string s;
  bool last_complete = true;
  {
    std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    last_complete = all.empty() || all.back() == '\n';
    std::size_t a = 0;
    while (a < all.size()) {
      const std::size_t b = all.find('\n', a);
      lines.push_back(all.substr(a, b == std::string::npos ? std::string::npos : b - a));
      if (b == std::string::npos) break;
      a = b + 1;
    }
  }
  std::vector<nlohmann::json> events;
  for (std::size_t k = 0; k < lines.size(); ++k) {
    if (lines[k].find_first_not_of(" \t\r") == std::string::npos) continue;
    const bool partial_tail = k + 1 == lines.size() && !last_complete;
    try {
      events.push_back(nlohmann::json::parse(lines[k]));
    } catch (const nlohmann::json::exception& e) {
      if (partial_tail) break;  // a kill mid-write: readers skip it
      throw std::runtime_error(fmt::format("{}:{}: malformed event: {}", path, k + 1, e.what()));
    }
  }
  return events;
}

long truncate_event_log(const std::string& path, long long last_step) {
  std::vector<nlohmann::json> kept;
  for (auto& e : read_event_log(path))
    if (!e.contains("logged_step") || e["logged_step"].get<long long>() <= last_step)
      kept.push_back(e);
  std::string text;
  for (const auto& e : kept) text += e.dump() + "\n";
  write_file_atomically(path, text);
  long next = 0;
  for (const auto& e : kept)
    if (e.contains("seq")) next = std::max(next, e["seq"].get<long>() + 1);
  return next;
}

}  // namespace silodem
