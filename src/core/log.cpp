#include "dishload/core/log.h"

#include <iostream>
#include <mutex>

namespace dishload {
namespace {
std::mutex& SinkMutex() {
  static std::mutex m;
  return m;
}
WarningSink& Sink() {
  static WarningSink s;
  return s;
}
}  // namespace

void Warn(const std::string& message) {
  std::lock_guard<std::mutex> lock(SinkMutex());
  if (Sink()) {
    Sink()(message);
  } else {
    std::cerr << "dishload warning: " << message << "\n";
  }
}

WarningSink SetWarningSink(WarningSink sink) {
  std::lock_guard<std::mutex> lock(SinkMutex());
  WarningSink previous = std::move(Sink());
  Sink() = std::move(sink);
  return previous;
}

}  // namespace dishload
