// Internal: reading a YAML config section by section. Every key is checked:
// a typo is an error that names the file and the key, never a silently
// ignored setting.
#pragma once

#include <set>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "agronav/error.hpp"

namespace agronav {

// Parses a YAML file; throws ConfigError naming the file and the line.
inline YAML::Node LoadYamlFile(const std::string& path) {
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(path + ": cannot open config file");
  } catch (const YAML::Exception& e) {
    throw ConfigError(path + ": invalid YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

class Section {
 public:
  Section(const YAML::Node& node, std::string file, std::string prefix)
      : node_(node), present_(node.IsDefined() && !node.IsNull()), file_(std::move(file)), prefix_(std::move(prefix)) {
    if (present_ && !node_.IsMap()) throw ConfigError(file_ + ": '" + Name("") + "' must be a mapping");
  }

  template <class T>
  void Read(const std::string& key, T& field) {
    known_.insert(key);
    if (!present_ || !node_[key]) return;
    try {
      field = node_[key].as<T>();
    } catch (const YAML::Exception&) {
      throw ConfigError(file_ + ": '" + Name(key) + "' has a value of the wrong type");
    }
  }

  Section Child(const std::string& key) {
    known_.insert(key);
    return Section(present_ ? node_[key] : YAML::Node(), file_, Name(key));
  }

  // The mappings of a list under `key`, one Section each ("key[i]").
  std::vector<Section> Items(const std::string& key) {
    known_.insert(key);
    std::vector<Section> items;
    if (!present_ || !node_[key]) return items;
    const YAML::Node list = node_[key];
    if (!list.IsSequence()) throw ConfigError(file_ + ": '" + Name(key) + "' must be a list");
    for (size_t i = 0; i < list.size(); ++i) items.emplace_back(list[i], file_, Name(key) + "[" + std::to_string(i) + "]");
    return items;
  }

  // A two-element list, e.g. "crop: [256, 256]"; `shape` names its elements
  // for the error ("[height, width]").
  template <class T>
  void ReadPair(const std::string& key, T& first, T& second, const std::string& shape) {
    std::vector<T> pair = {first, second};
    Read(key, pair);
    if (pair.size() != 2) Fail(key, "must be " + shape);
    first = pair[0];
    second = pair[1];
  }

  // ConfigError naming this section's `key` and the rule it breaks.
  [[noreturn]] void Fail(const std::string& key, const std::string& rule) const {
    throw ConfigError(file_ + ": '" + Name(key) + "' " + rule);
  }

  // Throws for keys that no Read() or Child() asked for.
  void RejectUnknown() const {
    if (!present_) return;
    for (const auto& entry : node_) {
      if (!entry.first.IsScalar())
        throw ConfigError(file_ + ": a key " + (prefix_.empty() ? "at the top level" : "in '" + prefix_ + "'") +
                          " is not a name (a list, a mapping or empty)");
      const std::string key = entry.first.Scalar();
      if (!known_.count(key)) throw ConfigError(file_ + ": unknown key '" + Name(key) + "'");
    }
  }

 private:
  std::string Name(const std::string& key) const {
    if (prefix_.empty()) return key;
    return key.empty() ? prefix_ : prefix_ + "." + key;
  }

  YAML::Node node_;
  bool present_;
  std::string file_;
  std::string prefix_;
  std::set<std::string> known_;
};

}  // namespace agronav
