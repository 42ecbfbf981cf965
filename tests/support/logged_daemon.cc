#include "tests/support/logged_daemon.h"

#include <sstream>

#include "common/base/files.h"

namespace fedec::testing {

StatusOr<ChildProcess> StartLoggedDaemon(std::vector<std::string> argv,
                                         const std::string& log_path, int death_signal) {
  ChildOptions options;
  options.argv = std::move(argv);
  options.stdout_to = ChildOutput::AppendToFile(log_path);
  options.stderr_to = ChildOutput::LikeStdout();
  options.death_signal = death_signal;
  return ChildProcess::Start(std::move(options));
}

std::string LogFileTail(const std::string& path, int max_lines) {
  StatusOr<std::string> text = base::ReadFile(path);
  if (!text.ok()) return "";
  std::vector<std::string> lines;
  std::istringstream in(*text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  std::string tail;
  const size_t keep = max_lines > 0 ? static_cast<size_t>(max_lines) : 0;
  const size_t from = lines.size() > keep ? lines.size() - keep : 0;
  for (size_t i = from; i < lines.size(); ++i) tail += lines[i] + "\n";
  return tail;
}

}  // namespace fedec::testing
