// A task folder's manifest (task.json) and its layout file.
#include "strata/world/task.hpp"

#include <algorithm>
#include <cctype>
#include <set>

#include <nlohmann/json.hpp>

#include "strata/logic/engine.hpp"
#include "strata/logic/io.hpp"

namespace strata::world {

namespace {

using nlohmann::json;

std::string trim(std::string s) {
  size_t a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  size_t b = s.find_last_not_of(" \t");
  return s.substr(a, b - a + 1);
}

// The predicate of an atom template: the text before its first '('.
std::string functor_of(const std::string& atom) {
  std::string f = trim(atom.substr(0, atom.find('(')));
  return f;
}

bool is_name(const std::string& s) {
  if (s.empty() || !std::isalpha(static_cast<unsigned char>(s[0]))) return false;
  for (char c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') return false;
  return true;
}

// Reads an entry with a clear error: `where` names it in task.json.
struct Reader {
  const std::string& file;
  [[noreturn]] void fail(const std::string& where, const std::string& why) const {
    throw WorldError(file, where + ": " + why);
  }
  std::string str(const json& j, const std::string& key, const std::string& where, bool required = true) const {
    if (!j.contains(key)) {
      if (required) fail(where, "missing \"" + key + "\"");
      return "";
    }
    if (!j.at(key).is_string()) fail(where + "." + key, "expected a string");
    return j.at(key).get<std::string>();
  }
  std::vector<std::string> strs(const json& j, const std::string& where) const {
    if (!j.is_array()) fail(where, "expected an array of strings");
    std::vector<std::string> out;
    for (const json& x : j) {
      if (!x.is_string()) fail(where, "expected an array of strings");
      out.push_back(x.get<std::string>());
    }
    return out;
  }
  size_t count(const json& j, const std::string& where) const {
    if (!j.is_number_integer() || j.get<long long>() < 0) fail(where, "expected a non-negative integer");
    return size_t(j.get<long long>());
  }
};

QueryTemplate::Var parse_var(const Reader& r, const std::string& text, const std::string& where) {
  // NAME in objects|places|levels|lists(D,N)
  QueryTemplate::Var v;
  size_t in = text.find(" in ");
  if (in == std::string::npos) r.fail(where, "expected `NAME in DOMAIN`, got `" + text + "`");
  v.name = trim(text.substr(0, in));
  std::string d = trim(text.substr(in + 4));
  if (!is_name(v.name)) r.fail(where, "bad variable name `" + v.name + "`");
  auto plain = [](const std::string& x) { return x == "objects" || x == "places" || x == "levels"; };
  if (d.rfind("lists(", 0) == 0 && d.back() == ')') {
    std::string inner = d.substr(6, d.size() - 7);
    size_t comma = inner.find(',');
    if (comma == std::string::npos) r.fail(where, "expected lists(DOMAIN,N), got `" + d + "`");
    v.domain = trim(inner.substr(0, comma));
    std::string n = trim(inner.substr(comma + 1));
    if (n.empty() || n.size() > 3 || !std::all_of(n.begin(), n.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); }) ||
        std::stoul(n) == 0)
      r.fail(where, "lists(DOMAIN,N) needs N between 1 and 999, got `" + n + "`");
    v.max_length = std::stoul(n);
  } else {
    v.domain = d;
  }
  if (!plain(v.domain)) r.fail(where, "unknown domain `" + v.domain + "` (objects, places, levels or lists(D,N))");
  return v;
}

Layout parse_layout(std::string_view text, const std::string& file) {
  json j;
  try {
    j = json::parse(text.begin(), text.end());
  } catch (const json::exception& e) {
    throw WorldError(file, std::string("malformed JSON: ") + e.what());
  }
  Layout l;
  Reader r{file};
  if (!j.is_object()) r.fail("(top)", "expected an object");
  if (!j.contains("sites") || !j.at("sites").is_array()) r.fail("sites", "expected an array of sites");
  for (size_t i = 0; i < j.at("sites").size(); ++i) {
    const json& s = j.at("sites")[i];
    if (!s.is_object()) r.fail("sites[" + std::to_string(i) + "]", "expected an object");
    l.places.push_back(r.str(s, "name", "sites[" + std::to_string(i) + "]"));
  }
  if (!j.contains("levels")) r.fail("(top)", "missing \"levels\"");
  l.levels = r.strs(j.at("levels"), "levels");
  if (l.levels.empty()) r.fail("levels", "needs at least one level");
  l.anchor = r.str(j, "anchor", "(top)", false);
  return l;
}

}  // namespace

std::string read_task_file(const std::string& path) {
  try {
    return logic::read_file(path, size_t(64) << 20);
  } catch (const logic::IoError& e) {
    throw WorldError(path, std::string("cannot read: ") + e.what());
  }
}

std::string fill_template(const std::string& text, const std::vector<std::pair<std::string, std::string>>& values) {
  std::string out;
  for (size_t i = 0; i < text.size();) {
    if (text[i] == '%') {
      const std::pair<std::string, std::string>* best = nullptr;
      for (const auto& v : values)
        if (text.compare(i + 1, v.first.size(), v.first) == 0 && (!best || v.first.size() > best->first.size()))
          best = &v;
      if (best) {
        out += best->second;
        i += 1 + best->first.size();
        continue;
      }
    }
    out += text[i++];
  }
  return out;
}

TaskSpec TaskSpec::parse(std::string_view text, const std::string& file,
                         const std::function<std::string(const std::string&)>& read) {
  json j;
  try {
    j = json::parse(text.begin(), text.end());
  } catch (const json::exception& e) {
    throw WorldError(file, std::string("malformed JSON: ") + e.what());
  }
  Reader r{file};
  if (!j.is_object()) r.fail("(top)", "expected an object");
  TaskSpec t;
  t.name = r.str(j, "name", "(top)");
  t.description = r.str(j, "description", "(top)", false);

  if (j.contains("files")) {
    const json& f = j.at("files");
    if (!f.is_object()) r.fail("files", "expected an object");
    for (auto [key, field] : {std::pair<const char*, std::string*>{"background", &t.background},
                              {"ground_truth", &t.ground_truth},
                              {"objective", &t.objective_file},
                              {"stages", &t.stages},
                              {"catalogue", &t.catalogue},
                              {"layout", &t.layout_file}})
      if (f.contains(key)) *field = r.str(f, key, "files");
    for (auto it = f.begin(); it != f.end(); ++it)
      if (!std::set<std::string>{"background", "ground_truth", "objective", "stages", "catalogue", "layout"}.count(it.key()))
        r.fail("files", "unknown entry \"" + it.key() + "\"");
  }

  if (!j.contains("facts") || !j.at("facts").is_object()) r.fail("(top)", "missing \"facts\" (object, blocked, goal)");
  const json& facts = j.at("facts");
  t.object_pred = r.str(facts, "object", "facts");
  t.blocked_pred = r.str(facts, "blocked", "facts");
  t.goal_pred = r.str(facts, "goal", "facts");
  for (const std::string* p : {&t.object_pred, &t.blocked_pred, &t.goal_pred})
    if (!is_name(*p)) r.fail("facts", "`" + *p + "` is not a predicate name");

  if (!j.contains("plan") || !j.at("plan").is_object()) r.fail("(top)", "missing \"plan\"");
  const json& p = j.at("plan");
  Objective& o = t.objective;
  o.group_goal = r.str(p, "group_goal", "plan");
  o.places_goal = r.str(p, "places_goal", "plan");
  o.distinct_goal = r.str(p, "distinct_goal", "plan");
  o.check = r.str(p, "check", "plan");
  o.group_generator = r.str(p, "group_generator", "plan");
  o.group_atom = r.str(p, "group_atom", "plan");
  o.places_atom = r.str(p, "places_atom", "plan");
  o.base_level = r.str(p, "base_level", "plan");
  o.level_successor = r.str(p, "level_successor", "plan");
  if (p.contains("stage_queries")) o.stage_queries = r.strs(p.at("stage_queries"), "plan.stage_queries");

  if (j.contains("examples")) {
    if (!j.at("examples").is_array()) r.fail("examples", "expected an array");
    for (size_t i = 0; i < j.at("examples").size(); ++i) {
      const std::string where = "examples[" + std::to_string(i) + "]";
      const json& e = j.at("examples")[i];
      if (!e.is_object()) r.fail(where, "expected an object");
      ExampleTemplate x;
      x.each = r.str(e, "each", where);
      x.atom = r.str(e, "atom", where);
      x.target = functor_of(x.atom);
      if (x.each != "object" && x.each != "group" && x.each != "state")
        r.fail(where, "\"each\" must be object, group or state, got \"" + x.each + "\"");
      if (!is_name(x.target)) r.fail(where, "`" + x.atom + "` is not an atom template");
      t.examples.push_back(std::move(x));
    }
  }

  if (j.contains("rule_match")) {
    if (!j.at("rule_match").is_array()) r.fail("rule_match", "expected an array");
    for (size_t i = 0; i < j.at("rule_match").size(); ++i) {
      const std::string where = "rule_match[" + std::to_string(i) + "]";
      const json& e = j.at("rule_match")[i];
      if (!e.is_object()) r.fail(where, "expected an object");
      QueryTemplate q;
      q.atom = r.str(e, "atom", where);
      q.target = functor_of(q.atom);
      if (!is_name(q.target)) r.fail(where, "`" + q.atom + "` is not an atom template");
      if (e.contains("for"))
        for (const std::string& v : r.strs(e.at("for"), where + ".for")) q.vars.push_back(parse_var(r, v, where + ".for"));
      for (const auto& v : q.vars)
        if (q.atom.find("%" + v.name) == std::string::npos) r.fail(where, "variable " + v.name + " is not in the atom");
      t.rule_match.push_back(std::move(q));
    }
  }

  if (!j.contains("generator") || !j.at("generator").is_object()) r.fail("(top)", "missing \"generator\"");
  const json& g = j.at("generator");
  Generator& gen = t.generator;
  gen.class_attribute = r.str(g, "class_attribute", "generator");
  if (!g.contains("classes")) r.fail("generator", "missing \"classes\"");
  gen.classes = r.strs(g.at("classes"), "generator.classes");
  if (gen.classes.empty()) r.fail("generator.classes", "needs at least one class");
  if (g.contains("class_size")) gen.class_size = r.count(g.at("class_size"), "generator.class_size");
  if (g.contains("place_choices")) {
    if (!g.at("place_choices").is_array()) r.fail("generator.place_choices", "expected an array of arrays of places");
    for (size_t i = 0; i < g.at("place_choices").size(); ++i) {
      auto v = r.strs(g.at("place_choices")[i], "generator.place_choices[" + std::to_string(i) + "]");
      if (v.size() < 2) r.fail("generator.place_choices[" + std::to_string(i) + "]", "needs at least two places");
      gen.place_choices.push_back(std::move(v));
    }
  }
  auto deal = [&](const char* key, bool test) {
    const std::string where = std::string("generator.") + key;
    if (!g.contains(key) || !g.at(key).is_object()) r.fail("generator", std::string("missing \"") + key + "\"");
    const json& d = g.at(key);
    Generator::Deal out;
    if (d.contains("tasks")) out.tasks = r.count(d.at("tasks"), where + ".tasks");
    if (test && out.tasks != 1) r.fail(where + ".tasks", "the test deal is one task");
    if (out.tasks == 0) r.fail(where + ".tasks", "needs at least one task");
    if (!d.contains("take") || !d.at("take").is_array()) r.fail(where, "missing \"take\" (an array of [class, count])");
    for (size_t i = 0; i < d.at("take").size(); ++i) {
      const json& e = d.at("take")[i];
      const std::string w = where + ".take[" + std::to_string(i) + "]";
      if (!e.is_array() || e.size() != 2 || !e[0].is_string()) r.fail(w, "expected [class, count]");
      std::string cls = e[0].get<std::string>();
      if (std::find(gen.classes.begin(), gen.classes.end(), cls) == gen.classes.end())
        r.fail(w, "`" + cls + "` is not one of generator.classes");
      out.take.push_back({cls, r.count(e[1], w)});
    }
    if (d.contains("distractors")) out.distractors = r.count(d.at("distractors"), where + ".distractors");
    out.distinct = r.str(d, "distinct", where, false);
    if (!d.contains("goal") || !d.at("goal").is_array() || d.at("goal").empty())
      r.fail(where, "missing \"goal\" (the group sizes)");
    for (const json& x : d.at("goal")) {
      if (!x.is_number_integer() || x.get<long long>() < 1 || x.get<long long>() > 1000)
        r.fail(where + ".goal", "expected group sizes (integers 1..1000)");
      out.goal.push_back(int(x.get<long long>()));
    }
    return out;
  };
  gen.train = deal("train", false);
  gen.test = deal("test", true);

  if (j.contains("experiment")) {
    const json& e = j.at("experiment");
    if (!e.is_object()) r.fail("experiment", "expected an object");
    auto numbers = [&](const char* key) {
      std::map<std::string, double> m;
      if (!e.contains(key)) return m;
      if (!e.at(key).is_object()) r.fail(std::string("experiment.") + key, "expected an object of numbers");
      for (auto it = e.at(key).begin(); it != e.at(key).end(); ++it) {
        if (!it.value().is_number()) r.fail(std::string("experiment.") + key + "." + it.key(), "expected a number");
        m[it.key()] = it.value().get<double>();
      }
      return m;
    };
    t.negative_rate = numbers("negative_rate");
    for (const auto& [k, v] : t.negative_rate)
      if (!(v >= 0 && v <= 1)) r.fail("experiment.negative_rate." + k, "must be in [0, 1]");
    t.reference = numbers("reference");
    t.reference_name = r.str(e, "reference_name", "experiment", false);
    if (!t.reference.empty() && t.reference_name.empty()) r.fail("experiment", "\"reference\" needs a \"reference_name\"");
  }

  if (j.contains("robustness")) {
    const json& rb = j.at("robustness");
    if (!rb.is_object()) r.fail("robustness", "expected an object");
    t.level_values = r.str(rb, "level_values", "robustness", false);
  }

  std::string layout_text = read(t.layout_file);
  const size_t slash = file.rfind('/');
  const std::string layout_path = (slash == std::string::npos ? "" : file.substr(0, slash + 1)) + t.layout_file;
  t.layout = parse_layout(layout_text, layout_path);
  for (const auto& choice : gen.place_choices)
    for (const std::string& s : choice)
      if (std::find(t.layout.places.begin(), t.layout.places.end(), s) == t.layout.places.end())
        r.fail("generator.place_choices", "`" + s + "` is not a site of " + layout_path);
  return t;
}

TaskSpec TaskSpec::load(const std::string& dir) {
  const std::string file = dir + "/task.json";
  std::string text = read_task_file(file);
  TaskSpec t = parse(text, file, [&](const std::string& name) { return read_task_file(dir + "/" + name); });
  t.dir = dir;
  return t;
}

}  // namespace strata::world
