// Per-stage wall-clock timings of a detection, in the order the stages ran,
// and a progress hook for stages that take long.
#pragma once

#include <chrono>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace dome::detect {

struct Timings {
  std::vector<std::pair<std::string, double>> stages;  // name, seconds
  double total = 0;
  void add(const std::string& name, double seconds);
  double get(const std::string& name) const;  // 0 if absent
};

// Called with a stage name when it starts and with done = true when it ends;
// `dome detect` uses it to report stages that run longer than a second.
using ProgressFn = std::function<void(const std::string& stage, bool done)>;

// Times a stage into `timings` (RAII), telling `progress` about it.
class StageTimer {
 public:
  StageTimer(Timings& timings, std::string name, const ProgressFn& progress);
  ~StageTimer();
  StageTimer(const StageTimer&) = delete;
  StageTimer& operator=(const StageTimer&) = delete;

 private:
  Timings& timings_;
  std::string name_;
  const ProgressFn& progress_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace dome::detect
