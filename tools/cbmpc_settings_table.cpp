// cbmpc_settings_table: prints the core's settings field table (core/settings_fields.h) in the
// forms the package ships, so that none of them is written by hand.
//
//   cbmpc_settings_table --markdown         the README's table of the core settings
//   cbmpc_settings_table --yaml             the commented section of config/cbmpc_controller.yaml
//   cbmpc_settings_table --yaml-uncommented every setting at its default, as a parameter file
//
// test_settings_docs compares the shipped README and YAML with the first two; a rostest loads
// the third into the controller node, which must accept every key.
#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "command_line.h"
#include "iwander_cbmpc/core/input_watchdog.h"
#include "iwander_cbmpc/core/settings_fields.h"
#include "iwander_cbmpc/perception/scan_fusion.h"
#include "iwander_cbmpc/supervisor/control_period_supervisor.h"

namespace {

using iwander_cbmpc::CbmpcSettings;
using iwander_cbmpc::FieldSpec;
using iwander_cbmpc::FieldType;

constexpr const char* kUsage =
    "usage: cbmpc_settings_table --markdown | --yaml | --yaml-uncommented\n"
    "Prints the settings' field tables (core, baseline/*, watchdog/*) (include/iwander_cbmpc/core/settings_fields.h) as\n"
    "the README's markdown table, the commented YAML of config/cbmpc_controller.yaml, or every\n"
    "setting at its default as a ROS parameter file.\n";

// A number as YAML 1.1 (PyYAML, roslaunch) reads a float: with a dot ("1.0e-08", not "1e-08",
// which it reads as a string).
std::string yamlNumber(double v) {
  std::string s = iwander_cbmpc::numberText(v);
  if (s.find_first_of(".ni") != std::string::npos) return s;  // has a dot, or nan / inf
  const std::size_t e = s.find('e');
  return e == std::string::npos ? s + ".0" : s.substr(0, e) + ".0" + s.substr(e);
}

template <typename Settings>
std::string yamlValue(const iwander_cbmpc::SettingsField<Settings>& f, const Settings& s) {
  std::string text;
  for (int i = 0; i < f.spec.size; ++i) {
    const double v = f.get(s, i);
    const std::string one = f.spec.type == FieldType::kReal ? yamlNumber(v)
                                                             : iwander_cbmpc::valueText(f.spec, v);
    text += (i == 0 ? "" : ", ") + one;
  }
  return f.spec.size == 1 ? text : "[" + text + "]";
}

std::string group(const FieldSpec& spec) {
  const std::string key = spec.key;
  return key.substr(0, key.find('.'));
}
std::string member(const FieldSpec& spec) {
  const std::string key = spec.key;
  return key.substr(key.find('.') + 1);
}

std::string unitText(const FieldSpec& spec) { return spec.unit[0] ? spec.unit : "-"; }

// One table as YAML: `group` names the section for tables whose keys have no group of their own
// (the watchdog's "scan_timeout_s" under "watchdog:"); "" takes it from each key.
// One table as YAML under `section` ("watchdog", or nested "test_hooks/solve_latency"); ""
// takes each key's group ("ocp" of "ocp.step_s") as its section.
template <typename Settings>
void printYamlTable(const std::vector<iwander_cbmpc::SettingsField<Settings>>& table,
                    const std::string& section, bool commented) {
  const Settings defaults{};
  const char* hash = commented ? "# " : "";
  std::string indent;
  if (!section.empty()) {
    std::size_t from = 0;
    for (std::size_t slash = 0; slash != std::string::npos; from = slash + 1) {
      slash = section.find('/', from);
      std::printf("%s%s%s:\n", hash, indent.c_str(), section.substr(from, slash - from).c_str());
      indent += "  ";
    }
  }
  std::string current;
  for (const auto& f : table) {
    if (section.empty() && group(f.spec) != current) {
      current = group(f.spec);
      std::printf("%s%s:\n", hash, current.c_str());
      indent = "  ";
    }
    const std::string name = section.empty() ? member(f.spec) : std::string(f.spec.key);
    const std::string line = indent + name + ": " + yamlValue(f, defaults);
    std::string about;
    if (std::strcmp(f.spec.symbol, "-") != 0) about += std::string(f.spec.symbol) + " ";
    if (f.spec.unit[0] != '\0') about += std::string("[") + f.spec.unit + "] ";
    about += iwander_cbmpc::rangeText(f.spec) + " (" + f.spec.source + "): " + f.spec.doc;
    std::printf("%s%-38s # %s\n", hash, line.c_str(), about.c_str());
  }
}

void printYaml(bool commented) {
  printYamlTable(iwander_cbmpc::cbmpcSettingsFields(), "", commented);
  printYamlTable(iwander_cbmpc::variableAdmittanceSettingsFields(), "baseline", commented);
  printYamlTable(iwander_cbmpc::perception::fusionSettingsFields(), "fusion", commented);
  printYamlTable(iwander_cbmpc::watchdogSettingsFields(), "watchdog", commented);
  printYamlTable(iwander_cbmpc::supervisor::supervisorSettingsFields(), "supervisor", commented);
  printYamlTable(iwander_cbmpc::supervisor::latencyInjectionSettingsFields(),
                 "test_hooks/solve_latency", commented);
}

// A markdown table cell: a '|' of the text must not end the cell.
std::string cell(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

template <typename Settings>
void printMarkdownRows(const std::vector<iwander_cbmpc::SettingsField<Settings>>& table,
                       const std::string& prefix) {
  const Settings defaults{};
  for (const auto& f : table) {
    std::string value;
    for (int i = 0; i < f.spec.size; ++i) {
      value += (i == 0 ? "" : ", ") + iwander_cbmpc::valueText(f.spec, f.get(defaults, i));
    }
    if (f.spec.size > 1) value = "(" + value + ")";
    std::printf("| `%s%s` | %s | %s | %s | %s | %s | %s |\n", prefix.c_str(), f.spec.key,
                cell(value).c_str(), unitText(f.spec).c_str(),
                cell(iwander_cbmpc::rangeText(f.spec)).c_str(), f.spec.symbol, f.spec.source,
                cell(f.spec.doc).c_str());
  }
}

void printMarkdown() {
  std::printf("| key | default | unit | range | symbol | source | what it is |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  printMarkdownRows(iwander_cbmpc::cbmpcSettingsFields(), "");
  printMarkdownRows(iwander_cbmpc::variableAdmittanceSettingsFields(), "baseline/");
  printMarkdownRows(iwander_cbmpc::perception::fusionSettingsFields(), "fusion/");
  printMarkdownRows(iwander_cbmpc::watchdogSettingsFields(), "watchdog/");
  printMarkdownRows(iwander_cbmpc::supervisor::supervisorSettingsFields(), "supervisor/");
  printMarkdownRows(iwander_cbmpc::supervisor::latencyInjectionSettingsFields(),
                    "test_hooks/solve_latency/");
}

}  // namespace

int main(int argc, char** argv) {
  if (iwander_cbmpc::tools::helpRequested(argc, argv)) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (argc != 2) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  if (std::strcmp(argv[1], "--markdown") == 0) {
    printMarkdown();
  } else if (std::strcmp(argv[1], "--yaml") == 0) {
    printYaml(true);
  } else if (std::strcmp(argv[1], "--yaml-uncommented") == 0) {
    printYaml(false);
  } else {
    std::fprintf(stderr, "unknown option %s\n%s", argv[1], kUsage);
    return 2;
  }
  return 0;
}
