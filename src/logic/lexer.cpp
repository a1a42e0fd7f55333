// lexer.cpp — the Prolog tokenizer.
#include "lexer.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>

namespace strata::logic::lex {

namespace {

constexpr std::array<uint8_t, 256> make_table() {
  std::array<uint8_t, 256> t{};
  for (int c = 0; c < 0x20; ++c) t[c] = kEscape;
  for (char c : {'\t', '\n', '\v', '\f', '\r'}) t[static_cast<unsigned char>(c)] = kLayout | kEscape;
  t[' '] = kLayout;
  t['!'] = kSolo;
  t[';'] = kSolo;
  for (char c : {'#', '$', '&', '*', '+', '-', '.', '/', ':', '<', '=', '>', '?', '@', '^', '~', '\\'})
    t[static_cast<unsigned char>(c)] = kSymbol;
  for (int c = '0'; c <= '9'; ++c) t[c] = kCont;
  for (int c = 'A'; c <= 'Z'; ++c) t[c] = kStart | kUpper | kCont;
  t['_'] = kStart | kUpper | kCont;
  for (int c = 'a'; c <= 'z'; ++c) t[c] = kStart | kCont;
  t[0x7F] = kEscape;
  // Latin-1, as SWI-Prolog's character table has it.
  for (int c = 0x80; c < 0xA0; ++c) t[c] = kEscape;
  t[0xA0] = kLayout | kEscape;
  for (int c = 0xA1; c < 0xC0; ++c) t[c] = kSymbol;
  for (int c : {0xAA, 0xB5, 0xBA}) t[c] = kStart | kCont;
  for (int c : {0xB2, 0xB3, 0xB9, 0xBC, 0xBD, 0xBE}) t[c] = kSolo;
  t[0xAD] = kSolo | kEscape;
  for (int c = 0xC0; c < 0xDF; ++c) t[c] = kStart | kUpper | kCont;
  for (int c = 0xDF; c < 0x100; ++c) t[c] = kStart | kCont;
  t[0xD7] = kSymbol;
  t[0xF7] = kSymbol;
  return t;
}
constexpr std::array<uint8_t, 256> kTable = make_table();

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool is_ascii_layout(unsigned char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

}  // namespace

uint8_t char_class(uint32_t cp) { return cp < 0x100 ? kTable[cp] : wide_char_class(cp); }

int decode_utf8(std::string_view s, size_t i, uint32_t& cp) {
  auto b = [&](size_t k) { return static_cast<unsigned char>(s[i + k]); };
  unsigned char c = b(0);
  if (c < 0x80) {
    cp = c;
    return 1;
  }
  int len;
  uint32_t min;
  if (c >= 0xC2 && c <= 0xDF) {
    len = 2, cp = c & 0x1F, min = 0x80;
  } else if (c >= 0xE0 && c <= 0xEF) {
    len = 3, cp = c & 0x0F, min = 0x800;
  } else if (c >= 0xF0 && c <= 0xF4) {
    len = 4, cp = c & 0x07, min = 0x10000;
  } else {
    return 0;
  }
  if (i + len > s.size()) return 0;
  for (int k = 1; k < len; ++k) {
    if ((b(k) & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (b(k) & 0x3F);
  }
  if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
  return len;
}

void append_utf8(std::string& out, uint32_t cp) {
  if (cp < 0x80) {
    out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    out += static_cast<char>(0xC0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    out += static_cast<char>(0xE0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (cp >> 18));
    out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  }
}

Lexer::Lexer(std::string_view text, std::shared_ptr<const std::string> file, const ParseOptions& opts)
    : text_(text), file_(std::move(file)), opts_(opts) {
  if (text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = line_start_ = bom_ = 3;  // a UTF-8 byte order mark
}

std::string Lexer::line_at(size_t offset) const {
  if (offset > text_.size()) offset = text_.size();
  size_t b = offset;
  while (b > bom_ && text_[b - 1] != '\n') --b;
  size_t e = text_.find('\n', offset);
  if (e == std::string_view::npos) e = text_.size();
  if (e > b && text_[e - 1] == '\r') --e;
  return std::string(text_.substr(b, e - b));
}

void Lexer::fail(size_t offset, int line, int col, const std::string& msg) const {
  throw ParseError(loc(line, col), msg, line_at(offset));
}

uint32_t Lexer::peek_cp(size_t at, int& len) const {
  unsigned char c = static_cast<unsigned char>(text_[at]);
  if (c < 0x80) {
    if (c == 0) fail_here(at, "NUL byte");
    len = 1;
    return c;
  }
  uint32_t cp;
  len = decode_utf8(text_, at, cp);
  if (len == 0) fail_here(at, "invalid UTF-8");
  return cp;
}

bool Lexer::skip_layout() {
  bool any = false;
  const size_t n = text_.size();
  while (pos_ < n) {
    unsigned char c = static_cast<unsigned char>(text_[pos_]);
    if (c == '\n') {
      newline_at(pos_);
      ++pos_;
    } else if (is_ascii_layout(c)) {
      ++pos_;
    } else if (c == '%') {
      ++pos_;
      while (pos_ < n && text_[pos_] != '\n') {
        int len;
        peek_cp(pos_, len);
        pos_ += len;
      }
    } else if (c == '/' && pos_ + 1 < n && text_[pos_ + 1] == '*') {
      size_t start = pos_;
      int sline = line_, scol = col_of(pos_);
      pos_ += 2;
      for (;;) {
        if (pos_ >= n) fail(start, sline, scol, "unterminated block comment");
        unsigned char d = static_cast<unsigned char>(text_[pos_]);
        if (d == '*' && pos_ + 1 < n && text_[pos_ + 1] == '/') {
          pos_ += 2;
          break;
        }
        if (d == '\n') {
          newline_at(pos_);
          ++pos_;
        } else {
          int len;
          peek_cp(pos_, len);
          pos_ += len;
        }
      }
    } else if (c >= 0x80) {
      int len;
      uint32_t cp = peek_cp(pos_, len);
      if (!(char_class(cp) & kLayout)) break;
      pos_ += len;
    } else {
      break;
    }
    any = true;
  }
  return any;
}

void Lexer::skip_to_clause_end() {
  const size_t n = text_.size();
  while (pos_ < n) {
    unsigned char c = static_cast<unsigned char>(text_[pos_]);
    if (c == '\n') newline_at(pos_);
    ++pos_;
    if (c == '.' && (pos_ >= n || is_ascii_layout(static_cast<unsigned char>(text_[pos_])) || text_[pos_] == '%'))
      return;
  }
}

void Lexer::next(Token& t) {
  t.quoted = false;
  t.int_overflow = false;
  t.text.clear();
  t.ival = 0;
  t.fval = 0.0;
  t.layout_before = skip_layout();
  t.offset = pos_;
  t.line = line_;
  t.col = col_of(pos_);
  const size_t n = text_.size();
  if (pos_ >= n) {
    t.kind = Tok::Eof;
  } else {
    unsigned char c = static_cast<unsigned char>(text_[pos_]);
    switch (c) {
      case '(': case ')': case '[': case ']': case '{': case '}': case ',': case '|':
        t.kind = Tok::Punct;
        t.text.assign(1, static_cast<char>(c));
        ++pos_;
        break;
      case '!': case ';':
        t.kind = Tok::Name;
        t.text.assign(1, static_cast<char>(c));
        ++pos_;
        break;
      case '\'': case '"': case '`':
        lex_quoted(t, static_cast<char>(c));
        break;
      case '.': {
        size_t nx = pos_ + 1;
        bool end = nx >= n || text_[nx] == '%' || is_ascii_layout(static_cast<unsigned char>(text_[nx]));
        if (!end && static_cast<unsigned char>(text_[nx]) >= 0x80) {
          uint32_t cp;
          int len = decode_utf8(text_, nx, cp);
          end = len > 0 && (char_class(cp) & kLayout);
        }
        if (end) {
          t.kind = Tok::End;
          t.text.assign(1, '.');
          ++pos_;
        } else {
          lex_symbol(t);
        }
        break;
      }
      default:
        if (is_digit(c)) {
          lex_number(t);
        } else {
          int len;
          uint32_t cp = peek_cp(pos_, len);
          uint8_t cls = char_class(cp);
          if (cls & kStart) {
            lex_ident(t);
          } else if (cls & kSymbol) {
            lex_symbol(t);
          } else if (cls & kSolo) {
            t.kind = Tok::Name;
            t.text.assign(text_.substr(pos_, len));
            pos_ += len;
          } else {
            fail_here(pos_, "illegal character");
          }
        }
    }
  }
  t.end_offset = pos_;
  t.end_line = line_;
  t.end_col = col_of(pos_);
}

void Lexer::check_len(size_t start, size_t start_line_start, int start_line) const {
  if (pos_ - start > opts_.max_token_bytes)
    fail(start, start_line, static_cast<int>(start - start_line_start) + 1,
         "token too long (limit " + std::to_string(opts_.max_token_bytes) + " bytes)");
}

void Lexer::lex_ident(Token& t) {
  const size_t start = pos_, n = text_.size();
  uint32_t first;
  int len;
  first = peek_cp(pos_, len);
  pos_ += len;
  while (pos_ < n) {
    unsigned char c = static_cast<unsigned char>(text_[pos_]);
    if (c < 0x80) {
      if (!(kTable[c] & kCont)) break;
      ++pos_;
    } else {
      uint32_t cp = peek_cp(pos_, len);
      if (!(char_class(cp) & kCont)) break;
      pos_ += len;
    }
    if (pos_ - start > opts_.max_token_bytes) check_len(start, line_start_, line_);
  }
  t.kind = is_var_start(first) ? Tok::Var : Tok::Name;
  t.text.assign(text_.substr(start, pos_ - start));
}

void Lexer::lex_symbol(Token& t) {
  const size_t start = pos_, n = text_.size();
  while (pos_ < n) {
    unsigned char c = static_cast<unsigned char>(text_[pos_]);
    int len = 1;
    if (c < 0x80) {
      if (!(kTable[c] & kSymbol)) break;
      if (c == '/' && pos_ > start && pos_ + 1 < n && text_[pos_ + 1] == '*') break;  // a comment starts
    } else {
      uint32_t cp = peek_cp(pos_, len);
      if (!(char_class(cp) & kSymbol)) break;
    }
    pos_ += len;
    if (pos_ - start > opts_.max_token_bytes) check_len(start, line_start_, line_);
  }
  t.kind = Tok::Name;
  t.text.assign(text_.substr(start, pos_ - start));
}

uint32_t Lexer::lex_escape() {
  // pos_ is just past the backslash.
  const size_t bs = pos_ - 1, n = text_.size();
  const int bs_col = col_of(bs);
  if (pos_ >= n) return UINT32_MAX;  // the caller reports the unterminated token
  char c = text_[pos_];
  auto simple = [&](uint32_t v) {
    ++pos_;
    return v;
  };
  switch (c) {
    case 'n': return simple('\n');
    case 't': return simple('\t');
    case 'r': return simple('\r');
    case 'a': return simple(7);
    case 'b': return simple(8);
    case 'f': return simple(12);
    case 'v': return simple(11);
    case 'e': return simple(27);
    case 's': return simple(' ');
    case '0': case '1': case '2': case '3': case '4': case '5': case '6': case '7':
    case 'x': {
      const bool hex = c == 'x';
      if (hex) ++pos_;
      uint32_t v = 0;
      size_t digits = 0;
      while (pos_ < n) {
        int d = hex ? hex_value(text_[pos_]) : (text_[pos_] >= '0' && text_[pos_] <= '7' ? text_[pos_] - '0' : -1);
        if (d < 0) break;
        v = v * (hex ? 16 : 8) + static_cast<uint32_t>(d);
        if (v > 0x10FFFF) fail(bs, line_, bs_col, "illegal character code in escape sequence");
        ++pos_;
        ++digits;
      }
      if (digits == 0) fail(bs, line_, bs_col, "illegal \\x escape sequence (no hexadecimal digits)");
      if (pos_ < n && text_[pos_] == '\\') ++pos_;  // the closing backslash (optional, as in SWI-Prolog)
      if (v >= 0xD800 && v <= 0xDFFF) fail(bs, line_, bs_col, "illegal character code in escape sequence");
      return v;
    }
    case 'u': case 'U': {
      const int want = c == 'u' ? 4 : 8;
      ++pos_;
      uint32_t v = 0;
      for (int k = 0; k < want; ++k) {
        int d = pos_ < n ? hex_value(text_[pos_]) : -1;
        if (d < 0) fail(bs, line_, bs_col, std::string("illegal \\") + c + " escape sequence");
        v = v * 16 + static_cast<uint32_t>(d);
        ++pos_;
      }
      if (v > 0x10FFFF || (v >= 0xD800 && v <= 0xDFFF))
        fail(bs, line_, bs_col, "illegal character code in escape sequence");
      return v;
    }
    case '\\': case '\'': case '"': case '`':
      return simple(static_cast<unsigned char>(c));
    case '\n':
      newline_at(pos_);
      ++pos_;
      return UINT32_MAX - 1;  // line continuation: nothing
    default: {
      std::string shown;
      if (static_cast<unsigned char>(c) >= 0x20 && static_cast<unsigned char>(c) < 0x7F) shown = std::string(" '\\") + c + "'";
      fail(bs, line_, bs_col, "undefined escape sequence" + shown);
    }
  }
}

void Lexer::lex_quoted(Token& t, char q) {
  const size_t start = pos_, start_ls = line_start_, n = text_.size();
  const int sline = line_, scol = col_of(pos_);
  const char* what = q == '\'' ? "unterminated quoted atom" : q == '"' ? "unterminated string" : "unterminated back-quoted string";
  ++pos_;
  for (;;) {
    if (pos_ >= n) fail(start, sline, scol, what);
    unsigned char c = static_cast<unsigned char>(text_[pos_]);
    if (c == static_cast<unsigned char>(q)) {
      if (pos_ + 1 < n && text_[pos_ + 1] == q) {
        t.text += q;
        pos_ += 2;
      } else {
        ++pos_;
        break;
      }
    } else if (c == '\\') {
      ++pos_;
      uint32_t cp = lex_escape();
      if (cp == UINT32_MAX) fail(start, sline, scol, what);
      if (cp != UINT32_MAX - 1) append_utf8(t.text, cp);
    } else if (c == '\n') {
      newline_at(pos_);
      t.text += '\n';
      ++pos_;
    } else if (c < 0x80) {
      if (c == 0) fail_here(pos_, "NUL byte");
      t.text += static_cast<char>(c);
      ++pos_;
    } else {
      int len;
      peek_cp(pos_, len);
      t.text.append(text_.substr(pos_, len));
      pos_ += len;
    }
    if (pos_ - start > opts_.max_token_bytes) check_len(start, start_ls, sline);
  }
  t.kind = q == '\'' ? Tok::Name : q == '"' ? Tok::String : Tok::BackQuote;
  t.quoted = true;
}

void Lexer::lex_number(Token& t) {
  const size_t start = pos_, n = text_.size();
  const int scol = col_of(start);
  auto at = [&](size_t k) -> char { return k < n ? text_[k] : '\0'; };
  t.kind = Tok::Int;
  // 0'c character codes
  if (text_[pos_] == '0' && at(pos_ + 1) == '\'') {
    pos_ += 2;
    if (pos_ >= n) fail(start, line_, scol, "unexpected end of file in character code");
    unsigned char c = static_cast<unsigned char>(text_[pos_]);
    uint32_t code;
    if (c == '\\') {
      ++pos_;
      code = lex_escape();
      if (code == UINT32_MAX) fail(start, line_, scol, "unexpected end of file in character code");
      if (code == UINT32_MAX - 1) fail(start, line_, scol, "illegal character code");
    } else if (c == '\'') {
      ++pos_;
      if (at(pos_) == '\'') ++pos_;  // 0''' (ISO); 0'' alone is accepted as SWI-Prolog does
      code = '\'';
    } else {
      int len;
      code = peek_cp(pos_, len);
      if (code < 0x20 || code == 0x7F) fail(start, line_, scol, "illegal character code");
      pos_ += len;
    }
    t.ival = code;
    return;
  }
  // 0x 0o 0b
  if (text_[pos_] == '0' && (at(pos_ + 1) == 'x' || at(pos_ + 1) == 'o' || at(pos_ + 1) == 'b')) {
    const char k = at(pos_ + 1);
    const unsigned base = k == 'x' ? 16 : k == 'o' ? 8 : 2;
    auto digit = [&](char ch) -> int {
      int d = hex_value(ch);
      return d >= 0 && static_cast<unsigned>(d) < base ? d : -1;
    };
    if (digit(at(pos_ + 2)) < 0) fail(start, line_, scol, "illegal number");
    pos_ += 2;
    uint64_t v = 0;
    while (pos_ < n && digit(text_[pos_]) >= 0) {
      uint64_t d = static_cast<uint64_t>(digit(text_[pos_]));
      if (v > (UINT64_MAX - d) / base) t.int_overflow = true;
      v = v * base + d;
      ++pos_;
      check_len(start, line_start_, line_);
    }
    if (v > (uint64_t{1} << 63)) t.int_overflow = true;
    t.ival = v;
    return;
  }
  uint64_t v = 0;
  while (pos_ < n && is_digit(static_cast<unsigned char>(text_[pos_]))) {
    uint64_t d = static_cast<uint64_t>(text_[pos_] - '0');
    if (v > (UINT64_MAX - d) / 10) t.int_overflow = true;
    v = v * 10 + d;
    ++pos_;
    if (pos_ - start > opts_.max_token_bytes) check_len(start, line_start_, line_);
  }
  bool is_float = false, has_exp = false;
  if (at(pos_) == '.' && is_digit(static_cast<unsigned char>(at(pos_ + 1)))) {
    is_float = true;
    ++pos_;
    while (pos_ < n && is_digit(static_cast<unsigned char>(text_[pos_]))) {
      ++pos_;
      if (pos_ - start > opts_.max_token_bytes) check_len(start, line_start_, line_);
    }
  }
  if (at(pos_) == 'e' || at(pos_) == 'E') {
    size_t k = pos_ + 1;
    if (at(k) == '+' || at(k) == '-') ++k;
    if (is_digit(static_cast<unsigned char>(at(k)))) {
      is_float = has_exp = true;
      pos_ = k;
      while (pos_ < n && is_digit(static_cast<unsigned char>(text_[pos_]))) {
        ++pos_;
        if (pos_ - start > opts_.max_token_bytes) check_len(start, line_start_, line_);
      }
    }
  }
  if (!is_float) {
    if (v > (uint64_t{1} << 63)) t.int_overflow = true;
    t.ival = v;
    return;
  }
  std::string_view num = text_.substr(start, pos_ - start);
  t.kind = Tok::Float;
  double d = 0.0;
  auto res = std::from_chars(num.data(), num.data() + num.size(), d, std::chars_format::general);
  if (res.ec == std::errc::result_out_of_range) {
    // Decide between overflow (an error, as in SWI-Prolog) and underflow (0.0).
    size_t dot = num.find('.'), e = num.find_first_of("eE");
    std::string_view mant = num.substr(0, e);
    long mag;
    size_t first_nz = mant.find_first_not_of("0.");
    if (first_nz == std::string_view::npos) {
      mag = 0;
    } else {
      size_t int_end = dot == std::string_view::npos ? mant.size() : dot;
      mag = first_nz < int_end ? static_cast<long>(int_end - first_nz) : -static_cast<long>(first_nz - int_end - 1);
    }
    long ex = 0;
    if (e != std::string_view::npos) {
      std::string_view es = num.substr(e + 1);
      bool neg = !es.empty() && es[0] == '-';
      if (!es.empty() && (es[0] == '+' || es[0] == '-')) es.remove_prefix(1);
      for (char ch : es) ex = std::min<long>(ex * 10 + (ch - '0'), 100000000L);
      if (neg) ex = -ex;
    }
    if (mag + ex > 0) fail(start, line_, scol, "float overflow");
    d = 0.0;
  } else if (res.ec != std::errc()) {
    fail(start, line_, scol, "illegal number");
  }
  // 1.0Inf, 1.5NaN (SWI-Prolog's syntax for special floats)
  if (!has_exp && n - pos_ >= 3 && (text_.compare(pos_, 3, "Inf") == 0 || text_.compare(pos_, 3, "NaN") == 0) &&
      !(pos_ + 3 < n && (char_class(static_cast<unsigned char>(text_[pos_ + 3])) & kCont))) {
    bool inf = text_[pos_] == 'I';
    pos_ += 3;
    if (inf) {
      d = std::numeric_limits<double>::infinity();
    } else {
      // The NaN's payload is the mantissa of the number written: 1.5NaN is the default quiet NaN.
      uint64_t bits;
      std::memcpy(&bits, &d, sizeof bits);
      bits |= uint64_t{0x7FF} << 52;
      std::memcpy(&d, &bits, sizeof bits);
      if (!std::isnan(d)) fail(start, line_, scol, "numeric constant out of range (1.0NaN is infinite)");
    }
  }
  t.fval = d;
}

}  // namespace strata::logic::lex
