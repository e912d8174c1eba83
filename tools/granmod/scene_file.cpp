#include "scene_file.hpp"

#include <toml++/toml.h>
#include <algorithm>
#include <filesystem>

#include "cli_support.hpp"

namespace granmod::cli {
namespace {

// The option a key names: "--" and the key with '-' for '_', or one of the two renamed keys.
std::string option_of(const std::string& table, const std::string& key) {
  if (table == "material" && key == "preset") return "--material";
  if (table == "sizes" && key == "kind") return "--sizes";
  std::string name = "--" + key;
  std::replace(name.begin(), name.end(), '_', '-');
  return name;
}

bool takes_path(const std::string& option) {
  return option == "--radii" || option == "--brackets" || option == "--from";
}

// `node` as the text the command line would have given, or a UsageError at `where`.
std::string value_text(const toml::node& node, const std::string& where) {
  if (const auto* text = node.as_string()) return text->get();
  if (const auto* whole = node.as_integer()) return std::to_string(whole->get());
  if (const auto* number = node.as_floating_point()) return exact(number->get());
  if (const auto* list = node.as_array()) {
    std::string joined;
    for (const auto& item : *list) {
      if (item.is_array() || item.is_table()) throw UsageError(where + ": a list of numbers or words, not of lists");
      joined += (joined.empty() ? "" : ",") + value_text(item, where);
    }
    return joined;
  }
  throw UsageError(where + ": a number, a word in quotes or a list of them");
}

CommandOption* find_option(Command& command, const std::string& name) {
  for (auto& option : command.options)
    if (option.name == name) return &option;
  return nullptr;
}

bool known_elsewhere(const std::vector<Command>& commands, const std::string& name) {
  return std::any_of(commands.begin(), commands.end(), [&](const Command& c) {
    return std::any_of(c.options.begin(), c.options.end(), [&](const CommandOption& o) { return o.name == name; });
  });
}

void apply_entry(const std::string& option_name, const toml::node& node, const std::string& where,
                 const std::filesystem::path& folder, Command& command, const std::vector<Command>& commands) {
  CommandOption* option = find_option(command, option_name);
  if (!option) {
    if (option_name == "--scene" || option_name == "--config" || known_elsewhere(commands, option_name))
      return;  // another command's
    throw UsageError(where + ": names no option of granmod's commands (" + option_name + ")");
  }
  if (option->flag) {
    const auto* flag = node.as_boolean();
    if (!flag) throw UsageError(where + ": " + option_name + " is a flag: true or false");
    *option->flag = flag->get();
    return;
  }
  if (node.is_boolean()) throw UsageError(where + ": " + option_name + " takes a value, not true or false");
  std::string text = value_text(node, where);
  if (text.empty()) throw UsageError(where + ": an empty value");
  if (takes_path(option_name) && std::filesystem::path(text).is_relative()) text = (folder / text).string();
  *option->text = text;
}

}  // namespace

SceneFileArgument scene_file_argument(int argc, char** argv) {
  for (int k = 2; k < argc; ++k) {
    const std::string word = argv[k];
    for (const std::string option : {"--scene", "--config"}) {
      if (word == option) {
        if (k + 1 >= argc) throw UsageError(option + ": needs a file");
        return {option, argv[k + 1]};
      }
      if (word.rfind(option + "=", 0) == 0) return {option, word.substr(option.size() + 1)};
    }
  }
  return {};
}

void apply_scene_file(const SceneFileArgument& file, Command& command, const std::vector<Command>& commands) {
  const std::string& path = file.path;
  const std::string text = read_input_file(path, file.option + ": ");
  toml::table document;
  try {
    document = toml::parse(text, path);
  } catch (const toml::parse_error& error) {
    throw UsageError(file.option + ": " + path + ":" + std::to_string(error.source().begin.line) + ": " +
                     std::string(error.description()));
  }
  const std::filesystem::path folder = std::filesystem::path(path).parent_path();
  auto where = [&](const toml::node& node, const std::string& key) {
    return file.option + ": " + path + ":" + std::to_string(node.source().begin.line) + ": key '" + key + "'";
  };
  for (const auto& [key, node] : document) {
    const std::string name(key.str());
    if (const auto* table = node.as_table()) {
      for (const auto& [inner_key, inner] : *table) {
        const std::string inner_name(inner_key.str());
        if (inner.is_table()) throw UsageError(where(inner, name + "." + inner_name) + ": tables go one deep");
        apply_entry(option_of(name, inner_name), inner, where(inner, name + "." + inner_name), folder, command,
                    commands);
      }
    } else {
      apply_entry(option_of("", name), node, where(node, name), folder, command, commands);
    }
  }
}

}  // namespace granmod::cli
