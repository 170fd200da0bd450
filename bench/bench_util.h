#pragma once
// Small helpers shared by the benchmarks: a monotonic clock, order statistics, a table and the one JSON
// line each benchmark ends with.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace dishload::bench {

inline double NowSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// q-quantile (0..1) of the samples by linear interpolation between order statistics.
inline double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const size_t i = static_cast<size_t>(pos);
  const double f = pos - i;
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

/// The CPU model, for the record in BENCHMARKS.md.
inline std::string CpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      return colon == std::string::npos ? line : line.substr(colon + 2);
    }
  }
  return "unknown";
}

/// Accumulates "key": value pairs and prints them as one JSON object on one line.
class JsonLine {
 public:
  explicit JsonLine(const std::string& bench) { Add("bench", bench); }
  void Add(const std::string& key, const std::string& value) { items_.push_back("\"" + key + "\":\"" + value + "\""); }
  void Add(const std::string& key, double value) {
    std::ostringstream os;
    os.precision(6);
    os << value;
    items_.push_back("\"" + key + "\":" + os.str());
  }
  void Add(const std::string& key, int value) { items_.push_back("\"" + key + "\":" + std::to_string(value)); }
  void Print() const {
    std::string s = "{";
    for (size_t i = 0; i < items_.size(); ++i) s += (i ? "," : "") + items_[i];
    s += ",\"cpu\":\"" + CpuModel() + "\",\"hardware_threads\":" + std::to_string(std::thread::hardware_concurrency()) + "}";
    std::printf("%s\n", s.c_str());
  }

 private:
  std::vector<std::string> items_;
};

}  // namespace dishload::bench
