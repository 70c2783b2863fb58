#include "dome/detect/timings.hpp"

namespace dome::detect {

void Timings::add(const std::string& name, double seconds) {
  for (auto& [n, s] : stages)
    if (n == name) {
      s += seconds;
      return;
    }
  stages.emplace_back(name, seconds);
}

double Timings::get(const std::string& name) const {
  for (const auto& [n, s] : stages)
    if (n == name) return s;
  return 0;
}

StageTimer::StageTimer(Timings& timings, std::string name, const ProgressFn& progress)
    : timings_(timings),
      name_(std::move(name)),
      progress_(progress),
      start_(std::chrono::steady_clock::now()) {
  if (progress_) progress_(name_, false);
}

StageTimer::~StageTimer() {
  timings_.add(name_,
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count());
  if (progress_) progress_(name_, true);
}

}  // namespace dome::detect
