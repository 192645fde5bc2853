#include "agronav/process.hpp"

#include <algorithm>
#include <cstdlib>

#include "agronav/error.hpp"
#include "agronav/memory.hpp"
#include "agronav/threading.hpp"

namespace agronav {

ProcessSettings SetUpProcess(const ProcessOptions& options) {
  if (!options.isa.empty()) {
    const Isa limit = ParseIsa(options.isa);
    const Isa expected = std::min(limit, CpuIsa());
    const char* before = std::getenv("AGRONAV_ISA");
    const std::string previous = before ? before : "";
    setenv("AGRONAV_ISA", options.isa.c_str(), 1);
    // ActiveIsa() is fixed at its first call: a later request cannot change it.
    if (ActiveIsa() != expected) {
      if (before) setenv("AGRONAV_ISA", previous.c_str(), 1);
      else unsetenv("AGRONAV_ISA");
      throw ConfigError("isa = " + options.isa + ": the route is already " + ToString(ActiveIsa()) +
                        " in this process; call SetUpProcess first, before any model is loaded");
    }
  }
  ConfigureCpuIsa();
  if (options.keep_freed_memory) KeepFreedMemory();
  ProcessSettings settings;
  settings.threads = ConfigureThreads(options.threads);
  settings.isa = ActiveIsa();
  settings.report = IsaReport();
  return settings;
}

}  // namespace agronav
