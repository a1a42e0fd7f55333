// parser.cpp — operator-precedence, recursive-descent Prolog reader.
//
// Recursion is bounded: every nested term goes through ParserState::parse(), which counts its
// depth against ParseOptions::max_depth, and every term carries its nesting depth so that
// left-nested operator chains (1+1+1+...) are bounded too. Lists are read iteratively into one
// flat node. The recursive functions keep their frames small (about 250 bytes per level; errors
// are built out of line), so that the default limit of 10000 needs under 3 MB of stack.
#include "strata/logic/parser.hpp"

#include <algorithm>
#include <unordered_map>
#include <utility>

#include "lexer.hpp"

namespace strata::logic {

namespace {

using lex::Tok;
using lex::Token;

enum Stop : unsigned {
  kStopComma = 1,  // ',' ends the term (arguments, list elements)
  kStopBar = 2,    // '|' ends the term (list elements)
};

// What parsing a term tells besides the term: its priority and its nesting depth.
struct Info {
  int prec = 0;
  int depth = 1;
};

// A token's position, for errors found after it was consumed.
struct Pos {
  size_t offset;
  int line, col;
};

Pos pos_of(const Token& t) { return {t.offset, t.line, t.col}; }

// Collects the elements of a list or an argument sequence: the first few directly in `dst`,
// then in chunks (growing to a size the allocator maps and unmaps directly) that are moved into
// `dst` once at the end and freed one by one, so that a list of millions of elements is neither
// moved again and again as a vector grows nor held twice in memory.
class Seq {
 public:
  explicit Seq(std::vector<Ast>& dst) : dst_(dst) {}

  // A new element to parse into; valid until the next call.
  Ast& next() {
    if (chunks_.empty() && dst_.size() < kDirect) return dst_.emplace_back();
    if (chunks_.empty() || chunks_.back().size() == chunks_.back().capacity()) {
      const size_t cap = chunks_.empty() ? kFirstChunk : std::min(chunks_.back().capacity() * 2, kMaxChunk);
      chunks_.emplace_back();
      chunks_.back().reserve(cap);
    }
    return chunks_.back().emplace_back();
  }

  void finish() {
    if (chunks_.empty()) return;
    size_t total = dst_.size();
    for (const auto& c : chunks_) total += c.size();
    dst_.reserve(total);
    for (auto& c : chunks_) {
      for (Ast& e : c) dst_.push_back(std::move(e));
      std::vector<Ast>().swap(c);
    }
    chunks_.clear();
  }

 private:
  static constexpr size_t kDirect = 256, kFirstChunk = 1024, kMaxChunk = size_t{1} << 19;
  std::vector<Ast>& dst_;
  std::vector<std::vector<Ast>> chunks_;
};

bool can_start_term(const Token& t) {
  switch (t.kind) {
    case Tok::Name: case Tok::Var: case Tok::Int: case Tok::Float: case Tok::String: case Tok::BackQuote:
      return true;
    case Tok::Punct:
      return t.is_punct('(') || t.is_punct('[') || t.is_punct('{');
    default:
      return false;
  }
}

char closer_of(char open) { return open == '(' ? ')' : open == '[' ? ']' : '}'; }

bool op_type_from(const std::string& s, OpType& out) {
  static const std::pair<const char*, OpType> kTypes[] = {
      {"xfx", OpType::xfx}, {"xfy", OpType::xfy}, {"yfx", OpType::yfx}, {"fy", OpType::fy},
      {"fx", OpType::fx},   {"xf", OpType::xf},   {"yf", OpType::yf}};
  for (const auto& [n, t] : kTypes) {
    if (s == n) {
      out = t;
      return true;
    }
  }
  return false;
}

bool is_infix_type(OpType t) { return t == OpType::xfx || t == OpType::xfy || t == OpType::yfx; }

// The parser's state; Parser::Impl is this (parse_term uses it directly).
struct ParserState {
  std::string_view text;
  std::shared_ptr<const std::string> file;
  OpTable& ops;
  ParseOptions opts;
  lex::Lexer lexer;

  Token la[3];  // lookahead ring
  size_t la_head = 0, la_count = 0;
  Token cur;    // the token last consumed
  bool have_cur = false;
  Pos last_end{0, 1, 1};  // just past the last token consumed before the end of the text

  int depth = 0;        // parse() recursion depth
  std::string open;     // brackets currently open
  bool resync = false;  // the last next() failed: skip to the next clause
  std::vector<std::pair<std::string, int>> vars;  // named variables and their occurrence counts
  std::unordered_map<std::string, size_t> var_index;
  mutable std::vector<size_t> line_starts;  // for line_text()

  ParserState(std::string_view t, std::string f, OpTable& o, ParseOptions p)
      : text(t), file(std::make_shared<const std::string>(std::move(f))), ops(o), opts(p), lexer(t, file, opts) {}

  // ---- tokens

  const Token& peek(size_t k = 0) {
    while (la_count <= k) {
      lexer.next(la[(la_head + la_count) % 3]);
      ++la_count;
    }
    return la[(la_head + k) % 3];
  }

  void advance() {
    peek();
    std::swap(cur, la[la_head]);
    la_head = (la_head + 1) % 3;
    --la_count;
    if (cur.kind != Tok::Eof) last_end = {cur.end_offset, cur.end_line, cur.end_col};
    have_cur = true;
  }

  Location loc(const Token& t) const { return Location{file, t.line, t.col}; }

  // ---- errors (cold and out of line, to keep the recursive frames small)

#define STRATA_COLD __attribute__((noinline, cold))

  [[noreturn]] STRATA_COLD void error_at(const Token& t, const std::string& msg) const {
    throw ParseError(loc(t), msg, lexer.line_at(t.offset));
  }

  [[noreturn]] STRATA_COLD void error_pos(Pos p, const char* msg) const {
    throw ParseError(Location{file, p.line, p.col}, msg, lexer.line_at(p.offset));
  }

  // At end of file: point just past the last token read.
  [[noreturn]] STRATA_COLD void error_at_eof(const Token& eof, const std::string& msg) const {
    if (!have_cur || (cur.kind == Tok::Eof && last_end.offset == 0 && eof.offset == 0)) error_at(eof, msg);
    throw ParseError(Location{file, last_end.line, last_end.col}, msg, lexer.line_at(last_end.offset));
  }

  std::string missing() const {
    return open.empty() ? std::string("'.'") : std::string("'") + closer_of(open.back()) + "'";
  }

  [[noreturn]] STRATA_COLD void fail_too_deep(Pos p) const {
    const std::string msg = "term nested too deeply (limit " + std::to_string(opts.max_depth) + ")";
    throw ParseError(Location{file, p.line, p.col}, msg, lexer.line_at(p.offset));
  }

  // Something other than what was expected after a complete term (`closer` is 0 at clause level).
  [[noreturn]] STRATA_COLD void unexpected_after_term(const Token& t, char closer) {
    switch (t.kind) {
      case Tok::Eof:
        error_at_eof(t, "unexpected end of file in clause (missing " + missing() + ")");
      case Tok::End:
        error_at(t, "unexpected end of clause (missing " + missing() + ")");
      case Tok::Punct:
        if (t.is_punct(')') || t.is_punct(']') || t.is_punct('}')) {
          if (closer == 0) error_at(t, "unbalanced '" + t.text + "'");
          error_at(t, "unbalanced '" + t.text + "' (expected '" + std::string(1, closer) + "')");
        }
        if (t.is_punct(',') || t.is_punct('|')) {
          if (closer != 0) error_at(t, "unexpected '" + t.text + "' (expected '" + std::string(1, closer) + "')");
          error_at(t, "operator priority clash");
        }
        break;
      case Tok::Name:
        if (ops.infix(t.text).priority > 0 || ops.postfix(t.text).priority > 0)
          error_at(t, "operator priority clash");
        break;
      default:
        break;
    }
    error_at(t, "operator expected");
  }

  // A token that cannot start a term where one is expected.
  [[noreturn]] STRATA_COLD void bad_term_start(const Token& t) {
    switch (t.kind) {
      case Tok::End:
        error_at(t, open.empty() ? "unexpected end of clause" : "unexpected end of clause (missing " + missing() + ")");
      case Tok::Eof:
        error_at_eof(t, "unexpected end of file in clause (missing " + missing() + ")");
      default:
        break;
    }
    if (t.is_punct(')') || t.is_punct(']') || t.is_punct('}')) {
      if (open.empty()) error_at(t, "unbalanced '" + t.text + "'");
      if (t.text[0] != closer_of(open.back())) error_at(t, "unbalanced '" + t.text + "' (expected " + missing() + ")");
    }
    error_at(t, "illegal start of term");
  }

#undef STRATA_COLD

  void expect_closer(char c) {
    const Token& t = peek();
    if (!t.is_punct(c)) unexpected_after_term(t, c);
    advance();
    open.pop_back();
  }

  // ---- terms
  //
  // Each parse function writes the term into `out` (so that the AST is built in place, in heap
  // storage, rather than in the recursive stack frames) and returns its priority and depth.

  void set_node(Ast& a, Ast::Kind k, const Token& t) {
    a.kind = k;
    a.ival = 0;
    a.fval = 0.0;
    a.args.clear();
    a.tail.reset();
    a.loc.file = file;
    a.loc.line = t.line;
    a.loc.col = t.col;
  }

  // Reads a term of priority <= maxp. `yield` is the priority of the xfy/fy operator whose right
  // operand this is (0 otherwise): an infix yfx (or postfix yf) operator of that priority that
  // follows is left to take the whole `a op b` as its left operand, as SWI-Prolog reads
  // `a xfy b yfx c` as yfx(xfy(a,b),c).
  Info parse(Ast& out, int maxp, unsigned stop, int yield = 0) {
    if (++depth > opts.max_depth) fail_too_deep(pos_of(peek()));
    Info info = parse_primary(out, maxp, stop);
    info = parse_infix(out, info, maxp, stop, yield);
    --depth;
    return info;
  }

  Info parse_infix(Ast& out, Info info, int maxp, unsigned stop, int yield) {
    for (;;) {
      const Token& t = peek();
      OpTable::Def in{}, post{};
      bool bar = false;
      if (t.kind == Tok::Punct) {
        if (t.is_punct(',')) {
          if (stop & kStopComma) return info;
          if (opts.trailing_comma_tuples && peek(1).is_punct(')')) return info;  // (t,): see parse_punct
          in = {1000, OpType::xfy};
        } else if (t.is_punct('|')) {
          if (stop & kStopBar) return info;
          in = ops.infix("|");
          bar = true;
        } else {
          return info;
        }
      } else if (t.kind == Tok::Name) {
        in = ops.infix(t.text);
        post = ops.postfix(t.text);
      } else {
        return info;
      }
      if (in.priority > 0) {
        const int p = in.priority;
        const int lmax = in.type == OpType::yfx ? p : p - 1;
        const int rmax = in.type == OpType::xfy ? p : p - 1;
        if (yield > 0 && lmax >= yield) return info;
        if (p <= maxp && info.prec <= lmax && !(post.priority > 0 && !can_start_term(peek(1)))) {
          advance();
          const Pos op = pos_of(cur);
          std::vector<Ast> args;
          args.reserve(2);
          args.push_back(std::move(out));
          args.emplace_back();
          out.kind = Ast::Kind::Compound;
          // '|' as an infix operator of priority >= 1100 means ';' (as in SWI-Prolog clause bodies)
          if (bar)
            out.name = p >= 1100 ? ";" : "|";
          else
            out.name = std::move(cur.text);
          out.ival = 0;
          out.fval = 0.0;
          out.tail.reset();
          out.loc = args[0].loc;
          out.args = std::move(args);
          const Info r = parse(out.args[1], rmax, stop, in.type == OpType::xfy ? p : 0);
          const int d = 1 + std::max(info.depth, r.depth);
          if (d > opts.max_depth) fail_too_deep(op);
          info = {p, d};
          continue;
        }
      }
      if (post.priority > 0) {
        const int p = post.priority;
        const int amax = post.type == OpType::yf ? p : p - 1;
        if (yield > 0 && amax >= yield) return info;
        if (p <= maxp && info.prec <= amax) {
          advance();
          if (info.depth + 1 > opts.max_depth) fail_too_deep(pos_of(cur));
          std::vector<Ast> args;
          args.push_back(std::move(out));
          out.kind = Ast::Kind::Compound;
          out.name = std::move(cur.text);
          out.ival = 0;
          out.fval = 0.0;
          out.tail.reset();
          out.loc = args[0].loc;
          out.args = std::move(args);
          info = {p, info.depth + 1};
          continue;
        }
      }
      return info;
    }
  }

  Info parse_primary(Ast& out, int maxp, unsigned stop) {
    advance();
    switch (cur.kind) {
      case Tok::Name:
        return parse_name(out, maxp, stop);
      case Tok::Punct:
        return parse_punct(out);
      case Tok::End: case Tok::Eof:
        bad_term_start(cur);
      default:
        return leaf(out);
    }
  }

  // Numbers, variables and strings.
  __attribute__((noinline)) Info leaf(Ast& out) {
    switch (cur.kind) {
      case Tok::Int:
        out = Ast::integer(int_value(cur, false), loc(cur));
        return {0, 1};
      case Tok::Float:
        out = Ast::real(cur.fval, loc(cur));
        return {0, 1};
      case Tok::Var:
        note_var(cur.text);
        out = Ast::var(std::move(cur.text), loc(cur));
        return {0, 1};
      case Tok::String:
        return text_term(out, cur, opts.double_quotes);
      default:
        return text_term(out, cur, ParseOptions::DoubleQuotes::Codes);
    }
  }

  Info parse_punct(Ast& out) {
    switch (cur.text[0]) {
      case '(': {
        open.push_back('(');
        const Info inner = parse(out, 1200, 0);
        if (opts.trailing_comma_tuples && peek().is_punct(',')) return one_tuple(out, inner);
        expect_closer(')');
        return {0, inner.depth};
      }
      case '[':
        if (peek().is_punct(']')) {
          advance();
          return maybe_functional(out, "[]");
        }
        open.push_back('[');
        return parse_list(out);
      case '{': {
        if (peek().is_punct('}')) {
          advance();
          return maybe_functional(out, "{}");
        }
        open.push_back('{');
        set_node(out, Ast::Kind::Compound, cur);
        out.name = "{}";
        out.args.emplace_back();
        const Info inner = parse(out.args[0], 1200, 0);
        expect_closer('}');
        return {0, inner.depth + 1};
      }
      default:
        bad_term_start(cur);
    }
  }

  // `(t,)`: the one-element tuple ','(t) of Popper's bias files.
  __attribute__((noinline)) Info one_tuple(Ast& out, Info inner) {
    advance();  // ','
    if (out.is_compound(",", 2)) bad_term_start(peek());  // (a,b,) is not a tuple of ours
    expect_closer(')');
    if (inner.depth + 1 > opts.max_depth) fail_too_deep(pos_of(cur));
    std::vector<Ast> args;
    args.push_back(std::move(out));
    Location l = args[0].loc;
    out = Ast::compound(",", std::move(args), std::move(l));
    return {0, inner.depth + 1};
  }

  Info parse_list(Ast& out) {
    set_node(out, Ast::Kind::List, cur);
    out.name.clear();
    Seq elems(out.args);
    int d = 0;
    for (;;) {
      const Info e = parse(elems.next(), 1200, kStopComma | kStopBar);
      d = std::max(d, e.depth);
      const Token& s = peek();
      if (s.is_punct(',')) {
        advance();
        continue;
      }
      if (s.is_punct('|')) {
        advance();
        out.tail = std::make_unique<Ast>();
        const Info tl = parse(*out.tail, 1200, kStopComma | kStopBar);
        d = std::max(d, tl.depth);
        expect_closer(']');
        break;
      }
      if (!s.is_punct(']')) unexpected_after_term(s, ']');
      advance();
      open.pop_back();
      break;
    }
    elems.finish();
    if (out.tail) normalize_list(out);
    return {0, d + 1};
  }

  // [a|[b,c]] is the flat [a,b,c]; [a|[]] is [a].
  __attribute__((noinline)) void normalize_list(Ast& l) {
    std::vector<Ast> elems = std::move(l.args);
    std::unique_ptr<Ast> tail = std::move(l.tail);
    Location where = l.loc;
    l = Ast::list(std::move(elems), std::move(tail), std::move(where));
  }

  // `[]` and `{}` are atoms, or functors when a '(' follows immediately.
  Info maybe_functional(Ast& out, const char* name) {
    set_node(out, Ast::Kind::Atom, cur);
    out.name = name;
    const Token& nx = peek();
    if (nx.is_punct('(') && !nx.layout_before) {
      out.kind = Ast::Kind::Compound;
      return parse_args(out);
    }
    return {0, 1};
  }

  Info parse_name(Ast& out, int maxp, unsigned stop) {
    const Token& nx = peek();
    if (nx.is_punct('(') && !nx.layout_before) {
      set_node(out, Ast::Kind::Compound, cur);
      out.name = std::move(cur.text);
      return parse_args(out);
    }
    // A '-' directly followed by a number is a negative number.
    if (!cur.quoted && cur.text == "-" && !nx.layout_before && (nx.kind == Tok::Int || nx.kind == Tok::Float))
      return negative_number(out);
    const OpTable::Def pre = ops.prefix(cur.text);
    if (pre.priority > 0 && !prefix_op_is_atom(nx)) {
      const int p = pre.priority;
      const Pos op = pos_of(cur);
      if (p > maxp) error_pos(op, "operator priority clash");
      set_node(out, Ast::Kind::Compound, cur);
      out.name = std::move(cur.text);
      out.args.emplace_back();
      const bool fy = pre.type == OpType::fy;
      const Info a = parse(out.args[0], fy ? p : p - 1, stop, fy ? p : 0);
      if (a.depth + 1 > opts.max_depth) fail_too_deep(op);
      return {p, a.depth + 1};
    }
    set_node(out, Ast::Kind::Atom, cur);
    out.name = std::move(cur.text);
    return {0, 1};
  }

  // Whether the prefix operator just read is an atom rather than applied to what follows.
  bool prefix_op_is_atom(const Token& nx) {
    if (!can_start_term(nx)) return true;
    if (nx.kind == Tok::Name && ops.prefix(nx.text).priority == 0 &&
        (ops.infix(nx.text).priority > 0 || ops.postfix(nx.text).priority > 0)) {
      // `- = x`: the operator is an atom operand of the infix operator that follows,
      // unless that one is used in functional notation (`- =(a,b)`).
      const Token& nx2 = peek(1);
      return !(nx2.is_punct('(') && !nx2.layout_before);
    }
    return false;
  }

  __attribute__((noinline)) Info negative_number(Ast& out) {
    Location l = loc(cur);
    advance();
    if (cur.kind == Tok::Int)
      out = Ast::integer(int_value(cur, true), std::move(l));
    else
      out = Ast::real(-cur.fval, std::move(l));
    return {0, 1};
  }

  // After `name`, with out the compound so far: the arguments.
  Info parse_args(Ast& out) {
    advance();  // '('
    open.push_back('(');
    Seq args(out.args);
    int d = 0;
    for (;;) {
      const Info a = parse(args.next(), 1200, kStopComma);
      d = std::max(d, a.depth);
      const Token& s = peek();
      if (s.is_punct(',')) {
        advance();
        continue;
      }
      if (!s.is_punct(')')) unexpected_after_term(s, ')');
      advance();
      open.pop_back();
      break;
    }
    args.finish();
    if (out.args.size() == 2 && out.name == "[|]") list_cell(out);  // SWI-Prolog 7's list constructor
    return {0, d + 1};
  }

  __attribute__((noinline)) void list_cell(Ast& c) {
    std::vector<Ast> elems;
    elems.push_back(std::move(c.args[0]));
    auto tail = std::make_unique<Ast>(std::move(c.args[1]));
    Location where = c.loc;
    c = Ast::list(std::move(elems), std::move(tail), std::move(where));
  }

  int64_t int_value(const Token& t, bool negative) const {
    constexpr uint64_t kMaxPos = static_cast<uint64_t>(INT64_MAX);
    if (t.int_overflow || t.ival > kMaxPos + (negative ? 1 : 0))
      error_at(t, "integer too large (does not fit in 64 bits)");
    if (!negative) return static_cast<int64_t>(t.ival);
    if (t.ival == kMaxPos + 1) return INT64_MIN;
    return -static_cast<int64_t>(t.ival);
  }

  Info text_term(Ast& out, const Token& t, ParseOptions::DoubleQuotes how) {
    const Location l = loc(t);
    switch (how) {
      case ParseOptions::DoubleQuotes::Atom:
        out = Ast::atom(t.text, l);
        return {0, 1};
      case ParseOptions::DoubleQuotes::String:
        out = Ast::string(t.text, l);
        return {0, 1};
      case ParseOptions::DoubleQuotes::Codes:
      case ParseOptions::DoubleQuotes::Chars: {
        if (t.text.empty()) {
          out = Ast::atom("[]", l);
          return {0, 1};
        }
        std::vector<Ast> elems;
        for (size_t i = 0; i < t.text.size();) {
          uint32_t cp = 0;
          int len = lex::decode_utf8(t.text, i, cp);
          if (len == 0) len = 1;  // cannot happen: the lexer validated the text
          if (how == ParseOptions::DoubleQuotes::Codes)
            elems.push_back(Ast::integer(cp, l));
          else
            elems.push_back(Ast::atom(t.text.substr(i, len), l));
          i += len;
        }
        out = Ast::list(std::move(elems), nullptr, l);
        return {0, 2};
      }
    }
    return {0, 1};
  }

  void note_var(const std::string& name) {
    if (name == "_") return;
    auto [it, added] = var_index.try_emplace(name, vars.size());
    if (added)
      vars.emplace_back(name, 1);
    else
      ++vars[it->second].second;
  }

  // ---- clauses

  void reset_clause() {
    vars.clear();
    if (var_index.bucket_count() > 1024)
      var_index = {};  // clear() would sweep the buckets a huge clause left, for every clause after it
    else
      var_index.clear();
    open.clear();
    depth = 0;
  }

  void fill_vars(ReadClause& rc) {
    for (const auto& [n, count] : vars) {
      rc.var_names.push_back(n);
      if (count == 1 && n[0] != '_') rc.singletons.push_back(n);
    }
  }

  // Skips what is left of a clause that failed to parse.
  void recover() {
    // The clause end may already be among the tokens read ahead.
    if (have_cur && (cur.kind == Tok::End || cur.kind == Tok::Eof)) return;  // it failed after its end
    for (size_t k = 0; k < la_count; ++k) {
      if (la[(la_head + k) % 3].kind == Tok::End || la[(la_head + k) % 3].kind == Tok::Eof) {
        la_head = (la_head + k + 1) % 3;
        la_count -= k + 1;
        return;
      }
    }
    la_count = 0;
    lexer.skip_to_clause_end();
  }

  std::optional<ReadClause> read_clause() {
    reset_clause();
    const Token& first = peek();
    if (first.kind == Tok::Eof) return std::nullopt;
    ReadClause rc;
    rc.loc = loc(first);
    parse(rc.term, 1200, 0);
    const Token& e = peek();
    if (e.kind != Tok::End) unexpected_after_term(e, 0);
    advance();
    if (rc.term.kind == Ast::Kind::Compound && rc.term.args.size() == 1 &&
        (rc.term.name == ":-" || rc.term.name == "?-")) {
      rc.term.name = ":-";
      fill_vars(rc);
      apply_directive(rc.term.args[0]);
      return rc;
    }
    fill_vars(rc);
    return rc;
  }

  std::optional<ReadClause> next() {
    if (resync) {
      resync = false;
      recover();
    }
    try {
      return read_clause();
    } catch (const ParseError&) {
      resync = true;
      throw;
    }
  }

  ReadClause read_term() {
    reset_clause();
    const Token& first = peek();
    if (first.kind == Tok::Eof || first.kind == Tok::End) error_at(first, "expected a term");
    ReadClause rc;
    rc.loc = loc(first);
    parse(rc.term, 1200, 0);
    const Token& e = peek();
    if (e.kind == Tok::End) {
      advance();
      if (peek().kind != Tok::Eof) error_at(peek(), "unexpected text after the end of the term");
    } else if (e.kind != Tok::Eof) {
      unexpected_after_term(e, 0);
    }
    fill_vars(rc);
    return rc;
  }

  // ---- directives

  std::string line_text(int line) const {
    if (line < 1) return {};
    if (line_starts.empty()) {  // indexed on first use
      line_starts.push_back(0);
      for (size_t i = text.find('\n'); i != std::string_view::npos; i = text.find('\n', i + 1))
        line_starts.push_back(i + 1);
    }
    if (static_cast<size_t>(line) > line_starts.size()) return {};
    const size_t b = line_starts[static_cast<size_t>(line) - 1];
    size_t e = text.find('\n', b);
    if (e == std::string_view::npos) e = text.size();
    if (e > b && text[e - 1] == '\r') --e;
    return std::string(text.substr(b, e - b));
  }

  [[noreturn]] void directive_error(const Ast& at, const std::string& msg) const {
    throw ParseError(at.loc, msg, line_text(at.loc.line));
  }

  void apply_directive(const Ast& d) {
    const Ast* g = &d;
    while (g->is_compound(",", 2)) {  // a conjunction of directives
      apply_directive(g->args[0]);
      g = &g->args[1];
    }
    if (g->is_compound("op", 3)) {
      apply_op(*g);
    } else if (g->is_compound("module", 2) && g->args[1].kind == Ast::Kind::List) {
      for (const Ast& e : g->args[1].args)
        if (e.is_compound("op", 3)) apply_op(e);
    }
  }

  void apply_op(const Ast& op) {
    const Ast& p = op.args[0];
    const Ast& t = op.args[1];
    const Ast& n = op.args[2];
    if (p.kind != Ast::Kind::Int || p.ival < 0 || p.ival > 1200)
      directive_error(p, "op/3: the priority must be an integer between 0 and 1200");
    OpType type;
    if (t.kind != Ast::Kind::Atom || !op_type_from(t.name, type))
      directive_error(t, "op/3: the operator type must be one of xfx, xfy, yfx, fy, fx, xf, yf");
    std::vector<const Ast*> names;
    if (n.kind == Ast::Kind::Atom && n.name != "[]") {
      names.push_back(&n);
    } else if (n.kind == Ast::Kind::List && !n.tail) {
      for (const Ast& e : n.args) names.push_back(&e);
    } else if (!n.is_nil()) {
      directive_error(n, "op/3: the operator name must be an atom or a list of atoms");
    }
    for (const Ast* a : names) {
      if (a->kind != Ast::Kind::Atom) directive_error(*a, "op/3: the operator name must be an atom");
      if (a->name == ",") directive_error(*a, "op/3: the operator ',' cannot be changed");
      if (a->name == "[]" || a->name == "{}") directive_error(*a, "op/3: '" + a->name + "' cannot be an operator");
      if (a->name == "|" && (!is_infix_type(type) || (p.ival > 0 && p.ival < 1001)))
        directive_error(*a, "op/3: '|' can only be an infix operator of priority 1001 or more");
    }
    for (const Ast* a : names) ops.add(static_cast<int>(p.ival), type, a->name);
  }
};

}  // namespace

struct Parser::Impl : ParserState {
  using ParserState::ParserState;
};

Parser::Parser(std::string_view text, std::string file, OpTable& ops, ParseOptions opts)
    : impl_(std::make_shared<Impl>(text, std::move(file), ops, opts)) {}

std::optional<ReadClause> Parser::next() { return impl_->next(); }

std::string Parser::line_text(int line) const { return impl_->line_text(line); }

std::vector<ReadClause> parse_program(std::string_view text, const std::string& file, OpTable& ops,
                                      ParseOptions opts) {
  Parser p(text, file, ops, opts);
  std::vector<ReadClause> out;
  while (auto c = p.next()) out.push_back(std::move(*c));
  return out;
}

ReadClause parse_term(std::string_view text, const std::string& file, OpTable& ops, ParseOptions opts) {
  ParserState state(text, file, ops, opts);
  return state.read_term();
}

}  // namespace strata::logic
