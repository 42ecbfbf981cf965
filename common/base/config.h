// ConfigSchema: a declarative table of a program's configuration keys (Redis style),
// filled from a TOML file and overridden by command-line flags.
//
// Each key has a TOML name (dotted for tables: "throttle.burst_bytes"), a flag derived
// from it ("--throttle-burst-bytes", or one given explicitly), a type, a range or a set
// of choices, a default (the value the bound variable holds when it is registered) and a
// help text. Precedence: default < config file < flag. Every error names where the value
// came from (the file or the flag), the key and the bad value:
//   config /etc/fedec/server.toml: key 'min_pts' = 0 is out of range [1, 1000]
//   flag --min-pts: 'two' is not an integer (key 'min_pts')
// Unknown keys in a file are errors too, so that a misspelt key is never silently
// ignored.
//
//   ServerConfig c;
//   ConfigSchema schema("fedec-server", "The Fed-EC server daemon.");
//   schema.Int("min_pts", &c.min_pts, 1, 1000, "DBSCAN minPts");
//   ASSIGN_OR_RETURN(CommandLine cl, schema.Parse(argc, argv));
//   if (cl.exit) return cl.exit_code;   // --help or --print-config was handled.
//
// Thread-safety: not thread-safe; configure before starting threads. The bound variables
// must outlive the schema.
#ifndef FEDEC_COMMON_BASE_CONFIG_H_
#define FEDEC_COMMON_BASE_CONFIG_H_

#include <concepts>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "common/base/status.h"
#include "common/base/statusor.h"

namespace fedec::base {

using ConfigValue = std::variant<int64_t, double, std::string, bool>;

enum class ConfigKind { kInt, kDouble, kString, kBool };

struct ConfigKey {
  std::string key;         // TOML name, e.g. "round_deadline_s".
  std::string flag;        // Without dashes, e.g. "round-deadline-s".
  std::string help;
  std::string constraint;  // "range [1, 86400]", "one of a|b", or empty.
  ConfigKind kind;
  std::function<Status(const ConfigValue&)> set;  // Validates, then stores.
  std::function<ConfigValue()> get;
};

// The outcome of Parse when it succeeded.
struct CommandLine {
  bool exit = false;  // --help or --print-config was handled; exit with exit_code.
  int exit_code = 0;
  std::string config_file;               // The --config file, if one was given.
  std::vector<std::string> positionals;  // Only when AllowPositionals was called.
};

class ConfigSchema {
 public:
  // `with_config_file` adds --config FILE and --print-config.
  ConfigSchema(std::string program, std::string description, bool with_config_file = true);

  template <std::integral I>
  ConfigSchema& Int(std::string key, I* target, int64_t min, int64_t max,
                    std::string help) {
    const std::string name = key;
    std::string range = RangeText(static_cast<double>(min), static_cast<double>(max), true);
    AddKey(std::move(key), ConfigKind::kInt, std::move(help), range,
           [target, min, max, name, range](const ConfigValue& v) -> Status {
             int64_t x = std::get<int64_t>(v);
             if (x < min || x > max) return OutOfRange(name, std::to_string(x), range);
             *target = static_cast<I>(x);
             return OkStatus();
           },
           [target] { return ConfigValue(static_cast<int64_t>(*target)); });
    return *this;
  }
  ConfigSchema& Double(std::string key, double* target, double min, double max,
                       std::string help);
  // `validate`, when given, checks the text and returns an error message part on failure.
  ConfigSchema& String(std::string key, std::string* target, std::string help,
                       std::function<Status(std::string_view)> validate = nullptr);
  ConfigSchema& Choice(std::string key, std::string* target,
                       std::vector<std::string> choices, std::string help);
  ConfigSchema& Bool(std::string key, bool* target, std::string help);

  // Gives the most recently added key a flag name other than the derived one.
  ConfigSchema& WithFlag(std::string flag);

  // Accepts positional arguments (returned in CommandLine::positionals).
  ConfigSchema& AllowPositionals(std::string name, std::string help);

  // Applies every key of a TOML document. `source` names it in errors.
  Status LoadToml(std::string_view toml_text, std::string_view source);
  Status LoadTomlFile(const std::string& path);

  // Parses argv[1..argc): --config FILE is loaded first, then the flags applied on top.
  // --help prints usage to stdout; --print-config prints the effective configuration as
  // a commented TOML file; both return CommandLine::exit = true.
  StatusOr<CommandLine> Parse(int argc, const char* const* argv);

  // The effective configuration as TOML, each key preceded by its help as a comment.
  std::string ToToml() const;
  // The usage text printed by --help.
  std::string HelpText() const;

  const std::vector<ConfigKey>& keys() const { return keys_; }
  const std::string& program() const { return program_; }

 private:
  void AddKey(std::string key, ConfigKind kind, std::string help, std::string constraint,
              std::function<Status(const ConfigValue&)> set,
              std::function<ConfigValue()> get);
  static std::string RangeText(double min, double max, bool integral);
  static Status OutOfRange(const std::string& key, const std::string& value,
                           const std::string& range);
  const ConfigKey* Find(std::string_view key) const;

  std::string program_;
  std::string description_;
  bool with_config_file_;
  std::string positional_name_;
  std::string positional_help_;
  std::vector<ConfigKey> keys_;
};

// Formats a value as TOML would write it ("text" quoted, numbers and booleans bare).
std::string ConfigValueToToml(const ConfigValue& value);

}  // namespace fedec::base

#endif  // FEDEC_COMMON_BASE_CONFIG_H_
