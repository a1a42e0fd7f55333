// writer.cpp — terms as SWI-Prolog 9's print/1 and writeq/1 write them.
//
// The spacing rules follow SWI-Prolog's writer: a space is emitted between two tokens only where
// they would otherwise read back as one (two alphanumerics, two symbol characters, ...), after a
// prefix operator before '(' or '{', and between a prefix '-' and a digit or symbol character
// (so that -(1) is written `- 1`, not the number -1). Operator atoms that are operands of an
// operator are bracketed: `- (-)`, `a=(\+)`.
#include "strata/logic/writer.hpp"

#include <charconv>
#include <cmath>
#include <cstring>

#include "lexer.hpp"

namespace strata::logic {

namespace {

using namespace lex;

constexpr int64_t kEof = -1;
constexpr int64_t kPrefixSign = 0x00200000;  // lastc flag: '-' written as a prefix operator
constexpr int64_t kPrefixOp = 0x00400000;    // lastc flag: a prefix operator
constexpr int64_t kInfixOp = 0x00800000;     // lastc flag: an infix operator
constexpr int64_t kFlagMask = kPrefixSign | kPrefixOp | kInfixOp;

// Where a term is written: as the operand of an operator or elsewhere.
enum : int { kTop = 0, kOpArg = 1 };

bool is_punct(int64_t c) {
  return c == '(' || c == ')' || c == '[' || c == ']' || c == '{' || c == '}' || c == ',' || c == '|';
}

// The code point ending `s` (or -1).
int64_t last_cp(std::string_view s) {
  if (s.empty()) return kEof;
  size_t i = s.size() - 1;
  for (int k = 0; k < 3 && i > 0 && (static_cast<unsigned char>(s[i]) & 0xC0) == 0x80; ++k) --i;
  uint32_t cp;
  if (decode_utf8(s, i, cp) == static_cast<int>(s.size() - i)) return cp;
  return static_cast<unsigned char>(s.back());
}

int64_t first_cp(std::string_view s) {
  if (s.empty()) return kEof;
  uint32_t cp;
  return decode_utf8(s, 0, cp) > 0 ? cp : static_cast<unsigned char>(s[0]);
}

// Walks the code points of `s`; an invalid byte is reported as itself with `valid` false.
template <class F>
void for_each_cp(std::string_view s, F&& f) {
  for (size_t i = 0; i < s.size();) {
    uint32_t cp;
    int len = decode_utf8(s, i, cp);
    if (len == 0) {
      f(static_cast<uint32_t>(static_cast<unsigned char>(s[i])), false);
      ++i;
    } else {
      f(cp, true);
      i += static_cast<size_t>(len);
    }
  }
}

bool valid_utf8(std::string_view s) {
  bool ok = true;
  for_each_cp(s, [&](uint32_t, bool v) { ok = ok && v; });
  return ok;
}

// Whether writeq writes `a` without quotes.
bool atom_unquoted(std::string_view a) {
  if (a.empty() || !valid_utf8(a)) return false;
  bool wide = false;
  for_each_cp(a, [&](uint32_t c, bool) { wide = wide || c > 0xFF; });
  const uint32_t first = static_cast<uint32_t>(first_cp(a));
  bool all_cont = true, all_symbol = true;
  size_t count = 0;
  for_each_cp(a, [&](uint32_t c, bool) {
    if (count++ > 0 && !is_ident_cont(c)) all_cont = false;
    if (!is_symbol_char(c)) all_symbol = false;
  });
  if (is_atom_start(first)) return all_cont;
  if (is_symbol_char(first)) {
    if (a == ".") return false;                        // the end token
    if (a.size() >= 2 && a[0] == '/' && a[1] == '*') return false;  // a comment
    return all_symbol;
  }
  if (wide) return false;
  if (count == 1 && (char_class(first) & kSolo)) return true;
  return a == "[]" || a == "{}";
}

// Whether `a` is a variable name ('$VAR'('Foo') is written Foo).
bool is_var_name(std::string_view a) {
  if (a.empty() || !valid_utf8(a) || !is_var_start(static_cast<uint32_t>(first_cp(a)))) return false;
  bool ok = true;
  size_t k = 0;
  for_each_cp(a, [&](uint32_t c, bool) {
    if (k++ > 0 && !is_ident_cont(c)) ok = false;
  });
  return ok;
}

void append_hex(std::string& out, uint32_t v, int digits) {
  static const char* kHex = "0123456789ABCDEF";
  for (int k = digits - 1; k >= 0; --k) out += kHex[(v >> (4 * k)) & 0xF];
}

// `text` inside `quote`s, escaped as SWI-Prolog does.
void append_quoted(std::string& out, std::string_view text, char quote) {
  out += quote;
  for_each_cp(text, [&](uint32_t c, bool valid) {
    if (!valid) {  // not UTF-8: keep the byte visible and readable
      out += "\\x";
      append_hex(out, c, 2);
      out += '\\';
      return;
    }
    if (c != static_cast<unsigned char>(quote) && c != '\\' && !(char_class(c) & kEscape)) {
      append_utf8(out, c);
      return;
    }
    out += '\\';
    switch (c) {
      case 7: out += 'a'; break;
      case '\b': out += 'b'; break;
      case '\t': out += 't'; break;
      case '\n': out += 'n'; break;
      case 11: out += 'v'; break;
      case '\r': out += 'r'; break;
      case '\f': out += 'f'; break;
      case '\\': out += '\\'; break;
      default:
        if (c == static_cast<unsigned char>(quote)) {
          out += quote;
        } else if (c <= 0xFFFF) {
          out += 'u';
          append_hex(out, c, 4);
        } else {
          out += 'U';
          append_hex(out, c, 8);
        }
    }
  });
  out += quote;
}

// SWI-Prolog's float format: the shortest digits that read back to the same double, with the
// decimal point placed as its format_float() does (exponent beyond 15 integer digits or below 1e-4).
std::string format_float(double f) {
  if (std::isinf(f)) return f < 0 ? "-1.0Inf" : "1.0Inf";
  if (std::isnan(f)) {
    // SWI writes the NaN's mantissa as a number in [1,2) followed by NaN: 1.5NaN by default.
    uint64_t bits;
    std::memcpy(&bits, &f, sizeof bits);
    bits = (bits & ~(uint64_t{0x7FF} << 52)) | (uint64_t{0x3FF} << 52);
    double m;
    std::memcpy(&m, &bits, sizeof m);
    return format_float(m) + "NaN";
  }
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, std::fabs(f), std::chars_format::scientific);
  std::string_view sci(buf, static_cast<size_t>(res.ptr - buf));
  size_t e = sci.find('e');
  std::string digits;
  for (char c : sci.substr(0, e))
    if (c != '.') digits += c;
  int exp10 = 0;
  std::from_chars(sci.data() + e + 1 + (sci[e + 1] == '+' ? 1 : 0), sci.data() + sci.size(), exp10);
  const int decpt = exp10 + 1;
  const int len = static_cast<int>(digits.size());
  std::string o;
  if (std::signbit(f)) o += '-';
  if (decpt <= 0) {
    if (decpt <= -4) {
      o += digits[0];
      o += '.';
      o += len > 1 ? digits.substr(1) : std::string("0");
      o += 'e';
      o += std::to_string(decpt - 1);
    } else {
      o += "0.";
      o.append(static_cast<size_t>(-decpt), '0');
      o += digits;
    }
  } else if (len > decpt) {
    o += digits.substr(0, static_cast<size_t>(decpt));
    o += '.';
    o += digits.substr(static_cast<size_t>(decpt));
  } else if (decpt > 15) {
    o += digits[0];
    o += '.';
    o += len > 1 ? digits.substr(1) : std::string("0");
    o += "e+";
    o += std::to_string(decpt - 1);
  } else {
    o += digits;
    o.append(static_cast<size_t>(decpt - len), '0');
    o += ".0";
  }
  return o;
}

class Writer {
 public:
  Writer(const OpTable* ops, const WriteOptions& opts) : ops_(ops), o_(opts) {}

  std::string take() { return std::move(out_); }

  void term(const Ast& t, int prec, int where) {
    if (o_.max_depth > 0 && depth_ + 1 > o_.max_depth) {
      open_token('.');
      put("...");
      return;
    }
    ++depth_;
    term2(t, prec, where);
    --depth_;
  }

  // Returns whether a space was emitted before the atom.
  bool atom(std::string_view a) {
    if (!o_.quoted || atom_unquoted(a)) return token(a);
    bool sp = open_token('\'');
    std::string q;
    append_quoted(q, a, '\'');
    put(q);
    return sp;
  }

 private:
  const OpTable* ops_;  // null: atoms only (format_atom)
  const WriteOptions& o_;
  std::string out_;
  int64_t lastc_ = kEof;
  int depth_ = 0;

  void put(std::string_view s) {
    if (s.empty()) return;
    out_ += s;
    lastc_ = last_cp(s);
  }
  void putc(char c) {
    out_ += c;
    lastc_ = static_cast<unsigned char>(c);
  }

  bool need_space(int64_t c) {
    if (lastc_ == kEof) return false;
    const bool digit = c >= '0' && c <= '9';
    const bool symbol = c >= 0 && is_symbol_char(static_cast<uint32_t>(c));
    if ((lastc_ & kPrefixSign) && (digit || symbol)) return true;
    if ((lastc_ & kPrefixOp) && (c == '(' || c == '{')) return true;
    if ((lastc_ & kInfixOp) && c == '(') return false;
    lastc_ &= ~kFlagMask;
    const uint32_t l = static_cast<uint32_t>(lastc_);
    return (is_ident_cont(l) && c >= 0 && is_ident_cont(static_cast<uint32_t>(c))) ||
           (is_symbol_char(l) && symbol) || (c == '(' && !is_punct(l)) || (c == '\'' && l >= '0' && l <= '9') ||
           ((c == '\'' || c == '"') && l == static_cast<uint32_t>(c));
  }

  bool open_token(int64_t c) {
    if (need_space(c)) {
      putc(' ');
      return true;
    }
    return false;
  }

  bool token(std::string_view s) {
    if (s.empty()) return false;
    bool sp = open_token(first_cp(s));
    put(s);
    return sp;
  }

  void open_brace() {
    open_token('(');
    putc('(');
  }

  bool is_op_atom(const std::string& a) const { return ops_ && ops_->is_op(a); }

  void term2(const Ast& t, int prec, int where) {
    switch (t.kind) {
      case Ast::Kind::Var:
        token(t.name.empty() ? std::string_view("_") : std::string_view(t.name));
        return;
      case Ast::Kind::Int:
        token(std::to_string(t.ival));
        return;
      case Ast::Kind::Float:
        token(format_float(t.fval));
        return;
      case Ast::Kind::String:
        if (o_.quoted) {
          std::string q;
          append_quoted(q, t.name, '"');
          put(q);
        } else {
          put(t.name);
        }
        return;
      case Ast::Kind::Atom:
        write_atom_term(t.name, where);
        return;
      case Ast::Kind::List:
        if (t.args.empty() && !t.tail) {
          write_atom_term("[]", where);
          return;
        }
        list(t);
        return;
      case Ast::Kind::Compound:
        compound(t, prec);
        return;
    }
  }

  void write_atom_term(const std::string& a, int where) {
    if (where == kOpArg && is_op_atom(a)) {
      open_brace();
      atom(a);
      putc(')');
    } else {
      atom(a);
    }
  }

  // Skips List nodes without elements ([ | T] is T); null for the end of the list.
  static const Ast* skip_empty(const Ast* t) {
    while (t && t->kind == Ast::Kind::List && t->args.empty()) t = t->tail.get();
    return t && t->is_nil() ? nullptr : t;
  }

  // [a,b|T], for List nodes and '[|]'/2 cells alike; iterative over the elements and tails.
  void list(const Ast& first) {
    const Ast* node = skip_empty(&first);
    if (!node || (node->kind != Ast::Kind::List && !node->is_compound("[|]", 2))) {  // not a list after all
      if (node)
        term(*node, 999, kTop);
      else
        atom("[]");
      return;
    }
    putc('[');
    size_t i = 0;
    const int saved = depth_;
    for (bool first_elem = true;; first_elem = false) {
      const Ast* head;
      const Ast* after = nullptr;  // what follows head when it ends its node (null: [])
      bool more = false;           // more elements follow in this List node
      if (node->kind == Ast::Kind::List) {
        head = &node->args[i];
        more = i + 1 < node->args.size();
        if (!more) after = skip_empty(node->tail.get());
      } else {
        head = &node->args[0];
        after = skip_empty(&node->args[1]);
      }
      if (!first_elem) putc(',');
      term(*head, 999, kTop);
      if (!more && !after) break;
      if (o_.max_depth > 0 && ++depth_ >= o_.max_depth) {
        put("|...");
        break;
      }
      if (more) {
        ++i;
      } else if (after->kind == Ast::Kind::List || after->is_compound("[|]", 2)) {
        node = after;
        i = 0;
      } else {
        putc('|');
        term(*after, 999, kTop);
        break;
      }
    }
    depth_ = saved;
    putc(']');
  }

  void compound(const Ast& t, int prec) {
    const std::string& f = t.name;
    const size_t arity = t.args.size();
    if (o_.numbervars && arity == 1 && f == "$VAR") {
      const Ast& a = t.args[0];
      if (a.kind == Ast::Kind::Int) {
        std::string n;
        if (a.ival < 0) {
          // (SWI-Prolog negates in 64 bits: INT64_MIN stays negative)
          n = "S_" + (a.ival == INT64_MIN ? std::to_string(a.ival) : std::to_string(-a.ival));
        } else {
          n = std::string(1, static_cast<char>('A' + a.ival % 26));
          if (a.ival / 26 > 0) n += std::to_string(a.ival / 26);
        }
        token(n);
        return;
      }
      if (a.kind == Ast::Kind::Atom && is_var_name(a.name)) {
        token(a.name);
        return;
      }
    }
    if (f == "{}" && arity == 1) {
      token("{");
      term(t.args[0], 1200, kTop);
      putc('}');
      return;
    }
    if (f == "[|]" && arity == 2) {
      list(t);
      return;
    }
    if (!o_.ignore_ops && ops_) {
      if (arity == 1) {
        if (OpTable::Def d = ops_->prefix(f); d.priority > 0) {
          const bool embrace = d.priority > prec;
          if (embrace) open_brace();
          atom(f);
          lastc_ |= kPrefixOp;
          if (f == "-") lastc_ |= kPrefixSign;
          term(t.args[0], d.type == OpType::fx ? d.priority - 1 : d.priority, kOpArg);
          if (embrace) putc(')');
          return;
        }
        if (OpTable::Def d = ops_->postfix(f); d.priority > 0) {
          const bool embrace = d.priority > prec;
          if (embrace) open_brace();
          term(t.args[0], d.type == OpType::xf ? d.priority - 1 : d.priority, kOpArg);
          atom(f);
          if (embrace) putc(')');
          return;
        }
      } else if (arity == 2) {
        if (OpTable::Def d = ops_->infix(f); d.priority > 0) {
          const bool embrace = d.priority > prec;
          if (embrace) open_brace();
          const int lp = d.type == OpType::yfx ? d.priority : d.priority - 1;
          const int rp = d.type == OpType::xfy ? d.priority : d.priority - 1;
          term(t.args[0], lp, kOpArg);
          if (f == ",") {
            putc(',');
          } else if (f == "|") {
            putc('|');
          } else if (f == ".") {
            token(".");
          } else if (atom(f)) {
            putc(' ');
          }
          lastc_ |= kInfixOp;
          term(t.args[1], rp, kOpArg);
          if (embrace) putc(')');
          return;
        }
      }
    }
    atom(f);
    putc('(');
    for (size_t k = 0; k < arity; ++k) {
      if (k > 0) putc(',');
      term(t.args[k], 999, kTop);
    }
    putc(')');
  }
};

}  // namespace

std::string format_term(const Ast& t, const OpTable& ops, const WriteOptions& opts) {
  Writer w(&ops, opts);
  w.term(t, 1200, kTop);
  return w.take();
}

std::string format_atom(const std::string& name, bool quoted) {
  WriteOptions opts;
  opts.quoted = quoted;
  Writer w(nullptr, opts);
  w.atom(name);
  return w.take();
}

}  // namespace strata::logic
