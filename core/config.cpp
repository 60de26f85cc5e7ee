#include "core/config.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/fs.h"

namespace station {
namespace {

// One step of a key path: a map key or a sequence index (index < 0 means "any item", written []).
struct PathStep {
  std::string name;
  long index = -2;  // -2: map key; -1: any item; >= 0: concrete index
  bool isIndex() const { return index != -2; }
};

Result<std::vector<PathStep>> splitPath(const std::string& path) {
  std::vector<PathStep> steps;
  std::size_t i = 0;
  while (i < path.size()) {
    if (path[i] == '[') {
      const std::size_t close = path.find(']', i);
      if (close == std::string::npos)
        return Error(ErrorCode::kInvalidArgument, "unclosed '[' in key " + path);
      const std::string inside = path.substr(i + 1, close - i - 1);
      PathStep step;
      if (inside.empty()) {
        step.index = -1;
      } else {
        if (!std::all_of(inside.begin(), inside.end(),
                         [](char c) { return std::isdigit(static_cast<unsigned char>(c)); }) ||
            inside.size() > 6) {
          return Error(ErrorCode::kInvalidArgument, "bad index [" + inside + "] in key " + path);
        }
        step.index = std::stol(inside);
      }
      steps.push_back(step);
      i = close + 1;
      if (i < path.size() && path[i] == '.') ++i;
      continue;
    }
    std::size_t end = path.find_first_of(".[", i);
    if (end == std::string::npos) end = path.size();
    if (end == i) return Error(ErrorCode::kInvalidArgument, "empty component in key '" + path + "'");
    steps.push_back({path.substr(i, end - i)});
    i = end;
    if (i < path.size() && path[i] == '.') ++i;
  }
  if (steps.empty()) return Error(ErrorCode::kInvalidArgument, "empty key");
  return steps;
}

// "a.b[3].c" -> "a.b[].c"
std::string schemaPathOf(const std::string& concrete) {
  std::string out;
  for (std::size_t i = 0; i < concrete.size(); ++i) {
    out += concrete[i];
    if (concrete[i] == '[') {
      while (i + 1 < concrete.size() && concrete[i + 1] != ']')
        ++i;
    }
  }
  return out;
}

std::string join(const std::string& prefix, const std::string& name) {
  return prefix.empty() ? name : prefix + "." + name;
}

// Looks a concrete path up without modifying the tree.
YAML::Node lookup(const YAML::Node& root, const std::string& path) {
  auto steps = splitPath(path);
  if (!steps) return YAML::Node(YAML::NodeType::Undefined);
  YAML::Node cur = root;
  for (const PathStep& step : *steps) {
    if (!cur.IsDefined() || cur.IsNull()) return YAML::Node(YAML::NodeType::Undefined);
    if (step.isIndex()) {
      if (!cur.IsSequence() || step.index < 0 || static_cast<std::size_t>(step.index) >= cur.size()) {
        return YAML::Node(YAML::NodeType::Undefined);
      }
      const YAML::Node& c = cur;
      cur.reset(c[static_cast<std::size_t>(step.index)]);
    } else {
      if (!cur.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
      const YAML::Node& c = cur;
      YAML::Node next = c[step.name];
      // A missing key yields an invalid "zombie" node whose Type() throws: never hand one out.
      if (!next.IsDefined()) return YAML::Node(YAML::NodeType::Undefined);
      cur.reset(next);
    }
  }
  return cur;
}

std::string markOf(const YAML::Node& node, const std::string& name) {
  const YAML::Mark mark = node.Mark();
  if (mark.line < 0) return name;
  return name + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
}

std::string formatNumber(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string rangeText(const ConfigKey& key) {
  const bool lo = std::isfinite(key.min), hi = std::isfinite(key.max);
  std::string unit = key.unit.empty() ? "" : " " + key.unit;
  if (lo && hi) return formatNumber(key.min) + " to " + formatNumber(key.max) + unit;
  if (lo) return "at least " + formatNumber(key.min) + unit;
  if (hi) return "at most " + formatNumber(key.max) + unit;
  return "";
}

const char* typeName(ConfigType type) {
  switch (type) {
    case ConfigType::kBool:
      return "bool";
    case ConfigType::kInt:
      return "integer";
    case ConfigType::kDouble:
      return "number";
    case ConfigType::kString:
      return "string";
    case ConfigType::kEnum:
      return "choice";
    case ConfigType::kDoubleList:
      return "list of numbers";
    case ConfigType::kStringList:
      return "list of strings";
    case ConfigType::kSection:
      return "section";
    case ConfigType::kList:
      return "list of sections";
    case ConfigType::kMap:
      return "map";
    case ConfigType::kAny:
      return "any";
  }
  return "?";
}

std::string suggestion(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t bestDistance = std::string::npos;
  for (const std::string& c : candidates) {
    const std::size_t d = editDistance(word, c);
    if (d < bestDistance) {
      bestDistance = d;
      best = c;
    }
  }
  const std::size_t allowed = std::max<std::size_t>(2, word.size() / 3);
  if (best.empty() || bestDistance > allowed) return "";
  return best;
}

std::string joinChoices(const std::vector<std::string>& choices) {
  std::string out;
  for (std::size_t i = 0; i < choices.size(); ++i)
    out += (i ? ", " : "") + choices[i];
  return out;
}

class Validator {
 public:
  Validator(const ConfigSchema& schema, const std::string& name) : schema_(schema), name_(name) {}

  void section(const YAML::Node& node, const std::string& concrete, const std::string& schemaPath) {
    if (node.IsNull()) {
      checkRequired(YAML::Node(YAML::NodeType::Map), concrete, schemaPath);
      return;
    }
    if (!node.IsMap()) {
      add(concrete, node,
          std::string("must be a section of keys (a YAML map), not ") +
              (node.IsSequence() ? "a list" : "a single value"));
      return;
    }
    for (const auto& entry : node) {
      std::string keyName;
      if (!YAML::convert<std::string>::decode(entry.first, keyName) || !entry.first.IsScalar()) {
        add(concrete, entry.first, "has a key that is not a plain name");
        continue;
      }
      const std::string childConcrete = join(concrete, keyName);
      const std::string childSchema = join(schemaPath, keyName);
      const ConfigKey* key = schema_.find(childSchema);
      if (!key) {
        std::string message = "unknown key";
        const auto children = schema_.childNames(schemaPath);
        const std::string hint = suggestion(keyName, children);
        if (!hint.empty())
          message += "; did you mean '" + join(concrete, hint) + "'?";
        else if (!children.empty())
          message += "; allowed here: " + joinChoices(children);
        add(childConcrete, entry.first, message);
        continue;
      }
      value(entry.second, *key, childConcrete);
    }
    checkRequired(node, concrete, schemaPath);
  }

  std::vector<ConfigProblem> problems;

 private:
  void value(const YAML::Node& node, const ConfigKey& key, const std::string& concrete) {
    switch (key.type) {
      case ConfigType::kSection:
        section(node, concrete, key.path);
        return;
      case ConfigType::kList: {
        if (node.IsNull()) return;
        if (!node.IsSequence()) {
          add(concrete, node, "must be a list (YAML sequence) of sections");
          return;
        }
        for (std::size_t i = 0; i < node.size(); ++i) {
          section(node[i], concrete + "[" + std::to_string(i) + "]", key.path + "[]");
        }
        return;
      }
      case ConfigType::kMap:
        if (!node.IsMap() && !node.IsNull()) add(concrete, node, "must be a map of names to values");
        return;
      case ConfigType::kAny:
        return;
      case ConfigType::kDoubleList:
      case ConfigType::kStringList: {
        if (!node.IsSequence()) {
          add(concrete, node, std::string("must be a ") + typeName(key.type) + " like [1, 2, 3]");
          return;
        }
        for (std::size_t i = 0; i < node.size(); ++i) {
          scalar(node[i], key, concrete + "[" + std::to_string(i) + "]",
                 key.type == ConfigType::kDoubleList ? ConfigType::kDouble : ConfigType::kString);
        }
        return;
      }
      default:
        scalar(node, key, concrete, key.type);
    }
  }

  void scalar(const YAML::Node& node, const ConfigKey& key, const std::string& concrete, ConfigType type) {
    if (!node.IsScalar()) {
      add(concrete, node, std::string("must be a single ") + typeName(type) + " value");
      return;
    }
    const std::string text = node.Scalar();
    switch (type) {
      case ConfigType::kBool: {
        bool b;
        if (!YAML::convert<bool>::decode(node, b)) add(concrete, node, "'" + text + "' is not true or false");
        return;
      }
      case ConfigType::kInt: {
        std::int64_t v;
        if (!YAML::convert<std::int64_t>::decode(node, v)) {
          add(concrete, node, "'" + text + "' is not a whole number" + rangeSuffix(key));
          return;
        }
        checkRange(static_cast<double>(v), key, concrete, node, text);
        return;
      }
      case ConfigType::kDouble: {
        double v;
        if (!YAML::convert<double>::decode(node, v) || !std::isfinite(v)) {
          add(concrete, node, "'" + text + "' is not a finite number" + rangeSuffix(key));
          return;
        }
        checkRange(v, key, concrete, node, text);
        return;
      }
      case ConfigType::kEnum: {
        if (std::find(key.choices.begin(), key.choices.end(), text) == key.choices.end()) {
          std::string message = "'" + text + "' is not one of: " + joinChoices(key.choices);
          const std::string hint = suggestion(text, key.choices);
          if (!hint.empty()) message += "; did you mean '" + hint + "'?";
          add(concrete, node, message);
        }
        return;
      }
      default:
        return;  // strings: any scalar
    }
  }

  static std::string rangeSuffix(const ConfigKey& key) {
    const std::string r = rangeText(key);
    return r.empty() ? "" : " (allowed: " + r + ")";
  }

  void checkRange(double v, const ConfigKey& key, const std::string& concrete, const YAML::Node& node,
                  const std::string& text) {
    if (v < key.min || v > key.max)
      add(concrete, node, text + " is out of range (allowed: " + rangeText(key) + ")");
  }

  void checkRequired(const YAML::Node& node, const std::string& concrete, const std::string& schemaPath) {
    for (const std::string& child : schema_.childNames(schemaPath)) {
      const ConfigKey* key = schema_.find(join(schemaPath, child));
      if (key && key->required && !(node.IsMap() && node[child].IsDefined())) {
        add(join(concrete, child), node, "is required but missing (" + key->doc + ")");
      }
    }
  }

  void add(const std::string& path, const YAML::Node& node, const std::string& message) {
    problems.push_back({path, markOf(node, name_), message});
  }

  const ConfigSchema& schema_;
  const std::string& name_;
};

// Fills defaults into a copy of the tree, for every concrete instance of every key.
void fillDefaults(YAML::Node node, const std::vector<PathStep>& steps, std::size_t at, const ConfigKey& key) {
  const PathStep& step = steps[at];
  const bool last = at + 1 == steps.size();
  if (step.isIndex()) {
    if (!node.IsSequence()) return;
    for (std::size_t i = 0; i < node.size(); ++i) {
      if (!last) fillDefaults(node[i], steps, at + 1, key);
    }
    return;
  }
  if (!node.IsMap() && !node.IsNull()) return;
  if (last) {
    if (!node[step.name].IsDefined() && !key.defaultValue.empty())
      node[step.name] = YAML::Load(key.defaultValue);
    return;
  }
  if (!node[step.name].IsDefined()) {
    if (steps[at + 1].isIndex()) return;  // no list, nothing to fill
    node[step.name] = YAML::Node(YAML::NodeType::Map);
  }
  fillDefaults(node[step.name], steps, at + 1, key);
}

}  // namespace

std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j)
    row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// ---- schema ----

ConfigSchema& ConfigSchema::add(ConfigKey key) {
  // Implied parent sections: "a.b[].c" implies "a" (section) and "a.b" (list).
  const std::string& path = key.path;
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (path[i] != '.') continue;
    std::string parent = path.substr(0, i);
    const bool isList = parent.size() > 2 && parent.compare(parent.size() - 2, 2, "[]") == 0;
    if (isList) parent.resize(parent.size() - 2);
    if (!find(parent)) {
      ConfigKey section;
      section.path = parent;
      section.type = isList ? ConfigType::kList : ConfigType::kSection;
      keys_.push_back(std::move(section));
    }
  }
  auto existing =
      std::find_if(keys_.begin(), keys_.end(), [&](const ConfigKey& k) { return k.path == path; });
  if (existing != keys_.end())
    *existing = std::move(key);
  else
    keys_.push_back(std::move(key));
  return *this;
}

ConfigSchema& ConfigSchema::addBool(std::string path, bool def, std::string doc) {
  return add({std::move(path),
              ConfigType::kBool,
              def ? "true" : "false",
              -INFINITY,
              INFINITY,
              {},
              "",
              std::move(doc)});
}

ConfigSchema& ConfigSchema::addInt(std::string path, std::int64_t def, std::int64_t min, std::int64_t max,
                                   std::string unit, std::string doc) {
  return add({std::move(path),
              ConfigType::kInt,
              std::to_string(def),
              static_cast<double>(min),
              static_cast<double>(max),
              {},
              std::move(unit),
              std::move(doc)});
}

ConfigSchema& ConfigSchema::addDouble(std::string path, double def, double min, double max, std::string unit,
                                      std::string doc) {
  return add({std::move(path),
              ConfigType::kDouble,
              formatNumber(def),
              min,
              max,
              {},
              std::move(unit),
              std::move(doc)});
}

ConfigSchema& ConfigSchema::addString(std::string path, std::string def, std::string doc) {
  YAML::Emitter e;
  e << YAML::DoubleQuoted << def;
  return add({std::move(path), ConfigType::kString, e.c_str(), -INFINITY, INFINITY, {}, "", std::move(doc)});
}

ConfigSchema& ConfigSchema::addEnum(std::string path, std::string def, std::vector<std::string> choices,
                                    std::string doc) {
  return add({std::move(path), ConfigType::kEnum, std::move(def), -INFINITY, INFINITY, std::move(choices), "",
              std::move(doc)});
}

ConfigSchema& ConfigSchema::merge(const ConfigSchema& other) {
  for (const ConfigKey& key : other.keys_)
    add(key);
  return *this;
}

const ConfigKey* ConfigSchema::find(const std::string& schemaPath) const {
  auto it =
      std::find_if(keys_.begin(), keys_.end(), [&](const ConfigKey& k) { return k.path == schemaPath; });
  return it == keys_.end() ? nullptr : &*it;
}

std::vector<std::string> ConfigSchema::childNames(const std::string& sectionPath) const {
  std::vector<std::string> names;
  const std::string prefix = sectionPath.empty() ? "" : sectionPath + ".";
  for (const ConfigKey& key : keys_) {
    if (key.path.size() <= prefix.size() || key.path.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string rest = key.path.substr(prefix.size());
    if (rest.find_first_of(".[") == std::string::npos) names.push_back(rest);
  }
  return names;
}

std::string ConfigSchema::markdown() const {
  std::string out = "| key | type | default | allowed | meaning |\n|---|---|---|---|---|\n";
  std::vector<ConfigKey> sorted = keys_;
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const ConfigKey& a, const ConfigKey& b) { return a.path < b.path; });
  for (const ConfigKey& k : sorted) {
    if (k.type == ConfigType::kSection) continue;
    std::string allowed = k.type == ConfigType::kEnum ? joinChoices(k.choices) : rangeText(k);
    if (allowed.empty() && !k.unit.empty()) allowed = k.unit;
    std::string def = k.defaultValue.empty() ? (k.required ? "(required)" : "") : "`" + k.defaultValue + "`";
    out +=
        "| `" + k.path + "` | " + typeName(k.type) + " | " + def + " | " + allowed + " | " + k.doc + " |\n";
  }
  return out;
}

std::string ConfigProblem::toString() const {
  std::string where = location;
  if (!path.empty()) where += (where.empty() ? "" : ": ") + path;
  return where + ": " + message;
}

// ---- overrides ----

Status applyOverride(YAML::Node& root, const std::string& assignment) {
  const std::size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    return Error(ErrorCode::kInvalidArgument,
                 "override '" + assignment + "' is not of the form key.path=value (e.g. sim.seed=7)");
  }
  const std::string path = assignment.substr(0, eq);
  const std::string valueText = assignment.substr(eq + 1);
  auto steps = splitPath(path);
  if (!steps) return steps.error().withContext("override '" + assignment + "'");
  YAML::Node value;
  try {
    value = YAML::Load(valueText);
  } catch (const YAML::Exception&) {
    value = YAML::Node(valueText);  // not valid YAML: take it as a plain string
  }
  if (!root.IsMap()) {
    if (root.IsNull() || !root.IsDefined())
      root = YAML::Node(YAML::NodeType::Map);
    else
      return Error(ErrorCode::kInvalidArgument, "override '" + assignment + "': the config is not a map");
  }
  YAML::Node cur = root;
  std::string walked;
  for (std::size_t i = 0; i < steps->size(); ++i) {
    const PathStep& step = (*steps)[i];
    const bool last = i + 1 == steps->size();
    if (step.isIndex()) {
      if (step.index < 0)
        return Error(ErrorCode::kInvalidArgument, "override '" + assignment + "': use a number in []");
      if (!cur.IsSequence()) {
        return Error(ErrorCode::kInvalidArgument,
                     "override '" + assignment + "': " + walked + " is not a list");
      }
      const auto index = static_cast<std::size_t>(step.index);
      if (index > cur.size()) {
        return Error(ErrorCode::kInvalidArgument, "override '" + assignment + "': " + walked + " has only " +
                                                      std::to_string(cur.size()) + " items");
      }
      if (index == cur.size())
        cur.push_back(last ? value : YAML::Node(YAML::NodeType::Map));
      else if (last)
        cur[index] = value;
      if (!last) cur.reset(cur[index]);
      walked += "[" + std::to_string(index) + "]";
      continue;
    }
    if (cur.IsNull()) cur = YAML::Node(YAML::NodeType::Map);
    if (!cur.IsMap()) {
      return Error(ErrorCode::kInvalidArgument,
                   "override '" + assignment + "': " + walked + " is a single value, not a section");
    }
    if (last) {
      cur[step.name] = value;
    } else {
      if (!cur[step.name].IsDefined() || cur[step.name].IsNull()) {
        cur[step.name] = (*steps)[i + 1].isIndex() ? YAML::Node(YAML::NodeType::Sequence)
                                                   : YAML::Node(YAML::NodeType::Map);
      }
      YAML::Node next = cur[step.name];
      cur.reset(next);
    }
    walked = join(walked, step.name);
  }
  return ok();
}

// ---- config ----

Config::Config(YAML::Node root, const ConfigSchema* schema, std::string name, std::string prefix,
               std::string schemaPrefix)
    : root_(std::move(root)),
      schema_(schema),
      name_(std::move(name)),
      prefix_(std::move(prefix)),
      schemaPrefix_(std::move(schemaPrefix)) {}

std::vector<ConfigProblem> Config::validate(const YAML::Node& root, const ConfigSchema& schema,
                                            const std::string& name) {
  Validator v(schema, name);
  if (root.IsDefined() && !root.IsNull() && !root.IsMap()) {
    v.problems.push_back(
        {"", name, "the top level must be a map of sections (key: value), not a list or a value"});
    return v.problems;
  }
  v.section(root.IsDefined() ? root : YAML::Node(YAML::NodeType::Null), "", "");
  return v.problems;
}

Result<Config> Config::parse(const std::string& text, const std::string& name, const ConfigSchema& schema,
                             const std::vector<std::string>& overrides) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    return Error(ErrorCode::kParse, name + ":" + std::to_string(e.mark.line + 1) + ":" +
                                        std::to_string(e.mark.column + 1) + ": not valid YAML: " + e.msg);
  } catch (const YAML::Exception& e) {
    return Error(ErrorCode::kParse, name + ": not valid YAML: " + e.what());
  }
  std::vector<std::string> messages;
  if (!root.IsDefined() || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  for (const std::string& o : overrides) {
    if (Status s = applyOverride(root, o); !s) messages.push_back(s.error().message());
  }
  try {
    for (const ConfigProblem& p : validate(root, schema, name))
      messages.push_back(p.toString());
  } catch (const YAML::Exception& e) {
    messages.push_back(name + ": " + e.what());
  }
  if (!messages.empty()) {
    std::string all = name + ": " + std::to_string(messages.size()) + " problem" +
                      (messages.size() == 1 ? "" : "s") + " in the configuration:";
    for (const std::string& m : messages)
      all += "\n  " + m;
    return Error(ErrorCode::kInvalidArgument, all);
  }
  return Config(root, &schema, name, "", "");
}

Result<Config> Config::load(const std::filesystem::path& path, const ConfigSchema& schema,
                            const std::vector<std::string>& overrides) {
  auto text = readFile(path, 16u << 20);
  if (!text) return text.error().withContext("cannot read configuration");
  return parse(*text, path.string(), schema, overrides);
}

const ConfigKey& Config::keyFor(const std::string& path, ConfigType expected) const {
  const ConfigKey* key = schema_->find(schemaPrefix_ + schemaPathOf(path));
  if (!key) throw std::logic_error("config key '" + schemaPrefix_ + path + "' is not in the schema");
  const bool compatible = key->type == expected ||
                          (expected == ConfigType::kString && key->type == ConfigType::kEnum) ||
                          (expected == ConfigType::kAny);
  if (!compatible) throw std::logic_error("config key '" + key->path + "' is a " + typeName(key->type));
  return *key;
}

YAML::Node Config::valueOrDefault(const std::string& path, ConfigType expected) const {
  const ConfigKey& key = keyFor(path, expected);
  YAML::Node node = lookup(root_, prefix_ + path);
  if (node.IsDefined() && !node.IsNull()) return node;
  if (key.defaultValue.empty()) return YAML::Node(YAML::NodeType::Undefined);
  return YAML::Load(key.defaultValue);
}

bool Config::getBool(const std::string& path) const {
  YAML::Node n = valueOrDefault(path, ConfigType::kBool);
  return n.IsDefined() && n.as<bool>();
}

std::int64_t Config::getInt(const std::string& path) const {
  YAML::Node n = valueOrDefault(path, ConfigType::kInt);
  return n.IsDefined() ? n.as<std::int64_t>() : 0;
}

double Config::getDouble(const std::string& path) const {
  YAML::Node n = valueOrDefault(path, ConfigType::kDouble);
  return n.IsDefined() ? n.as<double>() : 0.0;
}

std::string Config::getString(const std::string& path) const {
  YAML::Node n = valueOrDefault(path, ConfigType::kString);
  return n.IsDefined() ? n.as<std::string>() : std::string();
}

std::vector<double> Config::getDoubleList(const std::string& path) const {
  YAML::Node n = valueOrDefault(path, ConfigType::kDoubleList);
  return n.IsSequence() ? n.as<std::vector<double>>() : std::vector<double>{};
}

std::vector<std::string> Config::getStringList(const std::string& path) const {
  YAML::Node n = valueOrDefault(path, ConfigType::kStringList);
  return n.IsSequence() ? n.as<std::vector<std::string>>() : std::vector<std::string>{};
}

bool Config::has(const std::string& path) const {
  YAML::Node n = lookup(root_, prefix_ + path);
  return n.IsDefined() && !n.IsNull();
}

YAML::Node Config::node(const std::string& path) const {
  return lookup(root_, prefix_ + path);
}

std::size_t Config::size(const std::string& path) const {
  YAML::Node n = lookup(root_, prefix_ + path);
  return n.IsSequence() ? n.size() : 0;
}

Config Config::item(const std::string& path, std::size_t index) const {
  return Config(root_, schema_, name_, prefix_ + path + "[" + std::to_string(index) + "].",
                schemaPrefix_ + schemaPathOf(path) + "[].");
}

std::string Config::dumpEffective() const {
  YAML::Node copy = YAML::Clone(root_);
  for (const ConfigKey& key : schema_->keys()) {
    if (key.defaultValue.empty()) continue;
    auto steps = splitPath(key.path);
    if (steps) fillDefaults(copy, *steps, 0, key);
  }
  YAML::Emitter out;
  out << copy;
  return std::string(out.c_str()) + "\n";
}

}  // namespace station
