#include "progress_reporter.hpp"

#include <cmath>

#include <fmt/format.h>

namespace silodem {

namespace {

/// Seconds between refreshes of the live line.
constexpr double kLiveEvery = 0.25;
/// Steps between looks at the clock.
constexpr Step kClockEvery = 16;

double seconds(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

}  // namespace

std::string format_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const long t = std::lround(s);
  if (t >= 3600) return fmt::format("{}h{:02}m", t / 3600, (t % 3600) / 60);
  if (t >= 60) return fmt::format("{}m{:02}s", t / 60, t % 60);
  return fmt::format("{}s", t);
}

ProgressReporter::ProgressReporter(RunLog& log, std::function<std::string()> exits_text,
                                   Step end_step, double every_seconds)
    : log_(log), exits_text_(std::move(exits_text)), end_step_(end_step), every_(every_seconds) {}

void ProgressReporter::on_start(const Simulation& sim) {
  start_ = last_live_ = last_plain_ = window_t_ = Clock::now();
  start_step_ = window_step_ = sim.step_count();
}

std::string ProgressReporter::line(const Simulation& sim, Clock::time_point now) {
  const double dt_wall = seconds(now - window_t_);
  if (dt_wall > 0.05) {
    rate_ = static_cast<double>(sim.step_count() - window_step_) / dt_wall;
    window_t_ = now;
    window_step_ = sim.step_count();
  } else if (rate_ == 0 && seconds(now - start_) > 0) {
    rate_ = static_cast<double>(sim.step_count() - start_step_) / seconds(now - start_);
  }
  const double eta = rate_ > 0 ? static_cast<double>(end_step_ - sim.step_count()) / rate_ : -1;
  return fmt::format("step {}/{}  t {:.3f} tau  {:.0f} steps/s  ETA {}  out: {}",
                     sim.step_count(), end_step_, sim.time(), rate_, format_duration(eta),
                     exits_text_());
}

void ProgressReporter::on_step(const Simulation& sim) {
  if (sim.step_count() % kClockEvery != 0) return;
  const Clock::time_point now = Clock::now();
  const bool plain = every_ > 0 && seconds(now - last_plain_) >= every_;
  const bool live = log_.live_enabled() && seconds(now - last_live_) >= kLiveEvery;
  if (!plain && !live) return;
  const std::string text = line(sim, now);
  if (plain) {
    last_plain_ = now;
    if (log_.live_enabled())
      log_.file_only("progress: " + text);
    else
      log_.info("progress: " + text);
  }
  if (live) {
    last_live_ = now;
    log_.live(text);
  }
}

void ProgressReporter::on_end(const Simulation& sim) {
  log_.live("");
  const double s = seconds(Clock::now() - start_);
  log_.info(fmt::format("progress: step {}/{}  t {:.3f} tau  {:.0f} steps/s  out: {}",
                        sim.step_count(), end_step_, sim.time(),
                        s > 0 ? static_cast<double>(sim.step_count() - start_step_) / s : 0.0,
                        exits_text_()));
}

}  // namespace silodem
