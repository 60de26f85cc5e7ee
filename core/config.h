#pragma once
// Configuration: YAML (yaml-cpp) checked against a schema of typed keys with defaults and ranges,
// `--set a.b.c=value` overrides, and validation that reports every problem at once.
//
// Key paths use dots for maps and `[]` for "any item of a sequence" in the schema
// (`capture.devices[].driver`); concrete paths in messages carry the index (`capture.devices[2].driver`).
// A key of type kMap or kAny accepts any sub-tree (validated later by the module that owns it).

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "core/result.h"

namespace station {

enum class ConfigType {
  kBool,
  kInt,
  kDouble,
  kString,
  kEnum,
  kDoubleList,
  kStringList,
  kSection,
  kList,
  kMap,
  kAny
};

// One key of the schema.
struct ConfigKey {
  std::string path;  // schema path, e.g. "sim.noise.preset" or "rig.heads[].name"
  ConfigType type = ConfigType::kString;
  std::string defaultValue;                               // YAML text of the default; empty = no default
  double min = -std::numeric_limits<double>::infinity();  // numbers (and list items): inclusive range
  double max = std::numeric_limits<double>::infinity();
  std::vector<std::string> choices;  // kEnum: the allowed values
  std::string unit;                  // shown in docs and messages ("m", "ms", ...)
  std::string doc;                   // one line: what it does
  bool required = false;             // must be present (in every item for keys under [])
};

// The set of keys a program accepts. Sections (maps) are implied by the keys below them.
class ConfigSchema {
 public:
  // Adds a key; returns *this for chaining. Parent sections are added implicitly.
  ConfigSchema& add(ConfigKey key);
  ConfigSchema& addBool(std::string path, bool def, std::string doc);
  ConfigSchema& addInt(std::string path, std::int64_t def, std::int64_t min, std::int64_t max,
                       std::string unit, std::string doc);
  ConfigSchema& addDouble(std::string path, double def, double min, double max, std::string unit,
                          std::string doc);
  ConfigSchema& addString(std::string path, std::string def, std::string doc);
  ConfigSchema& addEnum(std::string path, std::string def, std::vector<std::string> choices, std::string doc);
  // Merges every key of another schema (a module contributes its keys).
  ConfigSchema& merge(const ConfigSchema& other);

  const ConfigKey* find(const std::string& schemaPath) const;
  const std::vector<ConfigKey>& keys() const { return keys_; }
  // Schema paths of the direct children of a section ("" for the top level).
  std::vector<std::string> childNames(const std::string& sectionPath) const;
  // Markdown table of every key: key, type, default, range/choices, unit, meaning.
  std::string markdown() const;

 private:
  std::vector<ConfigKey> keys_;
};

// One thing wrong with a config: where, and what.
struct ConfigProblem {
  std::string path;      // concrete key path ("" for the whole file)
  std::string location;  // "file:line:column" when known
  std::string message;   // what is wrong and what is allowed
  std::string toString() const;
};

// A validated configuration. Getters fall back to the schema default for absent keys.
class Config {
 public:
  // Parses YAML text (name is used in messages), applies overrides "a.b.c=value" (value parsed as YAML),
  // then validates against the schema. The error lists every problem, one per line.
  static Result<Config> parse(const std::string& text, const std::string& name, const ConfigSchema& schema,
                              const std::vector<std::string>& overrides = {});
  // Reads a file and parses it as above.
  static Result<Config> load(const std::filesystem::path& path, const ConfigSchema& schema,
                             const std::vector<std::string>& overrides = {});
  // Every problem of a YAML tree against the schema (empty = valid).
  static std::vector<ConfigProblem> validate(const YAML::Node& root, const ConfigSchema& schema,
                                             const std::string& name);

  bool getBool(const std::string& path) const;
  std::int64_t getInt(const std::string& path) const;
  double getDouble(const std::string& path) const;
  std::string getString(const std::string& path) const;
  std::vector<double> getDoubleList(const std::string& path) const;
  std::vector<std::string> getStringList(const std::string& path) const;
  // True when the key is present in the file or overrides (not just defaulted).
  bool has(const std::string& path) const;
  // The raw node at a path (undefined node when absent), for kMap/kAny sub-trees.
  YAML::Node node(const std::string& path) const;
  // Number of items of a sequence key (0 when absent).
  std::size_t size(const std::string& path) const;
  // A view of item i of a sequence: paths inside it are relative ("driver" instead of "devices[1].driver").
  Config item(const std::string& path, std::size_t index) const;

  // The whole config as run, defaults filled in, as YAML text.
  std::string dumpEffective() const;
  const std::string& name() const { return name_; }

 private:
  Config(YAML::Node root, const ConfigSchema* schema, std::string name, std::string prefix,
         std::string schemaPrefix);
  const ConfigKey& keyFor(const std::string& path, ConfigType expected) const;
  YAML::Node valueOrDefault(const std::string& path, ConfigType expected) const;

  YAML::Node root_;
  const ConfigSchema* schema_;  // borrowed: the schema must outlive the config
  std::string name_;
  std::string prefix_;        // concrete prefix of an item view ("capture.devices[1].")
  std::string schemaPrefix_;  // schema prefix of an item view ("capture.devices[].")
};

// Applies one override "a.b[2].c=value" to a YAML tree (creating maps as needed).
Status applyOverride(YAML::Node& root, const std::string& assignment);

// Levenshtein distance, used for did-you-mean suggestions.
std::size_t editDistance(const std::string& a, const std::string& b);

}  // namespace station
