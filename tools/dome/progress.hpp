// Progress on stderr for `dome detect` / `dome demo`: a stage that runs
// longer than a second gets a line on stderr every second until it ends.
#pragma once

#include <chrono>
#include <condition_variable>
#include <iostream>
#include <mutex>
#include <string>
#include <thread>

#include "dome/detect/timings.hpp"

namespace dome::cli {

class SlowStageReporter {
 public:
  SlowStageReporter() : watcher_([this] { loop(); }) {}
  ~SlowStageReporter() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    watcher_.join();
  }
  detect::ProgressFn callback() {
    return [this](const std::string& stage, bool done) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (done) {
        if (stage_ == stage) stage_.clear();
      } else {
        stage_ = stage;
        start_ = std::chrono::steady_clock::now();
      }
    };
  }

 private:
  void loop() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (!stop_) {
      cv_.wait_for(lock, std::chrono::seconds(1));
      if (stop_ || stage_.empty()) continue;
      const double s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
      if (s >= 1.0)
        std::cerr << "dome: " << stage_ << " running for " << static_cast<int>(s) << " s...\n";
    }
  }
  std::mutex mutex_;
  std::condition_variable cv_;
  std::string stage_;
  std::chrono::steady_clock::time_point start_;
  bool stop_ = false;
  std::thread watcher_;
};

}  // namespace dome::cli
