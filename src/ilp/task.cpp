// Reading Popper task directories and example files.
#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "strata/ilp/learner.hpp"
#include "prolog_reader.hpp"
#include "strata/logic/engine.hpp"
#include "strata/logic/io.hpp"
#include "strata/logic/parser.hpp"

namespace strata::ilp {

namespace {

std::string read_file(const std::string& path) {
  try {
    return logic::read_file(path);
  } catch (const logic::IoError& e) {
    throw TaskError(e.what());
  }
}

}  // namespace

std::vector<Example> parse_examples(std::string_view text, const std::string& file, const PredSpec& head,
                                    std::vector<std::string>* warnings) {
  logic::OpTable ops;
  std::vector<Example> out;
  detail::read_clauses(text, file, ops, logic::ParseOptions{}, [&](logic::ReadClause& rc, const logic::Parser& parser) {
    auto fail = [&](const std::string& msg) {
      throw TaskError(logic::format_diagnostic(rc.loc, "error", msg, parser.line_text(rc.loc.line)));
    };
    const logic::Ast& t = rc.term;
    bool pos = t.kind == logic::Ast::Kind::Compound && t.name == "pos";
    bool neg = t.kind == logic::Ast::Kind::Compound && t.name == "neg";
    if ((!pos && !neg) || t.args.size() > 2)
      fail("expected an example pos(Atom), neg(Atom), pos(Atom, Weight) or neg(Atom, Weight)");
    Example e;
    e.positive = pos;
    e.atom = t.args[0];
    e.loc = rc.loc;
    const logic::Ast& a = e.atom;
    size_t arity = a.kind == logic::Ast::Kind::Compound ? a.args.size() : 0;
    bool is_atom = a.kind == logic::Ast::Kind::Atom || a.kind == logic::Ast::Kind::Compound;
    if (!is_atom || a.name != head.name || int(arity) != head.arity)
      fail("the example is not an atom of the head predicate " + head.name + "/" + std::to_string(head.arity));
    if (!a.is_ground()) fail("the example is not ground");
    if (t.args.size() == 2) {
      const logic::Ast& w = t.args[1];
      if (w.kind == logic::Ast::Kind::Int) e.weight = double(w.ival);
      else if (w.kind == logic::Ast::Kind::Float) e.weight = w.fval;
      else fail("an example's weight must be a number");
      if (!(e.weight > 0) || e.weight > 1e12) fail("an example's weight must be a number > 0");
    }
    out.push_back(std::move(e));
  }, warnings);
  return out;
}

Task read_task(const std::string& dir, const TaskReadOptions& opts) {
  Task t;
  std::string d = dir.empty() ? std::string(".") : dir;
  while (d.size() > 1 && d.back() == '/') d.pop_back();
  struct stat st;
  if (stat(d.c_str(), &st) != 0) throw TaskError(d + ": cannot open: " + std::strerror(errno));
  if (!S_ISDIR(st.st_mode)) throw TaskError(d + ": not a directory (expected a task with bk.pl, exs.pl, bias.pl)");
  std::string bias_path = d + "/bias.pl", exs_path = d + "/exs.pl", bk_path = d + "/bk.pl";
  std::string bias_text = read_file(bias_path);
  std::string exs_text = read_file(exs_path);
  t.background = read_file(bk_path);
  t.background_name = bk_path;
  t.bias = parse_bias(bias_text, bias_path, opts.bias);
  size_t before = t.warnings.size();
  t.examples = parse_examples(exs_text, exs_path, t.bias.head, &t.warnings);
  t.examples_skipped = t.warnings.size() - before;
  if (opts.strict && t.examples_skipped > 0) {
    std::string first = t.warnings[before];
    const std::string warn = ": warning: syntax error, clause skipped (as SWI-Prolog does): ";
    auto w = first.find(warn);
    if (w != std::string::npos) first.replace(w, warn.size(), ": error: syntax error (--strict): ");
    throw TaskError(first);
  }
  return t;
}

}  // namespace strata::ilp
