// ast.cpp — Ast construction and copying, the operator table, diagnostics.
#include "strata/logic/ast.hpp"

#include <algorithm>

#include "lexer.hpp"

namespace strata::logic {

// ---------------------------------------------------------------------------------------------
// Ast

namespace {

// Copies everything but the tail.
void copy_node(Ast& dst, const Ast& src) {
  dst.kind = src.kind;
  dst.name = src.name;
  dst.ival = src.ival;
  dst.fval = src.fval;
  dst.args = src.args;
  dst.loc = src.loc;
}

}  // namespace

Ast::Ast(const Ast& o) : kind(o.kind), name(o.name), ival(o.ival), fval(o.fval), args(o.args), loc(o.loc) {
  // A chain of list tails is copied iteratively (the recursion is on argument nesting only).
  Ast* dst = this;
  for (const Ast* src = o.tail.get(); src; src = src->tail.get()) {
    dst->tail = std::make_unique<Ast>();
    copy_node(*dst->tail, *src);
    dst = dst->tail.get();
  }
}

Ast& Ast::operator=(const Ast& o) {
  if (this != &o) {
    Ast copy(o);
    *this = std::move(copy);
  }
  return *this;
}

bool Ast::is_ground() const {
  if (kind == Kind::Var) return false;
  for (const Ast& a : args)
    if (!a.is_ground()) return false;
  return !tail || tail->is_ground();
}

Ast Ast::var(std::string n, Location l) {
  Ast a;
  a.kind = Kind::Var;
  a.name = std::move(n);
  a.loc = std::move(l);
  return a;
}

Ast Ast::atom(std::string n, Location l) {
  Ast a;
  a.kind = Kind::Atom;
  a.name = std::move(n);
  a.loc = std::move(l);
  return a;
}

Ast Ast::integer(int64_t v, Location l) {
  Ast a;
  a.kind = Kind::Int;
  a.ival = v;
  a.loc = std::move(l);
  return a;
}

Ast Ast::real(double v, Location l) {
  Ast a;
  a.kind = Kind::Float;
  a.fval = v;
  a.loc = std::move(l);
  return a;
}

Ast Ast::string(std::string s, Location l) {
  Ast a;
  a.kind = Kind::String;
  a.name = std::move(s);
  a.loc = std::move(l);
  return a;
}

Ast Ast::compound(std::string n, std::vector<Ast> a, Location l) {
  Ast c;
  c.kind = Kind::Compound;
  c.name = std::move(n);
  c.args = std::move(a);
  c.loc = std::move(l);
  return c;
}

Ast Ast::list(std::vector<Ast> elems, std::unique_ptr<Ast> tail, Location l) {
  // Normalize: a [] tail is no tail, and a list tail is merged into this list, so that the
  // parser's [a|[b|[c]]] is the same flat node as [a,b,c].
  while (tail) {
    if (tail->is_nil()) {
      tail.reset();
    } else if (tail->kind == Kind::List) {
      std::unique_ptr<Ast> t = std::move(tail);
      for (Ast& e : t->args) elems.push_back(std::move(e));
      tail = std::move(t->tail);
    } else {
      break;
    }
  }
  if (elems.empty() && tail) {  // [ | T] with no elements is just T
    Ast t = std::move(*tail);
    return t;
  }
  Ast a;
  a.kind = Kind::List;
  a.args = std::move(elems);
  a.tail = std::move(tail);
  a.loc = std::move(l);
  return a;
}

// ---------------------------------------------------------------------------------------------
// OpTable

namespace {

struct StdOp {
  int priority;
  OpType type;
  const char* name;
};

// SWI-Prolog 9's operators (as `current_op/3` lists them), ProbLog's `::` and clpfd's `#` family.
constexpr StdOp kStandardOps[] = {
    {1200, OpType::xfx, ":-"}, {1200, OpType::xfx, "-->"}, {1200, OpType::xfx, "=>"},
    {1200, OpType::fx, ":-"}, {1200, OpType::fx, "?-"},
    {1150, OpType::fx, "dynamic"}, {1150, OpType::fx, "discontiguous"}, {1150, OpType::fx, "initialization"},
    {1150, OpType::fx, "meta_predicate"}, {1150, OpType::fx, "module_transparent"},
    {1150, OpType::fx, "multifile"}, {1150, OpType::fx, "public"}, {1150, OpType::fx, "thread_local"},
    {1150, OpType::fx, "thread_initialization"}, {1150, OpType::fx, "volatile"}, {1150, OpType::fx, "table"},
    {1105, OpType::xfy, "|"}, {1100, OpType::xfy, ";"},
    {1050, OpType::xfy, "->"}, {1050, OpType::xfy, "*->"},
    {1000, OpType::xfy, ","},
    {1000, OpType::xfx, "::"},  // ProbLog: 0.7::a (problog/parser.py: binop 1000 xfx)
    {900, OpType::fy, "\\+"},
    {800, OpType::xfx, ":="},
    {760, OpType::yfx, "#<==>"}, {750, OpType::xfy, "#==>"}, {750, OpType::yfx, "#<=="},
    {740, OpType::yfx, "#\\/"}, {730, OpType::yfx, "#\\"}, {720, OpType::yfx, "#/\\"}, {710, OpType::fy, "#\\"},
    {700, OpType::xfx, "="}, {700, OpType::xfx, "\\="}, {700, OpType::xfx, "=="}, {700, OpType::xfx, "\\=="},
    {700, OpType::xfx, "@<"}, {700, OpType::xfx, "@>"}, {700, OpType::xfx, "@=<"}, {700, OpType::xfx, "@>="},
    {700, OpType::xfx, "=.."}, {700, OpType::xfx, "is"}, {700, OpType::xfx, "=:="}, {700, OpType::xfx, "=\\="},
    {700, OpType::xfx, "<"}, {700, OpType::xfx, ">"}, {700, OpType::xfx, "=<"}, {700, OpType::xfx, ">="},
    {700, OpType::xfx, ">:<"}, {700, OpType::xfx, ":<"}, {700, OpType::xfx, "as"}, {700, OpType::xfx, "=@="},
    {700, OpType::xfx, "\\=@="},
    {700, OpType::xfx, "#="}, {700, OpType::xfx, "#\\="}, {700, OpType::xfx, "#<"}, {700, OpType::xfx, "#>"},
    {700, OpType::xfx, "#=<"}, {700, OpType::xfx, "#>="},
    {600, OpType::xfy, ":"},
    {500, OpType::yfx, "+"}, {500, OpType::yfx, "-"}, {500, OpType::yfx, "/\\"}, {500, OpType::yfx, "\\/"},
    {400, OpType::yfx, "xor"},
    {400, OpType::yfx, "*"}, {400, OpType::yfx, "/"}, {400, OpType::yfx, "//"}, {400, OpType::yfx, "mod"},
    {400, OpType::yfx, "rem"}, {400, OpType::yfx, "<<"}, {400, OpType::yfx, ">>"}, {400, OpType::yfx, "div"},
    {400, OpType::yfx, "rdiv"},
    {200, OpType::xfx, "**"}, {200, OpType::xfy, "^"},
    {200, OpType::fy, "-"}, {200, OpType::fy, "+"}, {200, OpType::fy, "\\"},
    {100, OpType::yfx, "."},
    {1, OpType::fx, "$"},
};

// Adds, replaces or removes an operator in a sorted entry vector (a template so that it can work
// on OpTable's private entry type).
template <class Entries>
void add_op(Entries& entries, int priority, OpType type, const std::string& name) {
  auto it = std::lower_bound(entries.begin(), entries.end(), name,
                             [](const auto& e, const std::string& n) { return e.first < n; });
  if (it == entries.end() || it->first != name) {
    if (priority <= 0) return;
    it = entries.insert(it, {name, {}});
  }
  OpTable::Def d{priority > 0 ? priority : 0, type};
  switch (type) {
    case OpType::fx: case OpType::fy: it->second.pre = d; break;
    case OpType::xfx: case OpType::xfy: case OpType::yfx: it->second.in = d; break;
    case OpType::xf: case OpType::yf: it->second.post = d; break;
  }
  const auto& e = it->second;
  if (e.pre.priority == 0 && e.in.priority == 0 && e.post.priority == 0) entries.erase(it);
}

}  // namespace

OpTable::OpTable() {
  // The standard table is built once (it is immutable) and copied into each OpTable.
  static const decltype(entries_) kStandard = [] {
    decltype(entries_) v;
    for (const StdOp& op : kStandardOps) add_op(v, op.priority, op.type, op.name);
    return v;
  }();
  entries_ = kStandard;
}

OpTable::Entry* OpTable::find(const std::string& name) {
  auto it = std::lower_bound(entries_.begin(), entries_.end(), name,
                             [](const auto& e, const std::string& n) { return e.first < n; });
  return it != entries_.end() && it->first == name ? &it->second : nullptr;
}

const OpTable::Entry* OpTable::find(const std::string& name) const {
  auto it = std::lower_bound(entries_.begin(), entries_.end(), name,
                             [](const auto& e, const std::string& n) { return e.first < n; });
  return it != entries_.end() && it->first == name ? &it->second : nullptr;
}

void OpTable::add(int priority, OpType type, const std::string& name) { add_op(entries_, priority, type, name); }

OpTable::Def OpTable::prefix(const std::string& name) const {
  const Entry* e = find(name);
  return e ? e->pre : Def{};
}

OpTable::Def OpTable::infix(const std::string& name) const {
  const Entry* e = find(name);
  return e ? e->in : Def{};
}

OpTable::Def OpTable::postfix(const std::string& name) const {
  const Entry* e = find(name);
  return e ? e->post : Def{};
}

bool OpTable::is_op(const std::string& name) const { return find(name) != nullptr; }

// ---------------------------------------------------------------------------------------------
// Diagnostics

ParseError::ParseError(Location loc, std::string message, std::string source_line)
    : Error(format_diagnostic(loc, "error", message, source_line), loc),
      loc_(std::move(loc)),
      message_(std::move(message)),
      source_line_(std::move(source_line)) {}

std::string format_diagnostic(const Location& loc, std::string_view severity, std::string_view message,
                              std::string_view source_line) {
  std::string out = loc.str();
  out += ": ";
  out += severity;
  out += ": ";
  out += message;
  out += '\n';
  if (source_line.empty()) return out;

  // Show the line (a window of about 80 bytes around the column when it is long), control
  // characters and invalid UTF-8 as '?', and a caret under the column.
  constexpr size_t kWindow = 80;
  const size_t col0 = loc.col > 0 ? static_cast<size_t>(loc.col - 1) : 0;
  size_t b = 0, e = source_line.size();
  if (e > kWindow + kWindow / 4) {
    b = col0 > kWindow / 2 ? col0 - kWindow / 2 : 0;
    if (b > e) b = e;
    e = std::min(source_line.size(), b + kWindow);
    if (e - b < kWindow) b = e > kWindow ? e - kWindow : 0;
    auto cont = [&](size_t i) { return (static_cast<unsigned char>(source_line[i]) & 0xC0) == 0x80; };
    for (int k = 0; k < 3 && b > 0 && b < source_line.size() && cont(b); ++k) --b;
    for (int k = 0; k < 3 && e < source_line.size() && cont(e); ++k) --e;
  }
  std::string shown = "  ", caret = "  ";
  if (b > 0) {
    shown += "...";
    caret += "   ";
  }
  size_t i = b;
  while (i < e) {
    uint32_t cp = 0;
    int len = lex::decode_utf8(source_line, i, cp);
    if (len == 0 || i + len > e) {
      shown += '?';
      len = 1;
    } else if ((cp < 0x20 && cp != '\t') || cp == 0x7F || (cp >= 0x80 && cp < 0xA0)) {
      shown += '?';
    } else {
      shown.append(source_line.substr(i, len));
    }
    if (i < col0) caret += cp == '\t' && len == 1 ? '\t' : ' ';
    i += len;
  }
  if (e < source_line.size()) shown += "...";
  for (; i < col0 && i < source_line.size() + 1; ++i) caret += ' ';
  caret += '^';
  out += shown;
  out += '\n';
  out += caret;
  out += '\n';
  return out;
}

}  // namespace strata::logic
