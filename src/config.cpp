#include "config.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string_view>
#include <toml.hpp>
#include <tuple>
#include <type_traits>
#include <utility>

namespace silodem {

std::vector<Orifice> Config::orifices() const {
  std::vector<Orifice> list{{silo.small_centre, silo.small_width}};
  if (silo.large_open) list.push_back({silo.small_centre + silo.distance, silo.large_width});
  return list;
}

SceneGeometry Config::scene() const {
  SceneGeometry s;
  s.width = silo.width;
  s.walls = silo.walls;
  s.gravity = silo.gravity;
  s.g = silo.g;
  s.floor = floor.enabled;
  s.floor_model = floor.model;
  s.floor_y = silo.floor_y;
  s.floor_particle_diameter = floor.particle_diameter;
  s.orifices = orifices();
  return s;
}

namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// Schema: every key of the file, in file order, bound to its field.

/// The string names of an enum's values.
template <class E>
struct Choices;

template <>
struct Choices<InitialSource> {
  static constexpr std::array<std::pair<std::string_view, InitialSource>, 2> list{
      {{"sedimentation", InitialSource::kSedimentation},
       {"lammps_data", InitialSource::kLammpsData}}};
};

template <>
struct Choices<FloorModel> {
  static constexpr std::array<std::pair<std::string_view, FloorModel>, 2> list{
      {{"particles", FloorModel::kParticles}, {"analytic", FloorModel::kAnalytic}}};
};

template <>
struct Choices<ResortPolicy> {
  static constexpr std::array<std::pair<std::string_view, ResortPolicy>, 3> list{
      {{"on_rebuild", ResortPolicy::kOnRebuild},
       {"every_step", ResortPolicy::kEveryStep},
       {"never", ResortPolicy::kNever}}};
};

/// The name of an enum value.
template <class E>
std::string_view choice_name(E e) {
  for (const auto& [name, value] : Choices<E>::list)
    if (value == e) return name;
  return "?";
}

/// The allowed names of an enum, quoted: "a", "b".
template <class E>
std::string choice_list() {
  std::string s;
  for (const auto& [name, value] : Choices<E>::list)
    s += (s.empty() ? "\"" : ", \"") + std::string(name) + "\"";
  return s;
}

/// Calls f(table, key, field) for every key of the file format (C is Config or const Config).
template <class C, class F>
void visit_keys(C& c, F&& f) {
  f("run", "name", c.name);
  f("run", "steps", c.steps);
  f("run", "seed", c.seed);
  f("silo", "width", c.silo.width);
  f("silo", "fill_height", c.silo.fill_height);
  f("silo", "floor_y", c.silo.floor_y);
  f("silo", "walls", c.silo.walls);
  f("silo", "gravity", c.silo.gravity);
  f("silo", "g", c.silo.g);
  f("orifices", "small_width", c.silo.small_width);
  f("orifices", "large_width", c.silo.large_width);
  f("orifices", "small_centre", c.silo.small_centre);
  f("orifices", "distance", c.silo.distance);
  f("orifices", "large", c.silo.large_open);
  f("grains", "diameter", c.grains.diameter);
  f("grains", "polydispersity", c.grains.polydispersity);
  f("grains", "density", c.grains.density);
  f("contact", "kn", c.contact.kn);
  f("contact", "kt", c.contact.kt);
  f("contact", "gamma_n", c.contact.gamma_n);
  f("contact", "gamma_t", c.contact.gamma_t);
  f("contact", "mu", c.contact.mu);
  f("contact", "dt", c.contact.dt);
  f("floor", "enabled", c.floor.enabled);
  f("floor", "model", c.floor.model);
  f("floor", "particle_diameter", c.floor.particle_diameter);
  f("initial", "source", c.initial.source);
  f("initial", "data_file", c.initial.data_file);
  f("initial", "frozen_type", c.initial.frozen_type);
  f("initial", "ke_threshold", c.initial.ke_threshold);
  f("initial", "settle_time_limit", c.initial.settle_time_limit);
  f("initial", "settle_check_every", c.initial.settle_check_every);
  f("initial", "settle_dt", c.initial.settle_dt);
  f("initial", "packing_fraction", c.initial.packing_fraction);
  f("recirculation", "enabled", c.recirculation.enabled);
  f("recirculation", "depth", c.recirculation.depth);
  f("recirculation", "lift", c.recirculation.lift);
  f("neighbor", "skin", c.neighbor.skin);
  f("neighbor", "near_skin", c.neighbor.near_skin);
  f("neighbor", "block_w", c.neighbor.block_w);
  f("neighbor", "block_h", c.neighbor.block_h);
  f("neighbor", "resort", c.neighbor.resort);
  f("neighbor", "parallel_min_particles", c.neighbor.parallel_min_particles);
  f("output", "dump_every", c.output.dump_every);
  f("output", "dump_steps", c.output.dump_steps);
  f("output", "dump_frozen", c.output.dump_frozen);
  f("output", "hash_every", c.output.hash_every);
  f("output", "progress_every", c.output.progress_every);
  f("jam", "t_quiet", c.jam.t_quiet);
  f("jam", "all_orifices", c.jam.all_orifices);
  f("probe", "interval", c.probe.interval);
  f("probe", "box", c.probe.box);
  f("probe", "height", c.probe.height);
  f("checkpoint", "every", c.checkpoint.every);
  f("checkpoint", "keep", c.checkpoint.keep);
}

/// One key of the schema.
struct KeyInfo {
  std::string table, name;
  bool textual;  // a string or a named choice: a --set value is taken verbatim
  std::string dotted() const { return table + "." + name; }
};

/// Every key of the schema, in file order.
const std::vector<KeyInfo>& key_infos() {
  static const std::vector<KeyInfo> list = [] {
    std::vector<KeyInfo> v;
    Config c;
    visit_keys(c, [&](std::string_view t, std::string_view n, auto& field) {
      using T = std::remove_cvref_t<decltype(field)>;
      v.push_back(
          {std::string(t), std::string(n), std::is_same_v<T, std::string> || std::is_enum_v<T>});
    });
    return v;
  }();
  return list;
}

/// The tables of the schema, in file order.
const std::vector<std::string>& table_names() {
  static const std::vector<std::string> list = [] {
    std::vector<std::string> v;
    for (const auto& k : key_infos())
      if (v.empty() || v.back() != k.table) v.push_back(k.table);
    return v;
  }();
  return list;
}

/// Whether t is a table of the schema.
bool is_table_name(std::string_view t) {
  const auto& ts = table_names();
  return std::find(ts.begin(), ts.end(), t) != ts.end();
}

/// The schema entry of [table] name, or null.
const KeyInfo* find_key(std::string_view table, std::string_view name) {
  for (const auto& k : key_infos())
    if (k.table == table && k.name == name) return &k;
  return nullptr;
}

/// "kn, kt, ..." for one table.
std::string keys_of(std::string_view table) {
  std::string s;
  for (const auto& k : key_infos())
    if (k.table == table) s += (s.empty() ? "" : ", ") + k.name;
  return s;
}

/// "[run], [silo], ...".
std::string table_list() {
  std::string s;
  for (const auto& t : table_names()) s += (s.empty() ? "[" : ", [") + t + "]";
  return s;
}

// ---------------------------------------------------------------------------------------------
// Suggestions for unknown names.

/// Levenshtein distance (insertions, deletions, substitutions).
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] != b[j - 1] ? 1 : 0)});
      diag = up;
    }
  }
  return row[b.size()];
}

/// Names no edit distance would find (the usual words for a key).
const std::map<std::string_view, std::string_view>& key_synonyms() {
  static const std::map<std::string_view, std::string_view> m{
      {"friction", "contact.mu"},     {"time_step", "contact.dt"},
      {"timestep", "contact.dt"},     {"stiffness", "contact.kn"},
      {"damping", "contact.gamma_n"}, {"gamma", "contact.gamma_n"},
      {"rho", "grains.density"},      {"d", "grains.diameter"},
      {"d1", "orifices.large_width"}, {"d2", "orifices.small_width"},
      {"w", "orifices.distance"},     {"height", "silo.fill_height"},
      {"file", "initial.data_file"},  {"data", "initial.data_file"},
      {"gravity_g", "silo.g"},        {"nsteps", "run.steps"}};
  return m;
}

/// The known dotted key that `name` (in `table`, "" at the top level) most likely means, or "".
std::string suggest_key(std::string_view table, std::string_view name) {
  std::string lower(name);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  if (auto it = key_synonyms().find(lower); it != key_synonyms().end())
    return std::string(it->second);
  std::string best;
  std::size_t best_cost = std::numeric_limits<std::size_t>::max();
  for (const auto& k : key_infos()) {
    // A key in another table costs one edit more.
    const std::size_t cost = edit_distance(lower, k.name) + (k.table == table ? 0 : 1);
    if (cost < best_cost) best_cost = cost, best = k.dotted();
  }
  return best_cost <= std::max<std::size_t>(2, name.size() / 3) ? best : "";
}

/// The known table that `name` most likely means, or "".
std::string suggest_table(std::string_view name) {
  static const std::map<std::string_view, std::string_view> synonyms{
      {"simulation", "run"},   {"particles", "grains"}, {"geometry", "silo"},
      {"orifice", "orifices"}, {"dump", "output"},      {"contacts", "contact"}};
  if (auto it = synonyms.find(name); it != synonyms.end()) return std::string(it->second);
  std::string best;
  std::size_t best_cost = std::numeric_limits<std::size_t>::max();
  for (const auto& t : table_names())
    if (const std::size_t cost = edit_distance(name, t); cost < best_cost)
      best_cost = cost, best = t;
  return best_cost <= std::max<std::size_t>(2, name.size() / 3) ? best : "";
}

// ---------------------------------------------------------------------------------------------
// Formatting of values.

/// Shortest text that reads back to the same double (so a written config is bit-exact).
std::string format_double(double x) {
  return fmt::format("{}", x);
}

/// A derived number for a message (4 significant digits).
std::string format_short(double x) {
  return fmt::format("{:.4g}", x);
}

/// A double as a TOML float literal (always with a '.', an exponent, inf or nan).
std::string toml_float(double x) {
  std::string s = format_double(x);
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  return s;
}

/// A TOML basic string literal.
std::string toml_string(std::string_view s) {
  std::string out = "\"";
  for (const char ch : s) {
    switch (ch) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f)
          out += fmt::format("\\u{:04X}", static_cast<unsigned>(static_cast<unsigned char>(ch)));
        else
          out += ch;
    }
  }
  return out + "\"";
}

/// A parsed value as it reads in a message.
std::string show(const toml::value& v) {
  switch (v.type()) {
    case toml::value_t::boolean:
      return v.as_boolean() ? "true" : "false";
    case toml::value_t::integer:
      return std::to_string(v.as_integer());
    case toml::value_t::floating:
      return format_double(v.as_floating());
    case toml::value_t::string:
      return toml_string(v.as_string().str);
    case toml::value_t::array: {
      std::string s = "[";
      for (const auto& e : v.as_array()) s += (s.size() > 1 ? ", " : "") + show(e);
      return s + "]";
    }
    case toml::value_t::table:
      return "(a table)";
    default:
      return toml::format(v);
  }
}

/// "a string", "an integer", ... for a parsed value.
std::string type_name(const toml::value& v) {
  switch (v.type()) {
    case toml::value_t::boolean:
      return "a boolean";
    case toml::value_t::integer:
      return "an integer";
    case toml::value_t::floating:
      return "a float";
    case toml::value_t::string:
      return "a string";
    case toml::value_t::array:
      return "an array";
    case toml::value_t::table:
      return "a table";
    default:
      return "a date/time";
  }
}

/// A field value as it reads in a message.
std::string show(double x) {
  return format_double(x);
}
std::string show(std::int64_t x) {
  return std::to_string(x);
}
std::string show(int x) {
  return std::to_string(x);
}
std::string show(const std::string& s) {
  return toml_string(s);
}

// ---------------------------------------------------------------------------------------------
// Where values came from, and error messages that point there.

/// "file:line:column" of a value parsed from a file.
std::string place_of(const toml::value& v) {
  const auto loc = v.location();
  return fmt::format("{}:{}:{}", loc.file_name(), loc.line(), loc.column());
}

/// The source excerpt toml11 draws under a value, without its "[error]" headline.
std::string excerpt(const toml::value& v, const std::string& comment) {
  const std::string s = toml::format_error("", v, comment, {}, false);
  const auto nl = s.find('\n');
  return nl == std::string::npos ? "" : s.substr(nl + 1);
}

/// Where each key's value came from: the config file or a --set override.
struct Origins {
  std::map<std::string, toml::value> from_file;  // dotted key -> value as parsed
  std::map<std::string, std::string> from_set;   // dotted key -> the override as given

  /// "file:line:column", "--set key=value", or "" for a value set in code.
  std::string place(const std::string& key) const {
    if (auto it = from_set.find(key); it != from_set.end()) return "--set " + it->second;
    if (auto it = from_file.find(key); it != from_file.end()) return place_of(it->second);
    return "";
  }
  const toml::value* file_value(const std::string& key) const {
    if (from_set.count(key)) return nullptr;
    auto it = from_file.find(key);
    return it == from_file.end() ? nullptr : &it->second;
  }
};

/// A key and its value as shown in a message.
struct Item {
  std::string key, value;
};

/// "place: k1 = v1, k2 = v2 (place2)" for the keys a finding is about.
std::string describe(const Origins& o, const std::vector<Item>& items) {
  std::string s;
  for (std::size_t k = 0; k < items.size(); ++k) {
    const std::string where = o.place(items[k].key);
    if (k == 0 && !where.empty()) s += where + ": ";
    s += (k ? ", " : "") + items[k].key + " = " + items[k].value;
    if (k > 0 && !where.empty()) s += " (" + where + ")";
  }
  return s;
}

/// Throws a ConfigError naming the keys, their values and places, the problem and the excerpt.
[[noreturn]] void reject(const Origins& o, const std::vector<Item>& items,
                         const std::string& problem) {
  std::string msg = describe(o, items) + ": " + problem;
  for (const auto& it : items)
    if (const toml::value* v = o.file_value(it.key)) {
      msg += "\n" + excerpt(*v, it.key);
      break;
    }
  throw ConfigError(msg);
}

/// Rejects a value of the wrong type.
[[noreturn]] void reject_type(const Origins& o, const std::string& key, const toml::value& v,
                              const std::string& expected) {
  reject(o, {{key, show(v)}}, "expected " + expected + ", got " + type_name(v));
}

// ---------------------------------------------------------------------------------------------
// Conversion of parsed values into fields.

/// A number; an integer is accepted where a float is expected.
double to_double(const Origins& o, const std::string& key, const toml::value& v) {
  if (v.is_floating()) return v.as_floating();
  if (v.is_integer()) return static_cast<double>(v.as_integer());
  reject_type(o, key, v, "a number (float or integer)");
}

/// An integer, or a float with an integral value.
std::int64_t to_int64(const Origins& o, const std::string& key, const toml::value& v) {
  if (v.is_integer()) return v.as_integer();
  // A float with an integral value (e.g. steps = 5e8) is taken as that integer.
  if (v.is_floating()) {
    const double x = v.as_floating();
    if (std::isfinite(x) && x == std::trunc(x) && std::fabs(x) < 0x1p63)
      return static_cast<std::int64_t>(x);
  }
  reject_type(o, key, v, "an integer");
}

/// Converts a parsed value into a field of the matching type (one overload per type).
void read(const Origins& o, const std::string& key, const toml::value& v, double& out) {
  out = to_double(o, key, v);
}

void read(const Origins& o, const std::string& key, const toml::value& v, std::int64_t& out) {
  out = to_int64(o, key, v);
}

void read(const Origins& o, const std::string& key, const toml::value& v, std::uint64_t& out) {
  const std::int64_t x = to_int64(o, key, v);
  if (x < 0) reject(o, {{key, show(x)}}, "must be an integer >= 0");
  out = static_cast<std::uint64_t>(x);
}

void read(const Origins& o, const std::string& key, const toml::value& v, int& out) {
  const std::int64_t x = to_int64(o, key, v);
  if (x < std::numeric_limits<int>::min() || x > std::numeric_limits<int>::max())
    reject(o, {{key, show(x)}}, "must fit in a 32-bit integer");
  out = static_cast<int>(x);
}

void read(const Origins& o, const std::string& key, const toml::value& v, bool& out) {
  if (!v.is_boolean()) reject_type(o, key, v, "a boolean (true or false)");
  out = v.as_boolean();
}

void read(const Origins& o, const std::string& key, const toml::value& v, std::string& out) {
  if (!v.is_string()) reject_type(o, key, v, "a string");
  out = v.as_string().str;
}

void read(const Origins& o, const std::string& key, const toml::value& v, std::vector<Step>& out) {
  if (!v.is_array()) reject_type(o, key, v, "an array of integers");
  out.clear();
  for (const auto& e : v.as_array()) {
    if (!e.is_integer() && !e.is_floating())
      reject(o, {{key, show(v)}},
             "expected an array of integers, got an element that is " + type_name(e));
    out.push_back(to_int64(o, key, e));
  }
}

template <class E>
requires std::is_enum_v<E>
void read(const Origins& o, const std::string& key, const toml::value& v, E& out) {
  if (!v.is_string()) reject_type(o, key, v, "one of " + choice_list<E>());
  const std::string& s = v.as_string().str;
  for (const auto& [name, value] : Choices<E>::list)
    if (name == s) {
      out = value;
      return;
    }
  reject(o, {{key, show(v)}}, "allowed values are " + choice_list<E>());
}

/// The value of [table] key in the parsed file, or null.
const toml::value* find_value(const toml::value& root, std::string_view table,
                              std::string_view name) {
  const auto& top = root.as_table();
  const auto t = top.find(std::string(table));
  if (t == top.end() || !t->second.is_table()) return nullptr;
  const auto& tab = t->second.as_table();
  const auto k = tab.find(std::string(name));
  return k == tab.end() ? nullptr : &k->second;
}

/// Reads every key present in the parsed file into a Config, recording where it came from.
void read_all(const toml::value& root, Origins& o, Config& c) {
  visit_keys(c, [&](std::string_view table, std::string_view name, auto& field) {
    const toml::value* v = find_value(root, table, name);
    if (!v) return;
    const std::string key = std::string(table) + "." + std::string(name);
    if (!o.from_set.count(key)) o.from_file.emplace(key, *v);
    read(o, key, *v, field);
  });
}

// ---------------------------------------------------------------------------------------------
// Unknown tables and keys.

/// "unknown ... 'x'; did you mean 'y'? (known ...)".
std::string unknown_key_message(std::string_view table, std::string_view name) {
  const std::string given =
      table.empty() ? std::string(name) : std::string(table) + "." + std::string(name);
  std::string msg = "unknown key '" + given + "'";
  if (const std::string s = suggest_key(table, name); !s.empty())
    msg += "; did you mean '" + s + "'?";
  if (table.empty())
    msg += " (keys belong in the tables " + table_list() + ")";
  else
    msg += " (known keys of [" + std::string(table) + "]: " + keys_of(table) + ")";
  return msg;
}

/// "unknown table [x]; did you mean [y]? (known tables ...)".
std::string unknown_table_message(std::string_view name) {
  std::string msg = "unknown table [" + std::string(name) + "]";
  if (const std::string s = suggest_table(name); !s.empty()) msg += "; did you mean [" + s + "]?";
  return msg + " (known tables: " + table_list() + ")";
}

/// A finding about the file, sortable by its place.
struct Finding {
  std::uint_least32_t line, column;
  std::string text;
};

/// A finding at a value's place, with its excerpt.
Finding finding(const toml::value& v, const std::string& msg) {
  const auto loc = v.location();
  return {loc.line(), loc.column(), place_of(v) + ": " + msg + "\n" + excerpt(v, "here")};
}

/// Findings about one top-level entry of the file.
void check_entry(const std::string& name, const toml::value& v, std::vector<Finding>& out) {
  if (!is_table_name(name)) {
    out.push_back(
        finding(v, v.is_table() ? unknown_table_message(name) : unknown_key_message("", name)));
    return;
  }
  if (!v.is_table()) {
    out.push_back(finding(
        v, name + " = " + show(v) + ": [" + name + "] must be a table, got " + type_name(v)));
    return;
  }
  for (const auto& [key, value] : v.as_table())
    if (!find_key(name, key)) out.push_back(finding(value, unknown_key_message(name, key)));
}

/// Rejects every unknown table and key of the file at once, in file order.
void check_names(const toml::value& root) {
  std::vector<Finding> found;
  for (const auto& [name, v] : root.as_table()) check_entry(name, v, found);
  if (found.empty()) return;
  std::sort(found.begin(), found.end(), [](const Finding& a, const Finding& b) {
    return std::tie(a.line, a.column) < std::tie(b.line, b.column);
  });
  std::string msg;
  for (const auto& f : found) msg += (msg.empty() ? "" : "\n") + f.text;
  throw ConfigError(msg);
}

// ---------------------------------------------------------------------------------------------
// The file and the --set overrides.

/// The text without leading and trailing blanks.
std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string_view::npos) return "";
  return std::string(s.substr(b, s.find_last_not_of(" \t") - b + 1));
}

/// Column of the caret toml11 draws under source line `line` of a syntax error, or 0.
std::uint_least32_t caret_column(const std::string& what, std::uint_least32_t line) {
  std::istringstream in(what);
  bool under = false;  // the previous line was source line `line`
  for (std::string text; std::getline(in, text);) {
    const auto bar = text.find(" | ");
    if (bar == std::string::npos) {
      under = false;
      continue;
    }
    const std::string label = trim(std::string_view(text).substr(0, bar));
    if (under && label.empty()) {
      const auto mark = text.find_first_of("^~", bar + 3);
      if (mark != std::string::npos) return static_cast<std::uint_least32_t>(mark - (bar + 3) + 1);
    }
    under = label == std::to_string(line);
  }
  return 0;
}

/// Parses a TOML file; a missing file or a syntax error becomes a ConfigError.
toml::value parse_file(const std::string& path) {
  std::error_code ec;
  std::ifstream in(path, std::ios::binary);
  if (!in || fs::is_directory(path, ec)) throw ConfigError("cannot open config file " + path);
  try {
    return toml::parse(in, path);
  } catch (const toml::syntax_error& e) {
    const std::string what = e.what();
    const auto column = caret_column(what, e.location().line());
    throw ConfigError(fmt::format("{}:{}:{}: TOML syntax error\n{}", path, e.location().line(),
                                  column ? column : e.location().column(), what));
  } catch (const std::exception& e) {
    throw ConfigError(path + ": " + e.what());
  }
}

/// The TOML value of an override's right-hand side, or the text itself if it is not TOML.
toml::value parse_override_value(const std::string& text, const std::string& label, bool textual) {
  std::istringstream in("v = " + text);
  try {
    const toml::value t = toml::parse(in, label);
    const auto& tab = t.as_table();
    // A string key takes the text as written unless it is a TOML string (run.name=2024).
    if (tab.size() == 1 && tab.count("v") && (!textual || tab.at("v").is_string()))
      return tab.at("v");
  } catch (const std::exception&) {
    // Not TOML: the plain text (e.g. initial.data_file=foo.data).
  }
  return toml::value(text);
}

/// The known key an override names; throws naming the override otherwise.
const KeyInfo& override_key(const std::string& set, const std::string& key) {
  const auto dot = key.find('.');
  const std::string table = dot == std::string::npos ? "" : key.substr(0, dot);
  const std::string name = dot == std::string::npos ? key : key.substr(dot + 1);
  if (const KeyInfo* k = find_key(table, name)) return *k;
  const std::string where = "--set " + set + ": ";
  if (is_table_name(table)) throw ConfigError(where + unknown_key_message(table, name));
  if (table.empty()) throw ConfigError(where + unknown_key_message("", key));
  throw ConfigError(where + unknown_table_message(table));
}

/// Applies one "table.key=value" override to the parsed file.
void apply_override(toml::value& root, const std::string& set, Origins& o) {
  const auto eq = set.find('=');
  if (eq == std::string::npos)
    throw ConfigError("--set " + set + ": expected key=value (for example --set contact.mu=0.2)");
  const KeyInfo& k = override_key(set, trim(std::string_view(set).substr(0, eq)));
  const std::string text = trim(std::string_view(set).substr(eq + 1));
  auto& top = root.as_table();
  auto t = top.find(k.table);
  if (t == top.end()) t = top.emplace(k.table, toml::table{}).first;
  if (!t->second.is_table())
    throw ConfigError("--set " + set + ": [" + k.table + "] in the file is not a table (" +
                      place_of(t->second) + ")");
  t->second.as_table()[k.name] = parse_override_value(text, "--set " + set, k.textual);
  o.from_set[k.dotted()] = set;
  o.from_file.erase(k.dotted());
}

/// Makes initial.data_file absolute: against the config's folder, or the cwd for --set.
void resolve_data_file(Config& c, const std::string& config_path, const Origins& o) {
  if (c.initial.data_file.empty()) return;
  fs::path p(c.initial.data_file);
  if (p.is_relative()) {
    const bool from_set = o.from_set.count("initial.data_file") > 0;
    p = (from_set ? fs::current_path() : fs::absolute(config_path).parent_path()) / p;
  }
  c.initial.data_file = p.lexically_normal().string();
}

// ---------------------------------------------------------------------------------------------
// Validation.

/// Rejects one key unless ok.
void require(bool ok, const Origins& o, const std::string& key, const std::string& value,
             const std::string& problem) {
  if (!ok) reject(o, {{key, value}}, problem);
}

/// Range checks of one key (non-finite numbers never pass).
void positive(const Origins& o, const std::string& key, double x) {
  require(std::isfinite(x) && x > 0, o, key, show(x), "must be a finite number > 0");
}

void non_negative(const Origins& o, const std::string& key, double x) {
  require(std::isfinite(x) && x >= 0, o, key, show(x), "must be a finite number >= 0");
}

void finite(const Origins& o, const std::string& key, double x) {
  require(std::isfinite(x), o, key, show(x), "must be a finite number");
}

void at_least(const Origins& o, const std::string& key, std::int64_t x, std::int64_t lo) {
  require(x >= lo, o, key, show(x), "must be an integer >= " + std::to_string(lo));
}

/// Checks of one table each.
void check_run(const Config& c, const Origins& o) {
  require(!c.name.empty(), o, "run.name", show(c.name), "must not be empty");
  at_least(o, "run.steps", c.steps, 1);
  // TOML integers are signed 64-bit, so a larger seed could not be written back.
  require(c.seed <= static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()), o,
          "run.seed", std::to_string(c.seed), "must be an integer in [0, 2^63 - 1]");
}

void check_silo(const Config& c, const Origins& o) {
  positive(o, "silo.width", c.silo.width);
  positive(o, "silo.fill_height", c.silo.fill_height);
  finite(o, "silo.floor_y", c.silo.floor_y);
  positive(o, "silo.g", c.silo.g);
}

void check_grains(const Config& c, const Origins& o) {
  positive(o, "grains.diameter", c.grains.diameter);
  const double p = c.grains.polydispersity;
  require(p >= 0 && p < 1, o, "grains.polydispersity", show(p),
          "must be in [0, 1) (diameters are uniform in [d (1 - p), d (1 + p)])");
  positive(o, "grains.density", c.grains.density);
}

void check_contact(const Config& c, const Origins& o) {
  positive(o, "contact.kn", c.contact.kn);
  // The Coulomb rescale divides by kt.
  positive(o, "contact.kt", c.contact.kt);
  non_negative(o, "contact.gamma_n", c.contact.gamma_n);
  non_negative(o, "contact.gamma_t", c.contact.gamma_t);
  require(std::isfinite(c.contact.mu) && c.contact.mu >= 0, o, "contact.mu", show(c.contact.mu),
          "must be a finite number >= 0 (the Coulomb friction coefficient; the paper uses "
          "0.001 to 0.5)");
  positive(o, "contact.dt", c.contact.dt);
}

/// The two orifice spans must be disjoint (a piece of floor between them).
void check_orifice_overlap(const Config& c, const Origins& o) {
  const auto h = c.orifices();
  if (h.size() < 2 || h[0].right() < h[1].left()) return;
  reject(o,
         {{"orifices.distance", show(c.silo.distance)},
          {"orifices.small_width", show(c.silo.small_width)},
          {"orifices.large_width", show(c.silo.large_width)}},
         fmt::format("the small orifice [{}, {}] and the large orifice [{}, {}] overlap; the "
                     "centre-to-centre distance must exceed (small_width + large_width) / 2 = {}",
                     show(h[0].left()), show(h[0].right()), show(h[1].left()), show(h[1].right()),
                     show(0.5 * (c.silo.small_width + c.silo.large_width))));
}

/// An orifice must keep at least one largest grain diameter of floor to each side wall.
void check_orifice_walls(const Config& c, const Origins& o, const Orifice& h,
                         const std::string& which, const std::vector<Item>& items) {
  const double gap = c.grains.diameter * (1.0 + c.grains.polydispersity);
  if (h.left() >= gap && h.right() <= c.silo.width - gap) return;
  reject(o, items,
         fmt::format("the {} orifice spans [{}, {}], which must lie inside the silo (0, {}) with "
                     "a gap of at least one largest grain diameter ({}) to each side wall, i.e. "
                     "within [{}, {}]",
                     which, show(h.left()), show(h.right()), show(c.silo.width), show(gap),
                     show(gap), show(c.silo.width - gap)));
}

/// The orifices: sizes, then their spans against each other and the walls.
void check_orifices(const Config& c, const Origins& o) {
  positive(o, "orifices.small_width", c.silo.small_width);
  positive(o, "orifices.large_width", c.silo.large_width);
  finite(o, "orifices.small_centre", c.silo.small_centre);
  positive(o, "orifices.distance", c.silo.distance);
  check_orifice_overlap(c, o);
  const auto h = c.orifices();
  check_orifice_walls(c, o, h[0], "small",
                      {{"orifices.small_centre", show(c.silo.small_centre)},
                       {"orifices.small_width", show(c.silo.small_width)}});
  if (h.size() > 1)
    check_orifice_walls(c, o, h[1], "large",
                        {{"orifices.distance", show(c.silo.distance)},
                         {"orifices.small_centre", show(c.silo.small_centre)},
                         {"orifices.large_width", show(c.silo.large_width)}});
}

void check_floor(const Config& c, const Origins& o) {
  positive(o, "floor.particle_diameter", c.floor.particle_diameter);
}

/// initial.data_file must name an existing file when the state comes from it.
void check_data_file(const Config& c, const Origins& o) {
  if (c.initial.source != InitialSource::kLammpsData) return;
  if (c.initial.data_file.empty())
    reject(o, {{"initial.source", "\"lammps_data\""}, {"initial.data_file", "\"\""}},
           "initial.source = \"lammps_data\" needs initial.data_file, the path of a LAMMPS data "
           "file");
  std::error_code ec;
  require(fs::is_regular_file(c.initial.data_file, ec), o, "initial.data_file",
          show(c.initial.data_file),
          "no such file: " + c.initial.data_file +
              " (initial.source = \"lammps_data\" needs an existing LAMMPS data file)");
}

void check_initial(const Config& c, const Origins& o) {
  at_least(o, "initial.frozen_type", c.initial.frozen_type, 1);
  positive(o, "initial.ke_threshold", c.initial.ke_threshold);
  positive(o, "initial.settle_time_limit", c.initial.settle_time_limit);
  positive(o, "initial.settle_check_every", c.initial.settle_check_every);
  non_negative(o, "initial.settle_dt", c.initial.settle_dt);
  // Beyond hexagonal close packing no non-overlapping set exists.
  const double phi = c.initial.packing_fraction, phi_max = M_PI / (2.0 * std::sqrt(3.0));
  require(phi > 0 && phi < phi_max, o, "initial.packing_fraction", show(phi),
          "must be in (0, " + format_short(phi_max) + ") (hexagonal packing is the limit)");
  check_data_file(c, o);
}

void check_recirculation(const Config& c, const Origins& o) {
  positive(o, "recirculation.depth", c.recirculation.depth);
  positive(o, "recirculation.lift", c.recirculation.lift);
}

void check_neighbor(const Config& c, const Origins& o) {
  positive(o, "neighbor.skin", c.neighbor.skin);
  require(std::isfinite(c.neighbor.near_skin) && c.neighbor.near_skin >= 0 &&
              c.neighbor.near_skin <= c.neighbor.skin,
          o, "neighbor.near_skin", show(c.neighbor.near_skin),
          "must be a finite number from 0 (no near list) to neighbor.skin (" +
              show(c.neighbor.skin) + ")");
  at_least(o, "neighbor.block_w", c.neighbor.block_w, 1);
  require(c.neighbor.block_h >= 0, o, "neighbor.block_h", show(c.neighbor.block_h),
          "must be an integer >= 0 (0: full-height columns)");
  require(c.neighbor.parallel_min_particles >= 0, o, "neighbor.parallel_min_particles",
          show(c.neighbor.parallel_min_particles), "must be an integer >= 0 (0: always parallel)");
}

void check_output(const Config& c, const Origins& o) {
  at_least(o, "output.dump_every", c.output.dump_every, 0);
  for (const Step s : c.output.dump_steps)
    require(s >= 0, o, "output.dump_steps", show(s), "every step must be an integer >= 0");
  at_least(o, "output.hash_every", c.output.hash_every, 0);
  non_negative(o, "output.progress_every", c.output.progress_every);
  positive(o, "jam.t_quiet", c.jam.t_quiet);
  positive(o, "probe.interval", c.probe.interval);
  positive(o, "probe.box", c.probe.box);
  positive(o, "probe.height", c.probe.height);
  non_negative(o, "checkpoint.every", c.checkpoint.every);
  at_least(o, "checkpoint.keep", c.checkpoint.keep, 1);
}

/// The smallest contact time of the config and the case it comes from.
struct ContactTime {
  double t_c;
  std::string what;
};

/// Smallest grains (diameter d (1 - p)) against each other (meff = m/2) and a wall (meff = m).
ContactTime smallest_contact_time(const Config& c, const Origins& o) {
  const double d_min = c.grains.diameter * (1.0 - c.grains.polydispersity);
  const double m_min = M_PI * d_min * d_min * d_min * c.grains.density / 6.0;
  ContactTime best{std::numeric_limits<double>::infinity(), ""};
  const std::array<std::pair<double, const char*>, 2> cases{
      {{0.5 * m_min, "each other"}, {m_min, "a wall"}}};
  for (const auto& [meff, partner] : cases) {
    const double w0sq = c.contact.kn / meff, damp = 0.25 * c.contact.gamma_n * c.contact.gamma_n;
    if (!(w0sq > damp))
      reject(o, {{"contact.gamma_n", show(c.contact.gamma_n)}, {"contact.kn", show(c.contact.kn)}},
             fmt::format("the contact of the smallest grains (diameter {}) with {} is overdamped "
                         "(gamma_n^2 / 4 = {} >= kn / meff = {}): there is no bounce and no "
                         "contact time; lower gamma_n or raise kn",
                         show(d_min), partner, format_short(damp), format_short(w0sq)));
    const double t = contact_time(c.contact, meff);
    if (t < best.t_c)
      best = {t, fmt::format("grains of diameter {} against {}, meff = {}", show(d_min), partner,
                             format_short(meff))};
  }
  return best;
}

/// A time step must resolve the shortest contact: error above t_c/5, warning above t_c/20.
void check_step(Config& c, const Origins& o, const std::string& key, double dt,
                const ContactTime& tc) {
  const std::string why = fmt::format(
      "t_c / dt = {}, where t_c = {} is the smallest contact time ({}); DEM practice is t_c / dt "
      "of about 20 to 50",
      format_short(tc.t_c / dt), format_short(tc.t_c), tc.what);
  if (dt > tc.t_c / 5.0)
    reject(o, {{key, show(dt)}}, "must be <= t_c / 5 = " + format_short(tc.t_c / 5.0) + ": " + why);
  if (dt <= tc.t_c / 20.0) return;
  const std::string warning = describe(o, {{key, show(dt)}}) +
                              ": above t_c / 20 = " + format_short(tc.t_c / 20.0) + ": " + why;
  if (std::find(c.warnings.begin(), c.warnings.end(), warning) == c.warnings.end())
    c.warnings.push_back(warning);
}

/// contact.dt and a nonzero initial.settle_dt against the smallest contact time.
void check_time_steps(Config& c, const Origins& o) {
  const ContactTime tc = smallest_contact_time(c, o);
  check_step(c, o, "contact.dt", c.contact.dt, tc);
  if (c.initial.settle_dt > 0) check_step(c, o, "initial.settle_dt", c.initial.settle_dt, tc);
}

/// Every check, in file order of the keys, then the ones that combine sections.
void validate(Config& c, const Origins& o) {
  check_run(c, o);
  check_silo(c, o);
  check_grains(c, o);
  check_contact(c, o);
  check_floor(c, o);
  check_initial(c, o);
  check_recirculation(c, o);
  check_neighbor(c, o);
  check_output(c, o);
  check_orifices(c, o);
  check_time_steps(c, o);
}

// ---------------------------------------------------------------------------------------------
// Writing.

/// A field value as a TOML literal (one overload per type).
std::string literal(double x) {
  return toml_float(x);
}
std::string literal(std::int64_t x) {
  return std::to_string(x);
}
std::string literal(std::uint64_t x) {
  return std::to_string(x);
}
std::string literal(int x) {
  return std::to_string(x);
}
std::string literal(bool x) {
  return x ? "true" : "false";
}
std::string literal(const std::string& s) {
  return toml_string(s);
}

std::string literal(const std::vector<Step>& v) {
  std::string s = "[";
  for (const Step x : v) s += (s.size() > 1 ? ", " : "") + std::to_string(x);
  return s + "]";
}

template <class E>
requires std::is_enum_v<E> std::string literal(E e) {
  return toml_string(choice_name(e));
}

}  // namespace

Config load_config(const std::string& path, const std::vector<std::string>& overrides) {
  toml::value root = parse_file(path);
  Origins origins;
  for (const auto& set : overrides) apply_override(root, set, origins);
  check_names(root);
  Config c;
  c.source_path = path;
  read_all(root, origins, c);
  resolve_data_file(c, path, origins);
  validate(c, origins);
  return c;
}

void validate_config(Config& c) {
  if (!c.initial.data_file.empty() && fs::path(c.initial.data_file).is_relative())
    c.initial.data_file = fs::absolute(c.initial.data_file).lexically_normal().string();
  validate(c, Origins{});
}

std::string to_toml(const Config& c) {
  std::ostringstream out;
  out << "# silodem resolved configuration: every key with the value the run used.\n";
  if (!c.source_path.empty()) {
    std::string from = c.source_path;
    std::replace_if(
        from.begin(), from.end(), [](char ch) { return ch == '\n' || ch == '\r'; }, ' ');
    out << "# read from " << from << "\n";
  }
  std::string_view current;
  visit_keys(c, [&](std::string_view table, std::string_view name, const auto& field) {
    if (table != current) out << "\n[" << table << "]\n";
    current = table;
    out << name << " = " << literal(field) << "\n";
  });
  return out.str();
}

}  // namespace silodem
