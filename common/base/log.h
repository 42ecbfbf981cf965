// Logging: leveled log lines on stderr through spdlog, with a context of key=value
// fields (robot, round, peer) carried by a Logger value.
//
//   base::Logger log = base::Logger().With("robot", id).With("round", round);
//   log.Info("uploaded {} bytes in {:.2f} s", bytes, seconds);
//   // -> 2026-12-13 10:00:00.123 info [robot=r3 round=5] uploaded 52118 bytes in 0.04 s
//
// Under systemd (JOURNAL_STREAM is set) lines carry the journal's "<N>" priority prefix
// and no timestamp, since journald adds its own.
//
// Thread-safety: InitLogging must be called before other threads log. Logger values are
// immutable; logging from several threads at once is safe.
#ifndef FEDEC_COMMON_BASE_LOG_H_
#define FEDEC_COMMON_BASE_LOG_H_

#include <string>
#include <string_view>
#include <utility>

#include "common/base/statusor.h"
#include "fmt/format.h"
#include "spdlog/spdlog.h"

namespace fedec::base {

enum class LogLevel { kDebug, kInfo, kWarning, kError };

// Parses "debug", "info", "warning" (or "warn"), "error".
StatusOr<LogLevel> ParseLogLevel(std::string_view name);

// Sets up the process-wide logger for `program` at `level`.
void InitLogging(std::string_view program, LogLevel level);
void SetLogLevel(LogLevel level);

class Logger {
 public:
  Logger() = default;

  // A copy of this logger with one more context field.
  template <typename T>
  Logger With(std::string_view key, const T& value) const {
    Logger out = *this;
    out.prefix_ += fmt::format("{}{}={}", out.prefix_.empty() ? "" : " ", key, value);
    return out;
  }

  template <typename... Args>
  void Debug(fmt::format_string<Args...> format, Args&&... args) const {
    Log(spdlog::level::debug, format, std::forward<Args>(args)...);
  }
  template <typename... Args>
  void Info(fmt::format_string<Args...> format, Args&&... args) const {
    Log(spdlog::level::info, format, std::forward<Args>(args)...);
  }
  template <typename... Args>
  void Warning(fmt::format_string<Args...> format, Args&&... args) const {
    Log(spdlog::level::warn, format, std::forward<Args>(args)...);
  }
  template <typename... Args>
  void Error(fmt::format_string<Args...> format, Args&&... args) const {
    Log(spdlog::level::err, format, std::forward<Args>(args)...);
  }

  const std::string& context() const { return prefix_; }

 private:
  template <typename... Args>
  void Log(spdlog::level::level_enum level, fmt::format_string<Args...> format,
           Args&&... args) const {
    auto* logger = spdlog::default_logger_raw();
    if (!logger->should_log(level)) return;
    std::string message = fmt::format(format, std::forward<Args>(args)...);
    if (prefix_.empty()) {
      logger->log(level, "{}", message);
    } else {
      logger->log(level, "[{}] {}", prefix_, message);
    }
  }

  std::string prefix_;
};

}  // namespace fedec::base

#endif  // FEDEC_COMMON_BASE_LOG_H_
