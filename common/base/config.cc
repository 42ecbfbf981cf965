#include "common/base/config.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include "CLI/CLI.hpp"
#include "common/base/files.h"
#include "fmt/format.h"
#include "toml++/toml.h"

namespace fedec::base {
namespace {

std::string DeriveFlag(std::string_view key) {
  std::string flag(key);
  for (char& c : flag) {
    if (c == '_' || c == '.') c = '-';
  }
  return flag;
}

std::string KindName(ConfigKind kind) {
  switch (kind) {
    case ConfigKind::kInt: return "an integer";
    case ConfigKind::kDouble: return "a number";
    case ConfigKind::kString: return "a string";
    case ConfigKind::kBool: return "a boolean";
  }
  return "?";
}

std::string FormatNumber(double x) {
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return fmt::format("{}", x);
}

// Converts command-line text to the key's type; the message says what the text was.
StatusOr<ConfigValue> ParseFlagText(const ConfigKey& key, const std::string& text) {
  auto bad = [&] {
    return InvalidArgumentError(fmt::format("'{}' is not {} (key '{}')", text,
                                            KindName(key.kind), key.key));
  };
  switch (key.kind) {
    case ConfigKind::kInt: {
      int64_t value = 0;
      auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
      if (ec != std::errc() || end != text.data() + text.size() || text.empty()) {
        return bad();
      }
      return ConfigValue(value);
    }
    case ConfigKind::kDouble: {
      if (text.empty()) return bad();
      char* end = nullptr;
      double value = std::strtod(text.c_str(), &end);
      if (end != text.c_str() + text.size() || !std::isfinite(value)) return bad();
      return ConfigValue(value);
    }
    case ConfigKind::kString: return ConfigValue(text);
    case ConfigKind::kBool: {
      if (text == "true" || text == "1" || text == "yes" || text.empty()) {
        return ConfigValue(true);
      }
      if (text == "false" || text == "0" || text == "no") return ConfigValue(false);
      return bad();
    }
  }
  return bad();
}

std::string NodeText(const toml::node& node) {
  if (const auto* text = node.as_string()) return fmt::format("\"{}\"", text->get());
  std::ostringstream os;
  node.visit([&os](const auto& value) { os << value; });
  return os.str();
}

StatusOr<ConfigValue> ConvertNode(const ConfigKey& key, const toml::node& node) {
  switch (key.kind) {
    case ConfigKind::kInt:
      if (auto v = node.value_exact<int64_t>()) return ConfigValue(*v);
      break;
    case ConfigKind::kDouble:
      if (node.is_integer()) return ConfigValue(static_cast<double>(*node.value<int64_t>()));
      if (auto v = node.value_exact<double>(); v && std::isfinite(*v)) {
        return ConfigValue(*v);
      }
      break;
    case ConfigKind::kString:
      if (auto v = node.value_exact<std::string>()) return ConfigValue(*v);
      break;
    case ConfigKind::kBool:
      if (auto v = node.value_exact<bool>()) return ConfigValue(*v);
      break;
  }
  return InvalidArgumentError(fmt::format("key '{}' = {} is not {}", key.key,
                                          NodeText(node), KindName(key.kind)));
}

}  // namespace

std::string ConfigValueToToml(const ConfigValue& value) {
  struct Visitor {
    std::string operator()(int64_t x) const { return std::to_string(x); }
    std::string operator()(double x) const {
      std::string s = fmt::format("{}", x);
      if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
      return s;
    }
    std::string operator()(const std::string& x) const {
      std::ostringstream os;
      os << toml::value<std::string>(x);
      return os.str();
    }
    std::string operator()(bool x) const { return x ? "true" : "false"; }
  };
  return std::visit(Visitor{}, value);
}

ConfigSchema::ConfigSchema(std::string program, std::string description,
                           bool with_config_file)
    : program_(std::move(program)),
      description_(std::move(description)),
      with_config_file_(with_config_file) {}

void ConfigSchema::AddKey(std::string key, ConfigKind kind, std::string help,
                          std::string constraint,
                          std::function<Status(const ConfigValue&)> set,
                          std::function<ConfigValue()> get) {
  CHECK(Find(key) == nullptr) << "config key '" << key << "' registered twice";
  std::string flag = DeriveFlag(key);
  keys_.push_back(ConfigKey{std::move(key), std::move(flag), std::move(help),
                            std::move(constraint), kind, std::move(set), std::move(get)});
}

std::string ConfigSchema::RangeText(double min, double max, bool integral) {
  auto text = [integral](double x) {
    if (integral && x <= -9.2e18) return std::string("-inf");
    if (integral && x >= 9.2e18) return std::string("inf");
    return integral ? std::to_string(static_cast<int64_t>(x)) : FormatNumber(x);
  };
  return fmt::format("range [{}, {}]", text(min), text(max));
}

Status ConfigSchema::OutOfRange(const std::string& key, const std::string& value,
                                const std::string& range) {
  return OutOfRangeError(fmt::format("key '{}' = {} is out of {}", key, value, range));
}

ConfigSchema& ConfigSchema::Double(std::string key, double* target, double min, double max,
                                   std::string help) {
  std::string k = key;
  std::string range = RangeText(min, max, false);
  AddKey(std::move(key), ConfigKind::kDouble, std::move(help), range,
         [target, min, max, k, range](const ConfigValue& v) -> Status {
           double x = std::get<double>(v);
           if (!(x >= min && x <= max)) return OutOfRange(k, FormatNumber(x), range);
           *target = x;
           return OkStatus();
         },
         [target] { return ConfigValue(*target); });
  return *this;
}

ConfigSchema& ConfigSchema::String(std::string key, std::string* target, std::string help,
                                   std::function<Status(std::string_view)> validate) {
  std::string k = key;
  AddKey(std::move(key), ConfigKind::kString, std::move(help), "",
         [target, validate, k](const ConfigValue& v) -> Status {
           const std::string& x = std::get<std::string>(v);
           if (validate) {
             if (Status s = validate(x); !s.ok()) {
               return Status(s.code(), fmt::format("key '{}' = \"{}\": {}", k, x,
                                                   s.message()));
             }
           }
           *target = x;
           return OkStatus();
         },
         [target] { return ConfigValue(*target); });
  return *this;
}

ConfigSchema& ConfigSchema::Choice(std::string key, std::string* target,
                                   std::vector<std::string> choices, std::string help) {
  std::string joined;
  for (const auto& c : choices) joined += (joined.empty() ? "" : "|") + c;
  std::string k = key;
  AddKey(std::move(key), ConfigKind::kString, std::move(help), "one of " + joined,
         [target, choices, joined, k](const ConfigValue& v) -> Status {
           const std::string& x = std::get<std::string>(v);
           for (const auto& c : choices) {
             if (c == x) {
               *target = x;
               return OkStatus();
             }
           }
           return InvalidArgumentError(
               fmt::format("key '{}' = \"{}\" is not one of {}", k, x, joined));
         },
         [target] { return ConfigValue(*target); });
  return *this;
}

ConfigSchema& ConfigSchema::Bool(std::string key, bool* target, std::string help) {
  AddKey(std::move(key), ConfigKind::kBool, std::move(help), "",
         [target](const ConfigValue& v) -> Status {
           *target = std::get<bool>(v);
           return OkStatus();
         },
         [target] { return ConfigValue(*target); });
  return *this;
}

ConfigSchema& ConfigSchema::WithFlag(std::string flag) {
  CHECK(!keys_.empty()) << "WithFlag before any key";
  keys_.back().flag = std::move(flag);
  return *this;
}

ConfigSchema& ConfigSchema::AllowPositionals(std::string name, std::string help) {
  positional_name_ = std::move(name);
  positional_help_ = std::move(help);
  return *this;
}

const ConfigKey* ConfigSchema::Find(std::string_view key) const {
  for (const auto& k : keys_) {
    if (k.key == key) return &k;
  }
  return nullptr;
}

Status ConfigSchema::LoadToml(std::string_view toml_text, std::string_view source) {
  const std::string where = fmt::format("config {}", source);
  toml::table table;
  try {
    table = toml::parse(toml_text, source);
  } catch (const toml::parse_error& e) {
    const auto& begin = e.source().begin;
    return InvalidArgumentError(fmt::format("{}: line {}, column {}: {}", where, begin.line,
                                            begin.column, e.description()));
  }
  // Walks the tables depth first, naming leaves by their dotted path.
  std::function<Status(const toml::table&, const std::string&)> walk =
      [&](const toml::table& t, const std::string& prefix) -> Status {
    for (const auto& [name, node] : t) {
      std::string path = prefix.empty() ? std::string(name.str())
                                        : prefix + "." + std::string(name.str());
      if (const toml::table* sub = node.as_table()) {
        RETURN_IF_ERROR(walk(*sub, path));
        continue;
      }
      const ConfigKey* key = Find(path);
      if (key == nullptr) {
        return InvalidArgumentError(fmt::format(
            "{}: unknown key '{}' (line {}); see `{} --help` for the keys", where, path,
            node.source().begin.line, program_));
      }
      StatusOr<ConfigValue> value = ConvertNode(*key, node);
      if (!value.ok()) return value.status().WithContext(where);
      RETURN_IF_ERROR(key->set(*value).WithContext(where));
    }
    return OkStatus();
  };
  return walk(table, "");
}

Status ConfigSchema::LoadTomlFile(const std::string& path) {
  StatusOr<std::string> text = ReadFileCapped(path, 1 << 20);
  if (!text.ok()) return text.status().WithContext("loading config");
  return LoadToml(*text, path);
}

namespace {

// The CLI11 view of a schema: one option per key, capturing text for later conversion.
struct CliBinding {
  std::unique_ptr<CLI::App> app;
  std::string config_file;
  bool print_config = false;
  std::vector<std::string> texts;
  std::unique_ptr<bool[]> bools;  // Targets CLI11 writes bare flags into.
  std::vector<CLI::Option*> options;
  std::vector<std::string> positionals;
};

}  // namespace

static std::unique_ptr<CliBinding> BuildCli(const ConfigSchema& schema,
                                            const std::string& description,
                                            bool with_config_file,
                                            const std::string& positional_name,
                                            const std::string& positional_help) {
  auto b = std::make_unique<CliBinding>();
  b->app = std::make_unique<CLI::App>(description, schema.program());
  b->app->get_formatter()->column_width(36);
  const auto& keys = schema.keys();
  b->texts.resize(keys.size());
  b->bools = std::make_unique<bool[]>(keys.size());
  b->options.resize(keys.size());
  if (with_config_file) {
    b->app->add_option("--config", b->config_file,
                       "TOML config file; flags override its keys");
    b->app->add_flag("--print-config", b->print_config,
                     "print the effective configuration as TOML and exit");
  }
  for (size_t i = 0; i < keys.size(); ++i) {
    const ConfigKey& key = keys[i];
    std::string help = key.help;
    help += fmt::format(" [key {}; default {}", key.key, ConfigValueToToml(key.get()));
    if (!key.constraint.empty()) help += "; " + key.constraint;
    help += "]";
    if (key.kind == ConfigKind::kBool) {
      // The flag's text ("--join", "--join=false") is read from results() after parsing.
      b->options[i] = b->app->add_flag("--" + key.flag, b->bools[i], help);
    } else {
      b->options[i] = b->app->add_option("--" + key.flag, b->texts[i], help)
                          ->type_name(key.kind == ConfigKind::kInt      ? "INT"
                                      : key.kind == ConfigKind::kDouble ? "NUM"
                                                                        : "TEXT");
    }
  }
  if (!positional_name.empty()) {
    b->app->add_option(positional_name, b->positionals, positional_help);
  }
  return b;
}

std::string ConfigSchema::HelpText() const {
  auto b = BuildCli(*this, description_, with_config_file_, positional_name_,
                    positional_help_);
  return b->app->help();
}

StatusOr<CommandLine> ConfigSchema::Parse(int argc, const char* const* argv) {
  auto b = BuildCli(*this, description_, with_config_file_, positional_name_,
                    positional_help_);
  CommandLine result;
  try {
    b->app->parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << b->app->help();
    result.exit = true;
    return result;
  } catch (const CLI::ParseError& e) {
    return InvalidArgumentError(
        fmt::format("{}: {} (see `{} --help`)", program_, e.what(), program_));
  }
  result.config_file = b->config_file;
  if (!b->config_file.empty()) RETURN_IF_ERROR(LoadTomlFile(b->config_file));
  for (size_t i = 0; i < keys_.size(); ++i) {
    if (b->options[i]->count() == 0) continue;
    const ConfigKey& key = keys_[i];
    std::string text = b->options[i]->results().empty() ? std::string()
                                                        : b->options[i]->results().back();
    if (key.kind == ConfigKind::kBool) {
      // CLI11 hands a bare flag over as "true" or a count; an explicit =value as is.
      if (text.empty() || text == "1") text = "true";
      if (text == "0" || text == "-1") text = "false";
    }
    const std::string where = "flag --" + key.flag;
    StatusOr<ConfigValue> value = ParseFlagText(key, text);
    if (!value.ok()) return value.status().WithContext(where);
    RETURN_IF_ERROR(key.set(*value).WithContext(where));
  }
  result.positionals = b->positionals;
  if (b->print_config) {
    std::cout << ToToml();
    result.exit = true;
  }
  return result;
}

std::string ConfigSchema::ToToml() const {
  std::string out = fmt::format("# {}: {}\n", program_, description_);
  // Top-level keys first, then one [table] per dotted prefix, as TOML requires.
  std::map<std::string, std::vector<const ConfigKey*>> tables;
  for (const auto& key : keys_) {
    size_t dot = key.key.rfind('.');
    tables[dot == std::string::npos ? "" : key.key.substr(0, dot)].push_back(&key);
  }
  for (const auto& [table, keys] : tables) {
    if (!table.empty()) out += fmt::format("\n[{}]\n", table);
    for (const ConfigKey* key : keys) {
      std::string leaf = table.empty() ? key->key : key->key.substr(table.size() + 1);
      out += fmt::format("\n# {}", key->help);
      if (!key->constraint.empty()) out += fmt::format(" ({})", key->constraint);
      out += fmt::format(". Flag: --{}.\n{} = {}\n", key->flag, leaf,
                         ConfigValueToToml(key->get()));
    }
  }
  return out;
}

}  // namespace fedec::base
