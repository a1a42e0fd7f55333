// The clingo-subset reader: a hand-written lexer and recursive-descent parser.
#include "asp_reader.hpp"

#include <cctype>

namespace strata::ilp::detail {

namespace {

enum class Tok : uint8_t { Ident, Var, Int, Str, Punct, Hash, End };

struct Token {
  Tok kind = Tok::End;
  std::string text;
  int64_t ival = 0;
  int line = 1, col = 1;
  size_t pos = 0;  // byte offset
};

class Lexer {
 public:
  Lexer(std::string_view text, std::shared_ptr<const std::string> file) : s_(text), file_(std::move(file)) {}

  std::vector<Token> run() {
    std::vector<Token> out;
    for (;;) {
      skip_space();
      Token t;
      t.line = line_;
      t.col = col_;
      t.pos = i_;
      if (i_ >= s_.size()) {
        t.kind = Tok::End;
        out.push_back(t);
        return out;
      }
      char c = s_[i_];
      if (std::islower(static_cast<unsigned char>(c))) {
        t.kind = Tok::Ident;
        t.text = take_word();
      } else if (std::isupper(static_cast<unsigned char>(c)) || c == '_') {
        t.kind = Tok::Var;
        t.text = take_word();
      } else if (std::isdigit(static_cast<unsigned char>(c))) {
        t.kind = Tok::Int;
        t.text = take_digits();
        errno_guard(t);
      } else if (c == '"') {
        t.kind = Tok::Str;
        t.text = take_string(t);
      } else if (c == '#') {
        advance();
        t.kind = Tok::Hash;
        t.text = take_word();
        if (t.text.empty()) fail(t, "expected a directive or aggregate name after '#'");
        if (t.text == "script") {
          // #script (lang) ... #end.  — kept as one token; its body is not ASP.
          size_t end = s_.find("#end", i_);
          if (end == std::string_view::npos) fail(t, "#script without #end");
          while (i_ < end + 4) advance();
        }
      } else {
        t.kind = Tok::Punct;
        t.text = take_punct(t);
      }
      out.push_back(std::move(t));
    }
  }

  [[noreturn]] void fail(const Token& t, const std::string& msg) const {
    logic::Location loc{file_, t.line, t.col};
    throw logic::ParseError(loc, msg, line_text(t.line));
  }

  std::string line_text(int line) const {
    int l = 1;
    size_t i = 0;
    while (i < s_.size() && l < line) {
      if (s_[i] == '\n') ++l;
      ++i;
    }
    size_t e = s_.find('\n', i);
    return std::string(s_.substr(i, e == std::string_view::npos ? std::string_view::npos : e - i));
  }

 private:
  std::string_view s_;
  std::shared_ptr<const std::string> file_;
  size_t i_ = 0;
  int line_ = 1, col_ = 1;

  void advance() {
    if (s_[i_] == '\n') {
      ++line_;
      col_ = 1;
    } else {
      ++col_;
    }
    ++i_;
  }

  void skip_space() {
    for (;;) {
      while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) advance();
      if (i_ >= s_.size() || s_[i_] != '%') return;
      if (i_ + 1 < s_.size() && s_[i_ + 1] == '*') {  // %* block comment *%
        size_t e = s_.find("*%", i_ + 2);
        size_t stop = e == std::string_view::npos ? s_.size() : e + 2;
        while (i_ < stop) advance();
      } else {
        while (i_ < s_.size() && s_[i_] != '\n') advance();
      }
    }
  }

  std::string take_word() {
    size_t b = i_;
    while (i_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '_' || s_[i_] == '\''))
      advance();
    return std::string(s_.substr(b, i_ - b));
  }

  std::string take_digits() {
    size_t b = i_;
    while (i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_]))) advance();
    return std::string(s_.substr(b, i_ - b));
  }

  void errno_guard(Token& t) {
    if (t.text.size() > 18) fail(t, "integer too large: " + t.text);
    t.ival = std::stoll(t.text);
  }

  std::string take_string(const Token& t) {
    advance();
    std::string v;
    while (i_ < s_.size() && s_[i_] != '"') {
      if (s_[i_] == '\n') fail(t, "unterminated string");
      if (s_[i_] == '\\' && i_ + 1 < s_.size()) advance();
      v += s_[i_];
      advance();
    }
    if (i_ >= s_.size()) fail(t, "unterminated string");
    advance();
    return v;
  }

  std::string take_punct(const Token& t) {
    static const char* const multi[] = {":-", "..", "==", "!=", "<=", ">=", "<>"};
    for (const char* m : multi) {
      size_t n = std::char_traits<char>::length(m);
      if (s_.substr(i_, n) == m) {
        for (size_t k = 0; k < n; ++k) advance();
        return m;
      }
    }
    char c = s_[i_];
    static const std::string single = "(),.:;{}[]=<>+-*/\\|~&^?@!$";
    if (single.find(c) == std::string::npos) fail(t, std::string("unexpected character '") + c + "'");
    advance();
    return std::string(1, c);
  }
};

class Reader {
 public:
  Reader(std::string_view text, const std::string& file)
      : file_(std::make_shared<const std::string>(file)), lex_(text, file_), text_(text) {
    toks_ = lex_.run();
  }

  AspProgram run() {
    AspProgram p;
    p.file = file_;
    while (peek().kind != Tok::End) p.statements.push_back(statement());
    return p;
  }

 private:
  std::shared_ptr<const std::string> file_;
  Lexer lex_;
  std::string_view text_;
  std::vector<Token> toks_;
  size_t k_ = 0;

  const Token& peek(size_t ahead = 0) const {
    size_t j = k_ + ahead;
    return j < toks_.size() ? toks_[j] : toks_.back();
  }
  const Token& next() {
    const Token& t = toks_[k_];
    if (k_ + 1 < toks_.size()) ++k_;
    return t;
  }
  bool is_punct(const char* p, size_t ahead = 0) const {
    const Token& t = peek(ahead);
    return t.kind == Tok::Punct && t.text == p;
  }
  void expect(const char* p) {
    if (!is_punct(p)) lex_.fail(peek(), std::string("expected '") + p + "'" + found());
    next();
  }
  std::string found() const {
    const Token& t = peek();
    if (t.kind == Tok::End) return ", found the end of the file";
    return ", found '" + t.text + "'";
  }

  // The source text of the statement starting at token index `from` (up to the current token).
  std::string source_since(size_t from) const {
    size_t b = toks_[from].pos;
    size_t e = k_ < toks_.size() ? toks_[k_].pos : text_.size();
    if (e < b) e = b;
    std::string s(text_.substr(b, e - b));
    std::string out;
    bool space = false;
    for (char c : s) {
      if (std::isspace(static_cast<unsigned char>(c))) {
        space = !out.empty();
      } else {
        if (space) out += ' ';
        space = false;
        out += c;
      }
    }
    return out;
  }

  // Skips to the '.' that ends the current statement (outside brackets), consuming it.
  void skip_statement() {
    int depth = 0;
    while (peek().kind != Tok::End) {
      const Token& t = next();
      if (t.kind != Tok::Punct) continue;
      if (t.text == "(" || t.text == "{" || t.text == "[") ++depth;
      if (t.text == ")" || t.text == "}" || t.text == "]") --depth;
      if (t.text == "." && depth <= 0) return;
    }
  }

  AspStatement statement() {
    size_t from = k_;
    AspStatement st;
    st.line = peek().line;
    st.col = peek().col;
    if (peek().kind == Tok::Hash) {
      st.kind = AspStatement::Kind::Directive;
      st.directive = next().text;
      if (st.directive == "script") {
        if (is_punct(".")) next();
      } else {
        skip_statement();
      }
      st.text = source_since(from);
      return st;
    }
    if (is_punct(":-")) {
      next();
      st.kind = AspStatement::Kind::Constraint;
      st.body = body();
      expect(".");
      st.text = source_since(from);
      return st;
    }
    // A choice rule head: `{...}`, `1 {...} 2`.
    if (is_punct("{") || (peek().kind == Tok::Int && is_punct("{", 1))) {
      st.kind = AspStatement::Kind::Choice;
      skip_statement();
      st.text = source_since(from);
      return st;
    }
    st.head = term();
    if (st.head.kind != AspTerm::Kind::Func) lex_.fail(toks_[from], "a statement's head must be an atom");
    if (is_punct(":-")) {
      next();
      st.kind = AspStatement::Kind::Rule;
      st.body = body();
    } else {
      st.kind = AspStatement::Kind::Fact;
    }
    expect(".");
    st.text = source_since(from);
    return st;
  }

  std::vector<AspLiteral> body() {
    std::vector<AspLiteral> b;
    b.push_back(literal());
    while (is_punct(",")) {
      next();
      b.push_back(literal());
    }
    if (is_punct(";")) lex_.fail(peek(), "disjunctive bodies (';') are not supported");
    return b;
  }

  static bool is_cmp(const Token& t) {
    if (t.kind != Tok::Punct) return false;
    static const char* const ops[] = {"=", "==", "!=", "<>", "<", ">", "<=", ">="};
    for (const char* o : ops)
      if (t.text == o) return true;
    return false;
  }

  AspLiteral literal() {
    AspLiteral l;
    l.line = peek().line;
    l.col = peek().col;
    if (peek().kind == Tok::Ident && peek().text == "not" && peek(1).kind == Tok::Ident) {
      next();
      l.kind = AspLiteral::Kind::NotAtom;
      l.atom = term();
      if (l.atom.kind != AspTerm::Kind::Func) lex_.fail(peek(), "expected an atom after 'not'");
      return l;
    }
    AspTerm t = term();
    if (is_cmp(peek())) {
      l.kind = AspLiteral::Kind::Compare;
      l.op = next().text;
      if (l.op == "<>") l.op = "!=";
      if (l.op == "==") l.op = "=";
      l.lhs = std::move(t);
      l.rhs = term();
      return l;
    }
    if (t.kind != AspTerm::Kind::Func) lex_.fail(peek(), "expected an atom or a comparison" + found());
    l.kind = AspLiteral::Kind::Atom;
    l.atom = std::move(t);
    return l;
  }

  AspTerm term() {
    AspTerm a = additive();
    if (is_punct("..")) {
      const Token& op = next();
      AspTerm r;
      r.kind = AspTerm::Kind::BinOp;
      r.name = "..";
      r.line = op.line;
      r.col = op.col;
      r.args.push_back(std::move(a));
      r.args.push_back(additive());
      return r;
    }
    return a;
  }

  AspTerm binop(const Token& op, AspTerm l, AspTerm r) {
    AspTerm t;
    t.kind = AspTerm::Kind::BinOp;
    t.name = op.text;
    t.line = op.line;
    t.col = op.col;
    t.args.push_back(std::move(l));
    t.args.push_back(std::move(r));
    return t;
  }

  AspTerm additive() {
    AspTerm a = multiplicative();
    while (is_punct("+") || is_punct("-")) {
      Token op = next();
      a = binop(op, std::move(a), multiplicative());
    }
    return a;
  }

  AspTerm multiplicative() {
    AspTerm a = unary();
    while (is_punct("*") || is_punct("/") || is_punct("\\")) {
      Token op = next();
      a = binop(op, std::move(a), unary());
    }
    return a;
  }

  AspTerm unary() {
    if (is_punct("-")) {
      const Token& op = next();
      AspTerm inner = unary();
      if (inner.kind == AspTerm::Kind::Int) {
        inner.ival = -inner.ival;
        return inner;
      }
      AspTerm t;
      t.kind = AspTerm::Kind::Neg;
      t.line = op.line;
      t.col = op.col;
      t.args.push_back(std::move(inner));
      return t;
    }
    return primary();
  }

  AspTerm primary() {
    const Token& t = peek();
    AspTerm r;
    r.line = t.line;
    r.col = t.col;
    switch (t.kind) {
      case Tok::Int:
        r.kind = AspTerm::Kind::Int;
        r.ival = next().ival;
        return r;
      case Tok::Var:
        r.kind = AspTerm::Kind::Var;
        r.name = next().text;
        return r;
      case Tok::Str:
        r.kind = AspTerm::Kind::Str;
        r.name = next().text;
        return r;
      case Tok::Ident:
        r.kind = AspTerm::Kind::Func;
        r.name = next().text;
        if (is_punct("(")) {
          next();
          if (!is_punct(")")) {
            r.args.push_back(term());
            while (is_punct(",")) {
              next();
              r.args.push_back(term());
            }
          }
          expect(")");
        }
        return r;
      case Tok::Hash: {
        r.kind = AspTerm::Kind::Aggregate;
        r.name = next().text;
        if (r.name != "count" && r.name != "sum" && r.name != "min" && r.name != "max")
          lex_.fail(t, "unknown aggregate #" + r.name);
        expect("{");
        if (!is_punct(":") && !is_punct("}")) {
          r.args.push_back(term());
          while (is_punct(",")) {
            next();
            r.args.push_back(term());
          }
        }
        if (is_punct(":")) {
          next();
          r.conds.push_back(literal());
          while (is_punct(",")) {
            next();
            r.conds.push_back(literal());
          }
        }
        if (is_punct(";")) lex_.fail(peek(), "aggregates with several elements (';') are not supported");
        expect("}");
        return r;
      }
      case Tok::Punct:
        if (t.text == "(") {
          next();
          AspTerm tup;
          tup.kind = AspTerm::Kind::Tuple;
          tup.line = r.line;
          tup.col = r.col;
          if (is_punct(")")) {
            next();
            return tup;
          }
          tup.args.push_back(term());
          bool comma = false;
          while (is_punct(",")) {
            next();
            comma = true;
            if (is_punct(")")) break;  // (a,) — a one-element tuple
            tup.args.push_back(term());
          }
          expect(")");
          if (!comma) return std::move(tup.args[0]);  // plain grouping
          return tup;
        }
        break;
      default:
        break;
    }
    lex_.fail(t, "expected a term" + found());
  }
};

}  // namespace

AspProgram read_asp(std::string_view text, const std::string& file) { return Reader(text, file).run(); }

std::string asp_to_string(const AspTerm& t) {
  auto list = [](const std::vector<AspTerm>& xs) {
    std::string s;
    for (size_t i = 0; i < xs.size(); ++i) {
      if (i) s += ",";
      s += asp_to_string(xs[i]);
    }
    return s;
  };
  switch (t.kind) {
    case AspTerm::Kind::Func: return t.args.empty() ? t.name : t.name + "(" + list(t.args) + ")";
    case AspTerm::Kind::Int: return std::to_string(t.ival);
    case AspTerm::Kind::Var: return t.name;
    case AspTerm::Kind::Str: return "\"" + t.name + "\"";
    case AspTerm::Kind::Tuple: return "(" + list(t.args) + (t.args.size() == 1 ? ",)" : ")");
    case AspTerm::Kind::BinOp: return asp_to_string(t.args[0]) + t.name + asp_to_string(t.args[1]);
    case AspTerm::Kind::Neg: return "-" + asp_to_string(t.args[0]);
    case AspTerm::Kind::Aggregate: return "#" + t.name + "{" + list(t.args) + " : ...}";
  }
  return "?";
}

}  // namespace strata::ilp::detail
