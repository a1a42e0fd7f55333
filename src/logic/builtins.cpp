// Builtin predicates written in C++ (deterministic ones; nondeterministic builtins are written
// in Prolog in library.cpp, over C++ helpers that return lists).
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "machine.hpp"
#include "strata/logic/io.hpp"
#include "strata/logic/parser.hpp"
#include "strata/logic/writer.hpp"

namespace strata::logic {

namespace {

bool try_unify(Machine& m, Cell a, Cell b) {
  size_t tr0 = m.trail.size();
  Cell* hb = m.HB;
  m.HB = m.H;
  bool ok = m.unify(a, b);
  m.HB = hb;
  if (!ok) m.undo_trail(tr0);
  return ok;
}

// Undo the bindings made since trail position tr0 (made with HB = H so all were trailed).
struct Probe {
  Machine& m;
  size_t tr0;
  Cell* hb;
  explicit Probe(Machine& mm) : m(mm), tr0(mm.trail.size()), hb(mm.HB) { m.HB = m.H; }
  void undo() { m.undo_trail(tr0); }
  ~Probe() { m.HB = hb; }
};

int64_t get_int(Machine& m, Cell c) {
  c = deref(c);
  if (tag_of(c) == TAG_REF) m.instantiation_error();
  if (tag_of(c) != TAG_INT) m.type_error("integer", c);
  return int_of(c);
}

uint32_t get_atom(Machine& m, Cell c) {
  c = deref(c);
  if (tag_of(c) == TAG_REF) m.instantiation_error();
  if (tag_of(c) != TAG_ATM) m.type_error("atom", c);
  return atom_of(c);
}

Cell nil() { return mk_atom(A_NIL); }

// --- type checks
bool bi_var(Machine&, Cell* a) { return tag_of(deref(a[0])) == TAG_REF; }
bool bi_nonvar(Machine&, Cell* a) { return tag_of(deref(a[0])) != TAG_REF; }
bool bi_atom(Machine&, Cell* a) { return tag_of(deref(a[0])) == TAG_ATM; }
bool bi_number(Machine&, Cell* a) {
  auto t = tag_of(deref(a[0]));
  return t == TAG_INT || t == TAG_FLT;
}
bool bi_integer(Machine&, Cell* a) { return tag_of(deref(a[0])) == TAG_INT; }
bool bi_float(Machine&, Cell* a) { return tag_of(deref(a[0])) == TAG_FLT; }
bool bi_atomic(Machine&, Cell* a) {
  auto t = tag_of(deref(a[0]));
  return t == TAG_ATM || t == TAG_INT || t == TAG_FLT;
}
bool bi_compound(Machine&, Cell* a) {
  auto t = tag_of(deref(a[0]));
  return t == TAG_STR || t == TAG_LST;
}
bool bi_callable(Machine&, Cell* a) { return is_callable_tag(deref(a[0])); }
bool bi_is_list(Machine& m, Cell* a) { return m.is_list(a[0]); }
bool bi_ground(Machine& m, Cell* a) { return m.is_ground(a[0]); }

// --- unification and comparison
bool bi_unify(Machine& m, Cell* a) { return m.unify(a[0], a[1]); }
bool bi_not_unify(Machine& m, Cell* a) {
  Probe p(m);
  bool ok = m.unify(a[0], a[1]);
  p.undo();
  return !ok;
}
bool bi_eq(Machine& m, Cell* a) { return m.compare(a[0], a[1]) == 0; }
bool bi_neq(Machine& m, Cell* a) { return m.compare(a[0], a[1]) != 0; }
bool bi_lt(Machine& m, Cell* a) { return m.compare(a[0], a[1]) < 0; }
bool bi_gt(Machine& m, Cell* a) { return m.compare(a[0], a[1]) > 0; }
bool bi_le(Machine& m, Cell* a) { return m.compare(a[0], a[1]) <= 0; }
bool bi_ge(Machine& m, Cell* a) { return m.compare(a[0], a[1]) >= 0; }
bool bi_compare(Machine& m, Cell* a) {
  Cell o = deref(a[0]);
  if (tag_of(o) != TAG_REF) {
    if (tag_of(o) != TAG_ATM) m.type_error("atom", o);
    const std::string& s = m.syms.name(atom_of(o));
    if (s != "<" && s != ">" && s != "=") m.domain_error("order", o);
  }
  int c = m.compare(a[1], a[2]);
  return m.unify(a[0], mk_atom(c < 0 ? A_LT : c > 0 ? A_GT : A_EQ));
}

bool occurs(Machine& m, Cell v, Cell t) {
  std::vector<Cell> vars;
  m.term_variables(t, vars);
  for (Cell x : vars)
    if (x == v) return true;
  return false;
}

bool bi_unify_oc(Machine& m, Cell* a) {
  Probe p(m);
  if (!m.unify(a[0], a[1])) {
    p.undo();
    return false;
  }
  // cyclic result: every variable bound in this unification must not occur in its value
  for (size_t i = p.tr0; i < m.trail.size(); ++i) {
    Cell* v = m.trail[i].addr;
    Cell val = *v;
    *v = mk_ref(v);
    bool cyc = occurs(m, mk_ref(v), val);
    *v = val;
    if (cyc) {
      p.undo();
      return false;
    }
  }
  return true;
}

// --- arithmetic
bool bi_is(Machine& m, Cell* a) { return m.unify(a[0], m.number_cell(m.eval(a[1]))); }
bool bi_ar_eq(Machine& m, Cell* a) { return m.num_compare(m.eval(a[0]), m.eval(a[1])) == 0; }
bool bi_ar_ne(Machine& m, Cell* a) { return m.num_compare(m.eval(a[0]), m.eval(a[1])) != 0; }
bool bi_ar_lt(Machine& m, Cell* a) { return m.num_compare(m.eval(a[0]), m.eval(a[1])) < 0; }
bool bi_ar_gt(Machine& m, Cell* a) { return m.num_compare(m.eval(a[0]), m.eval(a[1])) > 0; }
bool bi_ar_le(Machine& m, Cell* a) { return m.num_compare(m.eval(a[0]), m.eval(a[1])) <= 0; }
bool bi_ar_ge(Machine& m, Cell* a) { return m.num_compare(m.eval(a[0]), m.eval(a[1])) >= 0; }

bool bi_succ(Machine& m, Cell* a) {
  Cell x = deref(a[0]), y = deref(a[1]);
  if (tag_of(x) == TAG_INT) {
    if (int_of(x) < 0) m.type_error("not_less_than_zero", x);
    if (tag_of(y) != TAG_REF && tag_of(y) != TAG_INT) m.type_error("integer", y);
    return m.unify(y, m.new_int(int_of(x) + 1));
  }
  if (tag_of(x) != TAG_REF) m.type_error("integer", x);
  if (tag_of(y) == TAG_REF) m.instantiation_error();
  if (tag_of(y) != TAG_INT) m.type_error("integer", y);
  if (int_of(y) < 0) m.type_error("not_less_than_zero", y);
  if (int_of(y) == 0) return false;
  return m.unify(x, mk_int(int_of(y) - 1));
}

bool bi_plus(Machine& m, Cell* a) {
  Cell x = deref(a[0]), y = deref(a[1]), z = deref(a[2]);
  bool bx = tag_of(x) != TAG_REF, by = tag_of(y) != TAG_REF, bz = tag_of(z) != TAG_REF;
  if (bx && by) return m.unify(z, m.new_int(get_int(m, x) + get_int(m, y)));
  if (bx && bz) return m.unify(y, m.new_int(get_int(m, z) - get_int(m, x)));
  if (by && bz) return m.unify(x, m.new_int(get_int(m, z) - get_int(m, y)));
  m.instantiation_error();
}

// --- clpfd over bound or one-unknown linear terms
struct Linear {
  int64_t c0 = 0;
  std::vector<std::pair<Cell, int64_t>> terms;  // (variable, coefficient)
};

void linearize(Machine& m, Cell t, int64_t k, Linear& out) {
  t = deref(t);
  auto add_var = [&](Cell v, int64_t c) {
    for (auto& [x, cc] : out.terms)
      if (x == v) {
        cc += c;
        return;
      }
    out.terms.emplace_back(v, c);
  };
  switch (tag_of(t)) {
    case TAG_REF: add_var(t, k); return;
    case TAG_INT: out.c0 += k * int_of(t); return;
    case TAG_STR: {
      const Functor& f = m.functor_info(fun_of(*ptr_of(t)));
      const std::string& n = m.syms.name(f.name);
      if (f.arity == 2 && (n == "+" || n == "-")) {
        linearize(m, m.arg_of(t, 0), k, out);
        linearize(m, m.arg_of(t, 1), n == "+" ? k : -k, out);
        return;
      }
      if (f.arity == 1 && n == "-") {
        linearize(m, m.arg_of(t, 0), -k, out);
        return;
      }
      if (f.arity == 2 && n == "*") {
        Cell l = deref(m.arg_of(t, 0)), r = deref(m.arg_of(t, 1));
        if (tag_of(l) == TAG_INT) {
          linearize(m, r, k * int_of(l), out);
          return;
        }
        if (tag_of(r) == TAG_INT) {
          linearize(m, l, k * int_of(r), out);
          return;
        }
      }
      if (m.is_ground(t)) {
        Number v = m.eval(t);
        if (!v.is_int) m.type_error("integer", m.new_float(v.f));
        out.c0 += k * v.i;
        return;
      }
      break;
    }
    default: break;
  }
  if (tag_of(t) == TAG_FLT || tag_of(t) == TAG_ATM) m.type_error("integer", t);
  throw LimitExceeded("clpfd", "clpfd: strata supports constraints over bound or one-unknown linear terms; got " +
                                   m.format(t));
}

bool clp(Machine& m, Cell* a, int rel) {  // rel: 0 =, 1 \=, 2 <, 3 >, 4 =<, 5 >=
  Linear lin;
  linearize(m, a[0], 1, lin);
  linearize(m, a[1], -1, lin);
  std::erase_if(lin.terms, [](auto& t) { return t.second == 0; });
  if (lin.terms.empty()) {
    int64_t v = lin.c0;  // lhs - rhs
    switch (rel) {
      case 0: return v == 0;
      case 1: return v != 0;
      case 2: return v < 0;
      case 3: return v > 0;
      case 4: return v <= 0;
      default: return v >= 0;
    }
  }
  if (lin.terms.size() == 1 && rel == 0) {
    auto [v, c] = lin.terms[0];
    // c*v + c0 = 0
    if (lin.c0 % c != 0) return false;
    return m.unify(v, m.new_int(-lin.c0 / c));
  }
  std::string msg = "clpfd: strata solves only constraints with at most one unknown (an equation, or all bound); got ";
  throw LimitExceeded("clpfd", msg + m.format(a[0]) + " vs " + m.format(a[1]));
}
bool bi_fd_eq(Machine& m, Cell* a) { return clp(m, a, 0); }
bool bi_fd_ne(Machine& m, Cell* a) { return clp(m, a, 1); }
bool bi_fd_lt(Machine& m, Cell* a) { return clp(m, a, 2); }
bool bi_fd_gt(Machine& m, Cell* a) { return clp(m, a, 3); }
bool bi_fd_le(Machine& m, Cell* a) { return clp(m, a, 4); }
bool bi_fd_ge(Machine& m, Cell* a) { return clp(m, a, 5); }

// --- terms
bool bi_functor(Machine& m, Cell* a) {
  Cell t = deref(a[0]);
  if (tag_of(t) != TAG_REF) {
    if (tag_of(t) == TAG_STR || tag_of(t) == TAG_LST) {
      const Functor& f = m.functor_info(m.principal_functor(t));
      return m.unify(a[1], mk_atom(f.name)) && m.unify(a[2], mk_int(f.arity));
    }
    return m.unify(a[1], t) && m.unify(a[2], mk_int(0));
  }
  Cell name = deref(a[1]);
  int64_t n = get_int(m, a[2]);
  if (tag_of(name) == TAG_REF) m.instantiation_error();
  if (n < 0) m.domain_error("not_less_than_zero", mk_int(n));
  if (n == 0) {
    if (tag_of(name) == TAG_STR || tag_of(name) == TAG_LST) m.type_error("atomic", name);
    return m.unify(t, name);
  }
  if (tag_of(name) != TAG_ATM) {
    if (tag_of(name) == TAG_STR || tag_of(name) == TAG_LST) m.type_error("atomic", name);
    m.type_error("atom", name);
  }
  if (n > 255) m.representation_error("max_arity");
  std::vector<Cell> args(static_cast<size_t>(n));
  for (auto& x : args) x = m.new_var();
  return m.unify(t, m.make_struct(m.functor(atom_of(name), uint32_t(n)), args.data(), uint32_t(n)));
}

bool bi_arg(Machine& m, Cell* a) {
  Cell t = deref(a[1]);
  if (tag_of(t) == TAG_REF) m.instantiation_error();
  if (tag_of(t) != TAG_STR && tag_of(t) != TAG_LST) m.type_error("compound", t);
  int64_t n = get_int(m, a[0]);
  uint32_t ar = m.functor_info(m.principal_functor(t)).arity;
  if (n < 1 || n > ar) return false;
  return m.unify(a[2], m.arg_of(t, uint32_t(n - 1)));
}

bool bi_univ(Machine& m, Cell* a) {
  Cell t = deref(a[0]);
  if (tag_of(t) != TAG_REF) {
    std::vector<Cell> items;
    if (tag_of(t) == TAG_STR || tag_of(t) == TAG_LST) {
      const Functor& f = m.functor_info(m.principal_functor(t));
      items.push_back(mk_atom(f.name));
      for (uint32_t i = 0; i < f.arity; ++i) items.push_back(m.arg_of(t, i));
    } else {
      items.push_back(t);
    }
    return m.unify(a[1], m.make_list(items, nil()));
  }
  std::vector<Cell> items;
  Cell l = deref(a[1]);
  if (tag_of(l) == TAG_REF) m.instantiation_error();
  if (!m.list_to_vector(l, items)) m.type_error("list", l);
  if (items.empty()) m.domain_error("non_empty_list", nil());
  Cell h = deref(items[0]);
  if (items.size() == 1) return m.unify(t, h);
  if (tag_of(h) == TAG_REF) m.instantiation_error();
  if (tag_of(h) != TAG_ATM) m.type_error("atom", h);
  uint32_t n = uint32_t(items.size() - 1);
  if (n > 255) m.representation_error("max_arity");
  return m.unify(t, m.make_struct(m.functor(atom_of(h), n), items.data() + 1, n));
}

bool bi_copy_term(Machine& m, Cell* a) { return m.unify(a[1], m.copy_term(a[0])); }

bool bi_term_variables(Machine& m, Cell* a) {
  std::vector<Cell> vars;
  m.term_variables(a[0], vars);
  return m.unify(a[1], m.make_list(vars, nil()));
}

bool bi_numbervars(Machine& m, Cell* a) {
  int64_t n = get_int(m, a[1]);
  std::vector<Cell> vars;
  m.term_variables(a[0], vars);
  uint32_t f = m.functor(A_VAR_NAME, 1);
  for (Cell v : vars) {
    Cell arg = mk_int(n++);
    m.bind(ptr_of(v), m.make_struct(f, &arg, 1));
  }
  return m.unify(a[2], mk_int(n));
}

// --- atoms and text
Cell text_to_codes(Machine& m, const std::string& s, bool chars) {
  std::vector<Cell> items;
  for (size_t i = 0; i < s.size();) {
    unsigned char c = static_cast<unsigned char>(s[i]);
    int len = c >= 0xF0 ? 4 : c >= 0xE0 ? 3 : c >= 0xC0 ? 2 : 1;
    uint32_t cp = len == 1 ? c : len == 2 ? (c & 0x1F) : len == 3 ? (c & 0x0F) : (c & 0x07);
    for (int k = 1; k < len && i + k < s.size(); ++k) cp = (cp << 6) | (static_cast<unsigned char>(s[i + k]) & 0x3F);
    if (chars)
      items.push_back(m.atom_cell(s.substr(i, size_t(len))));
    else
      items.push_back(mk_int(cp));
    i += size_t(len);
  }
  return m.make_list(items, nil());
}

size_t utf8_length(const std::string& s) {
  size_t n = 0;
  for (unsigned char c : s)
    if ((c & 0xC0) != 0x80) ++n;
  return n;
}

// Parses text as a number the way atom_number/2 does; nullopt when it is not one.
std::optional<Cell> parse_number(Machine& m, const std::string& s) {
  if (s.empty()) return std::nullopt;
  try {
    OpTable ops;
    ReadClause rc = parse_term(s, "<number>", ops);
    const Ast& t = rc.term;
    if (t.kind == Ast::Kind::Int) return m.new_int(t.ival);
    if (t.kind == Ast::Kind::Float) return m.new_float(t.fval);
    if (t.kind == Ast::Kind::Compound && t.name == "-" && t.args.size() == 1) {
      if (t.args[0].kind == Ast::Kind::Int && s[0] == '-' && s.size() > 1 && std::isdigit(static_cast<unsigned char>(s[1])))
        return m.new_int(-t.args[0].ival);
      if (t.args[0].kind == Ast::Kind::Float && s[0] == '-') return m.new_float(-t.args[0].fval);
    }
    if (t.kind == Ast::Kind::Compound && t.name == "+" && t.args.size() == 1 && s[0] == '+') {
      if (t.args[0].kind == Ast::Kind::Int) return m.new_int(t.args[0].ival);
      if (t.args[0].kind == Ast::Kind::Float) return m.new_float(t.args[0].fval);
    }
  } catch (ParseError&) {
  }
  return std::nullopt;
}

// Text of a code or char list ([] is the empty list here, not the atom '[]').
std::string list_text(Machine& m, Cell l) {
  l = deref(l);
  if (tag_of(l) == TAG_ATM && atom_of(l) == A_NIL) return "";
  if (tag_of(l) != TAG_LST && tag_of(l) != TAG_REF) m.type_error("list", l);
  return m.text_of(l);
}
[[noreturn]] void syntax_error(Machine& m, const char* what) {
  Cell f[1] = {m.atom_cell(what)};
  Cell e[2] = {m.make_struct(m.functor("syntax_error", 1), f, 1), m.new_var()};
  m.throw_term(m.make_struct(m.functor(A_ERROR, 2), e, 2));
}
bool bi_atom_codes(Machine& m, Cell* a) {
  Cell t = deref(a[0]);
  if (tag_of(t) != TAG_REF) return m.unify(a[1], text_to_codes(m, m.text_of(t), false));
  return m.unify(t, m.atom_cell(list_text(m, a[1])));
}
bool bi_atom_chars(Machine& m, Cell* a) {
  Cell t = deref(a[0]);
  if (tag_of(t) != TAG_REF) return m.unify(a[1], text_to_codes(m, m.text_of(t), true));
  return m.unify(t, m.atom_cell(list_text(m, a[1])));
}
bool bi_char_code(Machine& m, Cell* a) {
  Cell c = deref(a[0]);
  if (tag_of(c) == TAG_ATM) {
    Cell codes = text_to_codes(m, m.syms.name(atom_of(c)), false);
    std::vector<Cell> v;
    m.list_to_vector(codes, v);
    if (v.size() != 1) m.type_error("character", c);
    return m.unify(a[1], v[0]);
  }
  if (tag_of(c) != TAG_REF) m.type_error("character", c);
  int64_t code = get_int(m, a[1]);
  Cell lst = m.make_list({mk_int(code)}, nil());
  return m.unify(c, m.atom_cell(m.text_of(lst)));
}
bool bi_atom_length(Machine& m, Cell* a) {
  Cell t = deref(a[0]);
  if (tag_of(t) == TAG_REF) m.instantiation_error();
  if (tag_of(t) == TAG_STR || tag_of(t) == TAG_LST) m.type_error("atom", t);
  Cell l = deref(a[1]);
  if (tag_of(l) != TAG_REF && tag_of(l) != TAG_INT) m.type_error("integer", l);
  return m.unify(l, mk_int(int64_t(utf8_length(m.text_of(t)))));
}
bool bi_atom_number(Machine& m, Cell* a) {
  Cell t = deref(a[0]);
  if (tag_of(t) == TAG_REF) {
    Cell n = deref(a[1]);
    if (tag_of(n) == TAG_REF) m.instantiation_error();
    if (tag_of(n) != TAG_INT && tag_of(n) != TAG_FLT) m.type_error("number", n);
    return m.unify(t, m.atom_cell(m.text_of(n)));
  }
  if (tag_of(t) != TAG_ATM) m.type_error("atom", t);
  auto n = parse_number(m, m.syms.name(atom_of(t)));
  return n && m.unify(a[1], *n);
}
bool bi_number_codes(Machine& m, Cell* a) {
  Cell t = deref(a[0]);
  Cell l = deref(a[1]);
  if (tag_of(l) != TAG_REF && m.is_ground(l)) {
    auto n = parse_number(m, list_text(m, l));
    if (!n) syntax_error(m, "illegal_number");
    return m.unify(t, *n);
  }
  if (tag_of(t) == TAG_REF) m.instantiation_error();
  return m.unify(l, text_to_codes(m, m.text_of(t), false));
}
bool bi_number_chars(Machine& m, Cell* a) {
  Cell t = deref(a[0]);
  Cell l = deref(a[1]);
  if (tag_of(l) != TAG_REF && m.is_ground(l)) {
    auto n = parse_number(m, list_text(m, l));
    if (!n) syntax_error(m, "illegal_number");
    return m.unify(t, *n);
  }
  if (tag_of(t) == TAG_REF) m.instantiation_error();
  return m.unify(l, text_to_codes(m, m.text_of(t), true));
}
bool bi_atom_concat3(Machine& m, Cell* a) {
  // deterministic mode only (both first arguments bound); the library handles the rest
  return m.unify(a[2], m.atom_cell(m.text_of(a[0]) + m.text_of(a[1])));
}
// '$atom_splits'(Atom, Pairs): every Before-After split of Atom.
bool bi_atom_splits(Machine& m, Cell* a) {
  std::string s = m.text_of(a[0]);
  std::vector<Cell> items;
  uint32_t f = m.functor(A_MINUS, 2);
  for (size_t i = 0; i <= s.size(); ++i) {
    if (i < s.size() && (static_cast<unsigned char>(s[i]) & 0xC0) == 0x80) continue;
    Cell pr[2] = {m.atom_cell(s.substr(0, i)), m.atom_cell(s.substr(i))};
    items.push_back(m.make_struct(f, pr, 2));
  }
  return m.unify(a[1], m.make_list(items, nil()));
}
// '$sub_atoms'(Atom, Sub, List): every s(B,L,A,Sub) of Atom (Sub given: only its occurrences).
bool bi_sub_atoms(Machine& m, Cell* a) {
  std::string s = m.text_of(a[0]);
  Cell subc = deref(a[1]);
  std::vector<size_t> starts;  // byte offsets of characters
  for (size_t i = 0; i < s.size(); ++i)
    if ((static_cast<unsigned char>(s[i]) & 0xC0) != 0x80) starts.push_back(i);
  starts.push_back(s.size());
  size_t n = starts.size() - 1;
  std::vector<Cell> items;
  uint32_t f = m.functor("s", 4);
  auto add = [&](size_t b, size_t l) {
    Cell args[4] = {mk_int(int64_t(b)), mk_int(int64_t(l)), mk_int(int64_t(n - b - l)),
                    m.atom_cell(s.substr(starts[b], starts[b + l] - starts[b]))};
    items.push_back(m.make_struct(f, args, 4));
  };
  if (tag_of(subc) != TAG_REF) {
    std::string sub = m.text_of(subc);
    size_t sl = utf8_length(sub);
    for (size_t b = 0; b + sl <= n; ++b)
      if (s.compare(starts[b], starts[b + sl] - starts[b], sub) == 0) add(b, sl);
  } else {
    if (n > 2000) throw LimitExceeded("memory", "sub_atom/5 enumeration over an atom of more than 2000 characters");
    for (size_t b = 0; b <= n; ++b)
      for (size_t l = 0; b + l <= n; ++l) add(b, l);
  }
  return m.unify(a[2], m.make_list(items, nil()));
}
bool bi_upcase(Machine& m, Cell* a) {
  std::string s = m.text_of(a[0]);
  for (auto& c : s) c = char(std::toupper(static_cast<unsigned char>(c)));
  return m.unify(a[1], m.atom_cell(s));
}
bool bi_downcase(Machine& m, Cell* a) {
  std::string s = m.text_of(a[0]);
  for (auto& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return m.unify(a[1], m.atom_cell(s));
}
bool bi_atomic_list_concat3(Machine& m, Cell* a) {
  std::string sep = m.text_of(a[1]);
  std::vector<Cell> items;
  Cell l = deref(a[0]);
  bool ground_list = m.list_to_vector(l, items) && std::all_of(items.begin(), items.end(), [&](Cell x) {
                       return tag_of(deref(x)) != TAG_REF;
                     });
  if (ground_list) {
    std::string out;
    for (size_t i = 0; i < items.size(); ++i) {
      if (i) out += sep;
      out += m.text_of(items[i]);
    }
    return m.unify(a[2], m.atom_cell(out));
  }
  // split mode
  if (sep.empty()) m.domain_error("non_empty_atom", a[1]);
  std::string full = m.text_of(a[2]);
  std::vector<Cell> parts;
  size_t pos = 0;
  for (;;) {
    size_t k = full.find(sep, pos);
    if (k == std::string::npos) {
      parts.push_back(m.atom_cell(full.substr(pos)));
      break;
    }
    parts.push_back(m.atom_cell(full.substr(pos, k - pos)));
    pos = k + sep.size();
  }
  return m.unify(l, m.make_list(parts, nil()));
}
bool bi_atomic_list_concat2(Machine& m, Cell* a) {
  std::vector<Cell> items;
  if (!m.list_to_vector(a[0], items)) m.instantiation_error();
  std::string out;
  for (Cell x : items) out += m.text_of(x);
  return m.unify(a[1], m.atom_cell(out));
}
bool bi_term_to_atom(Machine& m, Cell* a) {
  Cell t = deref(a[0]);
  if (tag_of(t) != TAG_REF) return m.unify(a[1], m.atom_cell(m.format(t, true)));
  std::string text = m.text_of(a[1]);
  ReadClause rc;
  try {
    rc = parse_term(text, "<term_to_atom>", m.ops);
  } catch (ParseError& e) {
    Cell args[1] = {m.atom_cell(e.message())};
    m.throw_term(m.make_struct(m.functor("syntax_error", 1), args, 1));
  }
  std::unordered_map<std::string, Cell> vars;
  return m.unify(t, m.from_ast(rc.term, vars));
}
bool char_type_check(Machine& m, uint32_t code, Cell type) {
  type = deref(type);
  auto is = [](uint32_t c, int (*f)(int)) { return c < 128 && f(int(c)); };
  std::string n = tag_of(type) == TAG_ATM ? m.syms.name(atom_of(type)) : "";
  if (n == "alpha") return is(code, std::isalnum) || code == '_';
  if (n == "alnum") return is(code, std::isalnum);
  if (n == "digit") return is(code, std::isdigit);
  if (n == "space" || n == "white") return is(code, std::isspace);
  if (n == "upper") return is(code, std::isupper);
  if (n == "lower") return is(code, std::islower);
  if (n == "punct") return is(code, std::ispunct);
  if (n == "graph") return is(code, std::isgraph);
  if (n == "csym") return is(code, std::isalnum) || code == '_';
  if (n == "csymf") return is(code, std::isalpha) || code == '_';
  if (n == "end_of_line") return code == '\n' || code == '\r';
  if (n == "ascii") return code < 128;
  if (tag_of(type) == TAG_STR) {
    const Functor& f = m.functor_info(fun_of(*ptr_of(type)));
    const std::string& fn = m.syms.name(f.name);
    Cell arg = m.arg_of(type, 0);
    if (fn == "digit" && is(code, std::isdigit)) return m.unify(arg, mk_int(int64_t(code - '0')));
    if (fn == "to_lower") return m.unify(arg, mk_int(code < 128 ? std::tolower(int(code)) : int64_t(code)));
    if (fn == "to_upper") return m.unify(arg, mk_int(code < 128 ? std::toupper(int(code)) : int64_t(code)));
    if (fn == "upper" && is(code, std::isupper)) return m.unify(arg, mk_int(std::tolower(int(code))));
    if (fn == "lower" && is(code, std::islower)) return m.unify(arg, mk_int(std::toupper(int(code))));
    return false;
  }
  if (tag_of(type) == TAG_REF) m.instantiation_error();
  m.domain_error("char_type", type);
}
bool bi_char_type(Machine& m, Cell* a) {
  Cell c = deref(a[0]);
  if (tag_of(c) == TAG_REF) m.instantiation_error();
  std::string s = m.text_of(c);
  Cell codes = text_to_codes(m, s, false);
  std::vector<Cell> v;
  m.list_to_vector(codes, v);
  if (v.size() != 1) m.type_error("character", c);
  return char_type_check(m, uint32_t(int_of(v[0])), a[1]);
}
bool bi_code_type(Machine& m, Cell* a) {
  Cell c = deref(a[0]);
  if (tag_of(c) == TAG_ATM) return bi_char_type(m, a);
  return char_type_check(m, uint32_t(get_int(m, c)), a[1]);
}

// --- lists
// The cells of list `l`: how many, and the tail after them (not a list cell).
Cell list_skeleton(Cell l, int64_t& n) {
  l = deref(l);
  n = 0;
  while (tag_of(l) == TAG_LST) {
    ++n;
    l = deref(ptr_of(l)[1]);
  }
  return l;
}

bool bi_length(Machine& m, Cell* a) {
  // proper list, or partial list with a bound length; the library enumerates otherwise
  int64_t n = 0;
  Cell l = list_skeleton(a[0], n);
  if (tag_of(l) == TAG_ATM && atom_of(l) == A_NIL) return m.unify(a[1], mk_int(n));
  if (tag_of(l) != TAG_REF) return false;
  Cell len = deref(a[1]);
  if (tag_of(len) == TAG_REF) return false;  // handled by the library wrapper
  if (tag_of(len) != TAG_INT) m.type_error("integer", len);
  int64_t want = int_of(len);
  if (want < 0) m.domain_error("not_less_than_zero", len);
  if (want < n) return false;
  m.need_heap(size_t(want - n) * 3);  // a variable and a list cell per item
  std::vector<Cell> items(size_t(want - n));
  for (auto& x : items) x = m.new_var();
  return m.unify(l, m.make_list(items, nil()));
}

// '$list_skel'(L, K, T): L is K list cells ending in T (not a list cell).
bool bi_list_skel(Machine& m, Cell* a) {
  int64_t n = 0;
  Cell l = list_skeleton(a[0], n);
  return m.unify(a[1], mk_int(n)) && m.unify(a[2], l);
}

bool sort_impl(Machine& m, Cell* a, bool dedup, int key, bool desc) {
  std::vector<Cell> items;
  Cell l = deref(a[0]);
  if (!m.list_to_vector(l, items)) {
    if (tag_of(l) == TAG_REF) m.instantiation_error();
    Cell t = l;
    while (tag_of(t) == TAG_LST) t = deref(ptr_of(t)[1]);
    if (tag_of(t) == TAG_REF) m.instantiation_error();
    m.type_error("list", l);
  }
  auto keyof = [&](Cell c) -> Cell {
    if (key == 0) return c;
    Cell d = deref(c);
    if (tag_of(d) == TAG_REF) m.instantiation_error();
    if (tag_of(d) != TAG_STR && tag_of(d) != TAG_LST) m.type_error("compound", d);
    uint32_t ar = m.functor_info(m.principal_functor(d)).arity;
    if (uint32_t(key) > ar) m.type_error("compound", d);
    return m.arg_of(d, uint32_t(key - 1));
  };
  for (Cell x : items) keyof(x);
  std::stable_sort(items.begin(), items.end(), [&](Cell x, Cell y) {
    int c = m.compare(keyof(x), keyof(y));
    return desc ? c > 0 : c < 0;
  });
  if (dedup) {
    std::vector<Cell> out;
    for (Cell x : items)
      if (out.empty() || m.compare(keyof(out.back()), keyof(x)) != 0) out.push_back(x);
    items.swap(out);
  }
  return m.unify(a[1], m.make_list(items, nil()));
}
bool bi_msort(Machine& m, Cell* a) { return sort_impl(m, a, false, 0, false); }
bool bi_sort2(Machine& m, Cell* a) { return sort_impl(m, a, true, 0, false); }
bool bi_keysort(Machine& m, Cell* a) {
  std::vector<Cell> items;
  if (!m.list_to_vector(a[0], items)) m.instantiation_error();
  for (Cell x : items) {
    Cell d = deref(x);
    if (tag_of(d) == TAG_REF) m.instantiation_error();
    if (tag_of(d) != TAG_STR || m.functor_info(fun_of(*ptr_of(d))).name != A_MINUS ||
        m.functor_info(fun_of(*ptr_of(d))).arity != 2)
      m.type_error("pair", d);
  }
  return sort_impl(m, a, false, 1, false);
}
bool bi_sort4(Machine& m, Cell* a) {
  int64_t key = get_int(m, a[0]);
  uint32_t ord = get_atom(m, a[1]);
  const std::string& o = m.syms.name(ord);
  Cell args[2] = {a[2], a[3]};
  if (o == "@<") return sort_impl(m, args, true, int(key), false);
  if (o == "@=<") return sort_impl(m, args, false, int(key), false);
  if (o == "@>") return sort_impl(m, args, true, int(key), true);
  if (o == "@>=") return sort_impl(m, args, false, int(key), true);
  m.domain_error("order", a[1]);
}
bool bi_memberchk(Machine& m, Cell* a) {
  Cell l = deref(a[1]);
  while (tag_of(l) == TAG_LST) {
    if (try_unify(m, a[0], ptr_of(l)[0])) return true;
    l = deref(ptr_of(l)[1]);
  }
  if (tag_of(l) == TAG_REF) {  // partial list: extend it, as member/2 would
    Cell tail = m.new_var();
    return m.unify(l, m.make_cons(a[0], tail));
  }
  return false;
}
bool bi_numlist(Machine& m, Cell* a) {
  int64_t lo = get_int(m, a[0]), hi = get_int(m, a[1]);
  if (hi < lo) return false;
  if (uint64_t(hi - lo) > (uint64_t(1) << 40)) m.memory_exceeded();
  Cell tail = nil();
  for (int64_t i = hi; i >= lo; --i) tail = m.make_cons(mk_int(i), tail);
  return m.unify(a[2], tail);
}
bool bi_sum_list(Machine& m, Cell* a) {
  std::vector<Cell> items;
  if (!m.list_to_vector(a[0], items)) m.instantiation_error();
  Number s{true, 0, 0};
  for (Cell x : items) {
    Number v = m.eval(x);
    if (s.is_int && v.is_int) {
      if (__builtin_add_overflow(s.i, v.i, &s.i) || !fits_int(s.i)) m.evaluation_error("int_overflow");
    } else {
      s = Number{false, 0, s.as_double() + v.as_double()};
    }
  }
  return m.unify(a[1], m.number_cell(s));
}
// '$bagof_split'(Pairs, Key, Items, Rest): the Items of the pairs whose key is a variant of the
// first pair's key (their keys unified with Key), and the other pairs.
bool bi_bagof_split(Machine& m, Cell* a) {
  std::vector<Cell> pairs;
  if (!m.list_to_vector(a[0], pairs) || pairs.empty()) return false;
  Cell first_key = m.arg_of(deref(pairs[0]), 0);
  std::string k0 = m.variant_key(first_key);
  std::vector<Cell> keys, items, rest;
  for (Cell p : pairs) {
    Cell d = deref(p);
    Cell k = m.arg_of(d, 0);
    if (m.variant_key(k) == k0) {
      keys.push_back(k);
      items.push_back(m.arg_of(d, 1));
    } else {
      rest.push_back(p);
    }
  }
  for (Cell k : keys)
    if (!m.unify(a[1], k)) return false;
  return m.unify(a[2], m.make_list(items, nil())) && m.unify(a[3], m.make_list(rest, nil()));
}
// '$free_vars'(Template^...^Goal, Goal1, Witness): strips ^ and computes the free variables.
bool bi_free_vars(Machine& m, Cell* a) {
  Cell t = deref(a[0]);  // '-'(Template, Goal)
  Cell templ = m.arg_of(t, 0);
  Cell g = deref(m.arg_of(t, 1));
  std::vector<Cell> bound;
  m.term_variables(templ, bound);
  uint32_t caret = m.functor(A_CARET, 2);
  while (tag_of(g) == TAG_STR && fun_of(*ptr_of(g)) == caret) {
    m.term_variables(m.arg_of(g, 0), bound);
    g = deref(m.arg_of(g, 1));
  }
  std::vector<Cell> gv, free;
  m.term_variables(g, gv);
  for (Cell v : gv)
    if (std::find(bound.begin(), bound.end(), v) == bound.end()) free.push_back(v);
  Cell w = free.empty() ? nil() : m.make_struct(m.functor("$w", uint32_t(free.size())), free.data(), uint32_t(free.size()));
  return m.unify(a[1], g) && m.unify(a[2], w);
}

// --- database
Cell clause_head(Machine& m, Cell c) {
  c = deref(c);
  if (tag_of(c) == TAG_STR && fun_of(*ptr_of(c)) == m.functor(A_NECK, 2)) return deref(m.arg_of(c, 0));
  return c;
}
Pred* db_pred(Machine& m, Cell head, bool create) {
  head = deref(head);
  if (tag_of(head) == TAG_REF) m.instantiation_error();
  if (!is_callable_tag(head)) m.type_error("callable", head);
  uint32_t f = m.principal_functor(head);
  Pred* p = create ? m.pred(f) : m.lookup_pred(f);
  if (p && p->kind != PredKind::User) {
    const Functor& fi = m.functor_info(f);
    m.permission_error("modify", "static_procedure", m.pred_indicator(fi.name, fi.arity));
  }
  return p;
}
bool assert_impl(Machine& m, Cell* a, bool at_end) {
  Pred* p = db_pred(m, clause_head(m, a[0]), true);
  if (!p->defined) p->dynamic = true;
  p->library = false;
  m.add_clause_term(a[0], at_end, nullptr);
  return true;
}
bool bi_assertz(Machine& m, Cell* a) { return assert_impl(m, a, true); }
bool bi_asserta(Machine& m, Cell* a) { return assert_impl(m, a, false); }
// '$clause_refs'(Head, Refs): references to the live clauses that may match Head.
bool bi_clause_refs(Machine& m, Cell* a) {
  Pred* p = db_pred(m, a[0], false);
  std::vector<Cell> refs;
  if (p) {
    for (Clause* c : *p->clauses)
      if (c->died == UINT64_MAX) refs.push_back(mk_int(int64_t(reinterpret_cast<uintptr_t>(c) >> 3)));
  }
  return m.unify(a[1], m.make_list(refs, nil()));
}
Clause* ref_clause(Machine& m, Cell r) {
  return reinterpret_cast<Clause*>(uintptr_t(get_int(m, r)) << 3);
}
// '$clause_term'(Ref, Head, Body)
bool bi_clause_term(Machine& m, Cell* a) {
  Clause* c = ref_clause(m, a[0]);
  if (c->died != UINT64_MAX && c->died <= m.generation) { /* still visible under the logical view */ }
  std::vector<Cell> frame(c->stored_nvars, 0);
  Cell t = m.instantiate(c->stored_term, frame.data());
  Cell h = t, b = mk_atom(A_TRUE);
  if (tag_of(t) == TAG_STR && fun_of(*ptr_of(t)) == m.functor(A_NECK, 2)) {
    h = m.arg_of(t, 0);
    b = m.arg_of(t, 1);
  }
  return m.unify(a[1], h) && m.unify(a[2], b);
}
bool bi_erase(Machine& m, Cell* a) {
  Clause* c = ref_clause(m, a[0]);
  if (c->died != UINT64_MAX) return false;
  m.retract_clause(c);
  return true;
}
bool bi_retractall(Machine& m, Cell* a) {
  Cell head = deref(a[0]);
  Pred* p = db_pred(m, head, true);
  if (!p->defined) {
    p->dynamic = true;
    p->defined = true;
    return true;
  }
  std::vector<Clause*> victims;
  for (Clause* c : *p->clauses) {
    if (c->died != UINT64_MAX) continue;
    Probe pr(m);
    std::vector<Cell> frame(c->stored_nvars, 0);
    Cell t = m.instantiate(c->stored_term, frame.data());
    bool match = m.unify(head, clause_head(m, t));
    pr.undo();
    if (match) victims.push_back(c);
  }
  for (Clause* c : victims) m.retract_clause(c);
  return true;
}
bool bi_abolish(Machine& m, Cell* a) {
  Cell pi = deref(a[0]);
  if (tag_of(pi) != TAG_STR || fun_of(*ptr_of(pi)) != m.functor(A_SLASH, 2)) m.type_error("predicate_indicator", pi);
  uint32_t name = get_atom(m, m.arg_of(pi, 0));
  int64_t ar = get_int(m, m.arg_of(pi, 1));
  Pred* p = m.lookup_pred(m.functor(name, uint32_t(ar)));
  if (!p) return true;
  if (p->kind != PredKind::User) m.permission_error("modify", "static_procedure", pi);
  for (Clause* c : *p->clauses) m.retract_clause(c);
  return true;
}
bool declare(Machine& m, Cell spec, void (*fn)(Machine&, Pred*)) {
  spec = deref(spec);
  if (tag_of(spec) == TAG_REF) m.instantiation_error();
  if (tag_of(spec) == TAG_LST) {
    std::vector<Cell> items;
    if (!m.list_to_vector(spec, items)) m.type_error("list", spec);
    for (Cell x : items) declare(m, x, fn);
    return true;
  }
  if (tag_of(spec) == TAG_STR) {
    const Functor& f = m.functor_info(fun_of(*ptr_of(spec)));
    if (f.arity == 2 && f.name == A_COMMA) {
      declare(m, m.arg_of(spec, 0), fn);
      return declare(m, m.arg_of(spec, 1), fn);
    }
    if (f.arity == 2 && f.name == A_SLASH) {
      uint32_t name = get_atom(m, m.arg_of(spec, 0));
      int64_t ar = get_int(m, m.arg_of(spec, 1));
      if (ar < 0 || ar > 255) m.domain_error("arity", m.arg_of(spec, 1));
      Pred* p = m.pred(m.functor(name, uint32_t(ar)));
      if (p->kind != PredKind::User) m.permission_error("modify", "static_procedure", spec);
      fn(m, p);
      return true;
    }
    if (f.arity == 2 && m.syms.name(f.name) == "//") {  // DCG indicator name//N
      uint32_t name = get_atom(m, m.arg_of(spec, 0));
      int64_t ar = get_int(m, m.arg_of(spec, 1)) + 2;
      fn(m, m.pred(m.functor(name, uint32_t(ar))));
      return true;
    }
    if (m.syms.name(f.name) == "as" && f.arity == 2) return declare(m, m.arg_of(spec, 0), fn);
    // a mode-directed table spec such as p(_,min) is not supported
    if (fn != nullptr) m.domain_error("predicate_indicator", spec);
  }
  m.type_error("predicate_indicator", spec);
}
bool bi_dynamic(Machine& m, Cell* a) {
  return declare(m, a[0], [](Machine&, Pred* p) {
    if (p->library) {
      p->clauses = std::make_unique<std::vector<Clause*>>();
      p->library = false;
    }
    p->dynamic = true;
    p->defined = true;
  });
}
bool bi_discontiguous(Machine& m, Cell* a) {
  return declare(m, a[0], [](Machine&, Pred* p) { p->defined = true; });
}
bool bi_table(Machine& m, Cell* a) {
  return declare(m, a[0], [](Machine&, Pred* p) {
    p->tabled = true;
    p->defined = true;
  });
}
bool bi_abolish_all_tables(Machine& m, Cell*) {
  m.clear_tables();
  return true;
}

// '$remember'(T): true the first time a variant of T is seen by this engine, false after.
bool bi_remember(Machine& m, Cell* a) { return m.remembered.insert(m.variant_key(a[0])).second; }

// '$is_defined'(Goal): Goal's predicate is a builtin, a library predicate or has been defined.
bool bi_is_defined(Machine& m, Cell* a) {
  Cell h = deref(a[0]);
  if (!is_callable_tag(h)) return false;
  Pred* p = m.lookup_pred(m.principal_functor(h));
  return p && (p->kind != PredKind::User || p->defined || !p->clauses->empty());
}

// --- output
void out(Machine& m, const std::string& s) {
  if (m.out) *m.out << s;
}
bool bi_write(Machine& m, Cell* a) {
  out(m, m.format(a[0], false));
  return true;
}
bool bi_print(Machine& m, Cell* a) {
  out(m, m.format(a[0], true));
  return true;
}
bool bi_write_canonical(Machine& m, Cell* a) {
  out(m, m.format(a[0], true, true));
  return true;
}
bool bi_nl(Machine& m, Cell*) {
  out(m, "\n");
  return true;
}
bool bi_write2(Machine& m, Cell* a) { return bi_write(m, a + 1); }
bool bi_writeq2(Machine& m, Cell* a) { return bi_print(m, a + 1); }
bool bi_nl1(Machine& m, Cell* a) { return bi_nl(m, a + 1); }
bool bi_tab(Machine& m, Cell* a) {
  Number n = m.eval(a[0]);
  if (!n.is_int) m.type_error("integer", m.new_float(n.f));
  out(m, std::string(size_t(std::max<int64_t>(0, n.i)), ' '));
  return true;
}
bool bi_write_term(Machine& m, Cell* a) {
  std::vector<Cell> opts;
  m.list_to_vector(a[1], opts);
  bool quoted = false, ignore_ops = false;
  for (Cell o : opts) {
    o = deref(o);
    if (tag_of(o) != TAG_STR) continue;
    const Functor& f = m.functor_info(fun_of(*ptr_of(o)));
    Cell v = deref(m.arg_of(o, 0));
    bool on = tag_of(v) == TAG_ATM && atom_of(v) == A_TRUE;
    if (m.syms.name(f.name) == "quoted") quoted = on;
    if (m.syms.name(f.name) == "ignore_ops") ignore_ops = on;
  }
  out(m, m.format(a[0], quoted, ignore_ops));
  return true;
}
bool bi_put_char(Machine& m, Cell* a) {
  out(m, m.syms.name(get_atom(m, a[0])));
  return true;
}

std::string format_impl(Machine& m, const std::string& f, Cell argl) {
  std::vector<Cell> args;
  Cell al = deref(argl);
  if (!m.list_to_vector(al, args)) args.push_back(al);
  size_t ai = 0;
  auto next = [&]() -> Cell {
    if (ai >= args.size()) {
      Cell e[1] = {m.atom_cell("not enough arguments")};
      m.throw_term(m.make_struct(m.functor("format", 1), e, 1));
    }
    return args[ai++];
  };
  std::string o;
  size_t line_start = 0;
  for (size_t i = 0; i < f.size(); ++i) {
    char c = f[i];
    if (c != '~') {
      o += c;
      if (c == '\n') line_start = o.size();
      continue;
    }
    if (++i >= f.size()) break;
    std::string num;
    while (i < f.size() && (std::isdigit(static_cast<unsigned char>(f[i])) || f[i] == '*')) {
      if (f[i] == '*')
        num = std::to_string(get_int(m, next()));
      else
        num += f[i];
      ++i;
    }
    if (i >= f.size()) break;
    char d = f[i];
    int n = num.empty() ? -1 : std::stoi(num);
    switch (d) {
      case 'w': o += m.format(next(), false); break;
      case 'p':
      case 'q': o += m.format(next(), true); break;
      case 'a': o += m.text_of(next()); break;
      case 'd': {
        Cell v = deref(next());
        if (tag_of(v) != TAG_INT) m.type_error("integer", v);
        std::string s = std::to_string(int_of(v));
        if (n > 0) {
          bool neg = s[0] == '-';
          std::string digits = neg ? s.substr(1) : s;
          while (digits.size() <= size_t(n)) digits = "0" + digits;
          digits.insert(digits.size() - size_t(n), ".");
          s = (neg ? "-" : "") + digits;
        }
        o += s;
        break;
      }
      case 'D': {
        Cell v = deref(next());
        if (tag_of(v) != TAG_INT) m.type_error("integer", v);
        std::string s = std::to_string(int_of(v)), r;
        int cnt = 0;
        for (size_t k = s.size(); k-- > 0;) {
          if (cnt && cnt % 3 == 0 && s[k] != '-') r = "," + r;
          r = s[k] + r;
          ++cnt;
        }
        o += r;
        break;
      }
      case 'f':
      case 'e':
      case 'g': {
        Number v = m.eval(next());
        char buf[512];
        std::string spec = "%." + std::to_string(n < 0 ? 6 : n) + d;
        std::snprintf(buf, sizeof buf, spec.c_str(), v.as_double());
        o += buf;
        break;
      }
      case 'n':
        for (int k = 0; k < std::max(1, n); ++k) o += '\n';
        line_start = o.size();
        break;
      case 'c': {
        int64_t code = get_int(m, next());
        Cell lst = m.make_list({mk_int(code)}, nil());
        std::string ch = m.text_of(lst);
        for (int k = 0; k < std::max(1, n); ++k) o += ch;
        break;
      }
      case 's': o += m.text_of(next()); break;
      case '~': o += '~'; break;
      case 'i': next(); break;
      case 'r': {
        int64_t v = get_int(m, next());
        int base = n < 2 ? 8 : n;
        std::string s;
        bool neg = v < 0;
        uint64_t u = neg ? uint64_t(-v) : uint64_t(v);
        do {
          int dgt = int(u % uint64_t(base));
          s = char(dgt < 10 ? '0' + dgt : 'a' + dgt - 10) + s;
          u /= uint64_t(base);
        } while (u);
        o += (neg ? "-" : "") + s;
        break;
      }
      case 't': break;  // column stops: fill characters are not supported; text is kept
      case '|':
      case '+': {
        size_t col = o.size() - line_start;
        size_t target = d == '+' ? col + size_t(n < 0 ? 8 : n) : size_t(n < 0 ? col : size_t(n));
        if (target > col) o += std::string(target - col, ' ');
        break;
      }
      default: {
        Cell e[1] = {m.atom_cell(std::string("unknown directive ~") + d)};
        m.throw_term(m.make_struct(m.functor("format", 1), e, 1));
      }
    }
  }
  return o;
}
bool bi_format1(Machine& m, Cell* a) {
  out(m, format_impl(m, m.text_of(a[0]), nil()));
  return true;
}
bool bi_format2(Machine& m, Cell* a) {
  out(m, format_impl(m, m.text_of(a[0]), a[1]));
  return true;
}
bool bi_format3(Machine& m, Cell* a) {
  Cell sink = deref(a[0]);
  std::string s = format_impl(m, m.text_of(a[1]), a[2]);
  if (tag_of(sink) == TAG_STR) {
    const Functor& f = m.functor_info(fun_of(*ptr_of(sink)));
    const std::string& n = m.syms.name(f.name);
    if (n == "atom") return m.unify(m.arg_of(sink, 0), m.atom_cell(s));
    if (n == "codes") return m.unify(m.arg_of(sink, 0), text_to_codes(m, s, false));
    if (n == "chars") return m.unify(m.arg_of(sink, 0), text_to_codes(m, s, true));
  }
  out(m, s);
  return true;
}

// --- globals, flags, misc
bool bi_nb_setval(Machine& m, Cell* a) {
  uint32_t k = get_atom(m, a[0]);
  auto arena = std::make_unique<Arena>();
  uint32_t nv = 0;
  Cell t = m.store(a[1], *arena, &nv);
  m.globals[k] = {std::move(arena), t};
  return true;
}
bool bi_nb_getval(Machine& m, Cell* a) {
  uint32_t k = get_atom(m, a[0]);
  auto it = m.globals.find(k);
  if (it == m.globals.end()) m.existence_error("variable", a[0]);
  std::vector<Cell> frame(1024, 0);
  return m.unify(a[1], m.instantiate(it->second.second, frame.data()));
}
bool bi_halt0(Machine&, Cell*) { throw HaltRequest(0); }
bool bi_halt1(Machine& m, Cell* a) { throw HaltRequest(int(get_int(m, a[0]))); }
bool bi_true_any(Machine&, Cell*) { return true; }
bool bi_op(Machine& m, Cell* a) {
  int64_t pri = get_int(m, a[0]);
  uint32_t type = get_atom(m, a[1]);
  static const std::pair<const char*, OpType> types[] = {{"xfx", OpType::xfx}, {"xfy", OpType::xfy},
                                                         {"yfx", OpType::yfx}, {"fy", OpType::fy},
                                                         {"fx", OpType::fx},   {"xf", OpType::xf},
                                                         {"yf", OpType::yf}};
  if (pri < 0 || pri > 1200) m.domain_error("operator_priority", a[0]);
  OpType t = OpType::xfx;
  bool found = false;
  for (auto& [n, ty] : types)
    if (m.syms.name(type) == n) {
      t = ty;
      found = true;
    }
  if (!found) m.domain_error("operator_specifier", a[1]);
  std::vector<Cell> names;
  Cell nl = deref(a[2]);
  if (tag_of(nl) == TAG_LST)
    m.list_to_vector(nl, names);
  else
    names.push_back(nl);
  for (Cell n : names) m.ops.add(int(pri), t, m.syms.name(get_atom(m, n)));
  return true;
}
bool bi_statistics(Machine& m, Cell* a) {
  std::string k = m.syms.name(get_atom(m, a[0]));
  if (k == "inferences") return m.unify(a[1], mk_int(int64_t(m.inferences)));
  if (k == "runtime" || k == "cputime" || k == "process_cputime" || k == "walltime" || k == "real_time") {
    int64_t ms = int64_t(double(std::clock()) * 1000.0 / CLOCKS_PER_SEC);
    if (k == "cputime") return m.unify(a[1], m.new_float(double(ms) / 1000.0));
    Cell pr[2] = {mk_int(ms), mk_int(0)};
    return m.unify(a[1], m.make_list({pr[0], pr[1]}, nil()));
  }
  m.domain_error("statistics_key", a[0]);
}
bool bi_use_module(Machine& m, Cell* a) {
  Cell spec = deref(a[0]);
  static const char* const known[] = {"lists", "apply", "clpfd", "aggregate", "between", "tabling", "pairs",
                                      "ordsets", "apply_macros", "dialect/sicstus", "readutil", "debug",
                                      "strings", "random", "occurs", "terms", "problog", "system", "yall",
                                      "dif", "solution_sequences", "sort", "error", "assoc", "listing"};
  if (tag_of(spec) == TAG_STR && m.syms.name(m.functor_info(fun_of(*ptr_of(spec))).name) == "library") {
    Cell lib = deref(m.arg_of(spec, 0));
    std::string n = tag_of(lib) == TAG_ATM ? m.syms.name(atom_of(lib)) : m.format(lib, false);
    for (const char* k : known)
      if (n == k) return true;
    m.existence_error("source_sink", spec);
  }
  m.existence_error("source_sink", spec);
}
bool bi_consult(Machine& m, Cell* a) {
  std::string path = m.text_of(a[0]);
  struct stat st;
  if (stat(path.c_str(), &st) != 0) {
    if (stat((path + ".pl").c_str(), &st) != 0) m.existence_error("source_sink", a[0]);
    path += ".pl";
  }
  std::string text;
  try {
    text = read_file(path, std::min(kMaxFileBytes, mb_bytes(m.opts.limits.max_memory_mb)));
  } catch (const IoError&) {
    m.permission_error("open", "source_sink", a[0]);
  }
  bool was = m.loading_user;
  m.loading_user = true;
  m.consult(text, path);
  m.loading_user = was;
  return true;
}
bool bi_tab2(Machine& m, Cell* a) { return bi_tab(m, a + 1); }
bool bi_current_op_list(Machine& m, Cell* a) {
  // '$op_list'(Name, Defs): [P-T, ...] for the operator Name
  std::string n = m.syms.name(get_atom(m, a[0]));
  std::vector<Cell> items;
  uint32_t f = m.functor(A_MINUS, 2);
  auto add = [&](OpTable::Def d, bool pre, bool post) {
    if (d.priority == 0) return;
    static const char* const names[] = {"xfx", "xfy", "yfx", "fy", "fx", "xf", "yf"};
    (void)pre;
    (void)post;
    Cell pr[2] = {mk_int(d.priority), m.atom_cell(names[int(d.type)])};
    items.push_back(m.make_struct(f, pr, 2));
  };
  add(m.ops.prefix(n), true, false);
  add(m.ops.infix(n), false, false);
  add(m.ops.postfix(n), false, true);
  return m.unify(a[1], m.make_list(items, nil()));
}

}  // namespace

Pred* Machine::make_control(std::string_view name, uint32_t arity, ControlId id) {
  Pred* p = pred(name, arity);
  p->kind = PredKind::Control;
  p->control = id;
  p->defined = true;
  return p;
}

void Machine::init_builtins() {
  make_control("$cut", 0, C_CUT);
  make_control("$cut_local", 0, C_CUT_LOCAL);
  make_control("$softcut", 0, C_SOFTCUT);
  make_control("true", 0, C_TRUE);
  make_control("otherwise", 0, C_TRUE);
  fail_pred_ = make_control("fail", 0, C_FAIL);
  make_control("false", 0, C_FAIL);
  call1_pred_ = make_control("call", 1, C_CALL);
  for (uint32_t n = 2; n <= 9; ++n) make_control("call", n, C_CALL);
  make_control("findall", 3, C_FINDALL);
  make_control("findall", 4, C_FINDALL4);
  fa_collect_pred_ = make_control("$fa_collect", 2, C_FA_COLLECT);
  make_control("catch", 3, C_CATCH);
  catch_exit_pred_ = make_control("$catch_exit", 1, C_CATCH_EXIT);
  make_control("throw", 1, C_THROW);
  table_add_pred_ = make_control("$tbl_add", 2, C_TABLE_ADD);
  stop_pred_ = make_control("$stop", 0, C_STOP);
  make_control("between", 3, C_BETWEEN);

  fa_body_[0] = Goal{fa_collect_pred_, 2, tmpl_vars_};
  fa_body_[1] = Goal{fail_pred_, 0, nullptr};
  fa_body_[2] = proceed_goal_;
  catch_exit_body_[0] = Goal{catch_exit_pred_, 1, tmpl_vars_};
  catch_exit_body_[1] = proceed_goal_;
  table_body_[0] = Goal{table_add_pred_, 2, tmpl_vars_};
  table_body_[1] = proceed_goal_;
  nested_body_[0] = Goal{call1_pred_, 1, tmpl_vars_};
  nested_body_[1] = Goal{stop_pred_, 0, nullptr};
  nested_body_[2] = proceed_goal_;
  functor(A_DOT_LIST, 2);

  struct Def {
    const char* name;
    uint32_t arity;
    BuiltinFn fn;
  };
  static const Def defs[] = {
      {"var", 1, bi_var}, {"nonvar", 1, bi_nonvar}, {"atom", 1, bi_atom}, {"number", 1, bi_number},
      {"integer", 1, bi_integer}, {"float", 1, bi_float}, {"atomic", 1, bi_atomic}, {"compound", 1, bi_compound},
      {"callable", 1, bi_callable}, {"is_list", 1, bi_is_list}, {"ground", 1, bi_ground},
      {"=", 2, bi_unify}, {"\\=", 2, bi_not_unify}, {"==", 2, bi_eq}, {"\\==", 2, bi_neq}, {"@<", 2, bi_lt},
      {"@>", 2, bi_gt}, {"@=<", 2, bi_le}, {"@>=", 2, bi_ge}, {"compare", 3, bi_compare},
      {"unify_with_occurs_check", 2, bi_unify_oc},
      {"is", 2, bi_is}, {"=:=", 2, bi_ar_eq}, {"=\\=", 2, bi_ar_ne}, {"<", 2, bi_ar_lt}, {">", 2, bi_ar_gt},
      {"=<", 2, bi_ar_le}, {">=", 2, bi_ar_ge}, {"succ", 2, bi_succ}, {"plus", 3, bi_plus},
      {"#=", 2, bi_fd_eq}, {"#\\=", 2, bi_fd_ne}, {"#<", 2, bi_fd_lt}, {"#>", 2, bi_fd_gt}, {"#=<", 2, bi_fd_le},
      {"#>=", 2, bi_fd_ge},
      {"functor", 3, bi_functor}, {"$arg", 3, bi_arg}, {"=..", 2, bi_univ}, {"copy_term", 2, bi_copy_term},
      {"term_variables", 2, bi_term_variables}, {"numbervars", 3, bi_numbervars},
      {"atom_codes", 2, bi_atom_codes}, {"atom_chars", 2, bi_atom_chars}, {"char_code", 2, bi_char_code},
      {"atom_length", 2, bi_atom_length}, {"atom_number", 2, bi_atom_number},
      {"number_codes", 2, bi_number_codes}, {"number_chars", 2, bi_number_chars},
      {"$atom_concat", 3, bi_atom_concat3}, {"$atom_splits", 2, bi_atom_splits}, {"$sub_atoms", 3, bi_sub_atoms},
      {"upcase_atom", 2, bi_upcase}, {"downcase_atom", 2, bi_downcase},
      {"atomic_list_concat", 3, bi_atomic_list_concat3}, {"atomic_list_concat", 2, bi_atomic_list_concat2},
      {"term_to_atom", 2, bi_term_to_atom}, {"char_type", 2, bi_char_type}, {"code_type", 2, bi_code_type},
      {"$length", 2, bi_length}, {"$list_skel", 3, bi_list_skel}, {"msort", 2, bi_msort}, {"sort", 2, bi_sort2}, {"sort", 4, bi_sort4},
      {"keysort", 2, bi_keysort}, {"memberchk", 2, bi_memberchk}, {"numlist", 3, bi_numlist},
      {"sum_list", 2, bi_sum_list}, {"sumlist", 2, bi_sum_list}, {"$bagof_split", 4, bi_bagof_split},
      {"$free_vars", 3, bi_free_vars},
      {"assert", 1, bi_assertz}, {"assertz", 1, bi_assertz}, {"asserta", 1, bi_asserta},
      {"$clause_refs", 2, bi_clause_refs}, {"$clause_term", 3, bi_clause_term}, {"$erase", 1, bi_erase},
      {"retractall", 1, bi_retractall}, {"abolish", 1, bi_abolish}, {"dynamic", 1, bi_dynamic},
      {"discontiguous", 1, bi_discontiguous}, {"table", 1, bi_table},
      {"abolish_all_tables", 0, bi_abolish_all_tables},
      {"write", 1, bi_write}, {"print", 1, bi_print}, {"writeq", 1, bi_print},
      {"write_canonical", 1, bi_write_canonical}, {"write_term", 2, bi_write_term}, {"nl", 0, bi_nl},
      {"write", 2, bi_write2}, {"writeq", 2, bi_writeq2}, {"print", 2, bi_writeq2}, {"nl", 1, bi_nl1},
      {"tab", 1, bi_tab}, {"tab", 2, bi_tab2}, {"put_char", 1, bi_put_char}, {"format", 1, bi_format1},
      {"format", 2, bi_format2}, {"format", 3, bi_format3},
      {"nb_setval", 2, bi_nb_setval}, {"b_setval", 2, bi_nb_setval}, {"nb_getval", 2, bi_nb_getval},
      {"b_getval", 2, bi_nb_getval}, {"halt", 0, bi_halt0}, {"halt", 1, bi_halt1},
      {"garbage_collect", 0, bi_true_any}, {"set_prolog_flag", 2, bi_true_any}, {"style_check", 1, bi_true_any},
      {"op", 3, bi_op}, {"statistics", 2, bi_statistics}, {"use_module", 1, bi_use_module},
      {"use_module", 2, bi_use_module}, {"ensure_loaded", 1, bi_use_module}, {"consult", 1, bi_consult},
      {"$op_list", 2, bi_current_op_list}, {"$is_defined", 1, bi_is_defined}, {"$remember", 1, bi_remember}, {"license", 1, bi_true_any}, {"set_stream", 2, bi_true_any}};
  for (const Def& d : defs) {
    Pred* p = pred(d.name, d.arity);
    p->kind = PredKind::Builtin;
    p->fn = d.fn;
    p->defined = true;
  }
  // Builtins that SWI-Prolog has in libraries (lists, clpfd), not in the system: a user program
  // that defines them replaces ours, as SWI lets it (see add_clause_term). The others are system
  // predicates there too (checked with predicate_property(system:H, built_in) in SWI 9).
  for (const Def& d : std::initializer_list<Def>{{"numlist", 3, nullptr}, {"sum_list", 2, nullptr}, {"sumlist", 2, nullptr},
                                                 {"#=", 2, nullptr}, {"#\\=", 2, nullptr}, {"#<", 2, nullptr},
                                                 {"#>", 2, nullptr}, {"#=<", 2, nullptr}, {"#>=", 2, nullptr}})
    pred(d.name, d.arity)->library = true;
}

}  // namespace strata::logic
