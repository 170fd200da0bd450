#pragma once
// Private to the library: silences PCL's console while one of our calls runs. PCL's verbosity is
// process-wide, so every user holds the same mutex (cloud I/O in geometry, registration in perception).
#include <mutex>

#include <pcl/console/print.h>

namespace dishload::internal {

class QuietPcl {
 public:
  QuietPcl() : lock_(Mutex()), previous_(pcl::console::getVerbosityLevel()) {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  }
  ~QuietPcl() { pcl::console::setVerbosityLevel(previous_); }
  QuietPcl(const QuietPcl&) = delete;
  QuietPcl& operator=(const QuietPcl&) = delete;

 private:
  static std::mutex& Mutex();
  std::lock_guard<std::mutex> lock_;
  pcl::console::VERBOSITY_LEVEL previous_;
};

}  // namespace dishload::internal
