#include "tests/support/process_sample.h"

#include <unistd.h>

#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "common/base/descriptors.h"
#include "common/base/files.h"
#include "fmt/format.h"

namespace fedec::testing {
namespace {

// The number after `key:` in /proc/PID/status, in kB; 0 when absent.
int64_t StatusField(const std::string& status, std::string_view key) {
  size_t at = status.find(fmt::format("\n{}:", key));
  if (at == std::string::npos) return 0;
  return std::strtoll(status.c_str() + at + key.size() + 2, nullptr, 10);
}

}  // namespace

StatusOr<ProcessSample> SampleProcess(pid_t pid) {
  const std::string dir = fmt::format("/proc/{}", pid);
  ASSIGN_OR_RETURN(std::string status, base::ReadFile(dir + "/status"));
  ASSIGN_OR_RETURN(std::string stat, base::ReadFile(dir + "/stat"));
  ProcessSample s;
  s.rss_mb = static_cast<double>(StatusField(status, "VmRSS")) / 1024.0;
  s.peak_rss_mb = static_cast<double>(StatusField(status, "VmHWM")) / 1024.0;
  s.threads = StatusField(status, "Threads");
  // Fields after the parenthesised command name: state is field 3, utime 14, stime 15.
  size_t close = stat.rfind(')');
  if (close == std::string::npos) return DataLossError(dir + "/stat: no command name");
  std::vector<std::string> fields;
  for (size_t p = close + 2; p < stat.size();) {
    size_t e = stat.find(' ', p);
    fields.push_back(stat.substr(p, e == std::string::npos ? std::string::npos : e - p));
    if (e == std::string::npos) break;
    p = e + 1;
  }
  if (fields.size() < 13) return DataLossError(dir + "/stat: too few fields");
  const double ticks = static_cast<double>(::sysconf(_SC_CLK_TCK));
  s.cpu_s =
      (std::strtod(fields[11].c_str(), nullptr) + std::strtod(fields[12].c_str(), nullptr)) / ticks;
  ASSIGN_OR_RETURN(s.open_fds, base::OpenDescriptorCount(pid));
  return s;
}

}  // namespace fedec::testing
