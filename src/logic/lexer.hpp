// lexer.hpp — tokens of Prolog text, and the character classes shared by the lexer and the writer.
//
// Internal to strata::logic (not installed). The lexer works on UTF-8 text, one token at a time,
// without recursion; every error is a ParseError located at the offending character.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "strata/logic/ast.hpp"
#include "strata/logic/parser.hpp"

namespace strata::logic::lex {

// Character class flags (as SWI-Prolog's reader classifies characters).
enum : uint8_t {
  kStart = 1,    // may start an identifier (an atom, or a variable when kUpper is also set)
  kUpper = 2,    // upper case (or '_'): an identifier starting with it is a variable
  kCont = 4,     // may continue an identifier (letters, digits, '_', combining marks)
  kSymbol = 8,   // symbol character: + - * / \ ^ < > = ~ : . ? @ # & $ and Unicode P*/S*
  kSolo = 16,    // a token on its own: ! ; and a few Latin-1 characters
  kLayout = 32,  // white space
  kEscape = 64,  // written as an escape sequence inside quotes
};

/// Flags of a code point >= U+0100 (generated table, lexer_unicode.cpp).
uint8_t wide_char_class(uint32_t cp);
/// Flags of any code point.
uint8_t char_class(uint32_t cp);

inline bool is_digit(uint32_t c) { return c >= '0' && c <= '9'; }
inline bool is_symbol_char(uint32_t c) { return (char_class(c) & kSymbol) != 0; }
inline bool is_ident_cont(uint32_t c) { return (char_class(c) & kCont) != 0; }
inline bool is_atom_start(uint32_t c) { return (char_class(c) & (kStart | kUpper)) == kStart; }
inline bool is_var_start(uint32_t c) { return (char_class(c) & (kStart | kUpper)) == (kStart | kUpper); }

/// Decodes one UTF-8 sequence at s[i]. Returns its length (1..4), or 0 when it is invalid
/// (overlong, surrogate, beyond U+10FFFF or truncated).
int decode_utf8(std::string_view s, size_t i, uint32_t& cp);
void append_utf8(std::string& out, uint32_t cp);

enum class Tok : uint8_t {
  Name,       // atom text (unquoted or quoted)
  Var,        // variable name
  Int,        // magnitude in `ival` (may be 2^63, for -9223372036854775808)
  Float,      // `fval`
  String,     // "..." contents, UTF-8
  BackQuote,  // `...` contents, UTF-8
  Punct,      // one of ( ) [ ] { } , |
  End,        // the clause-ending '.'
  Eof
};

struct Token {
  Tok kind = Tok::Eof;
  bool quoted = false;         // Name from a quoted atom
  bool layout_before = false;  // layout or a comment precedes the token
  bool int_overflow = false;   // Int does not fit in 64 bits (magnitude > 2^63)
  std::string text;
  uint64_t ival = 0;
  double fval = 0.0;
  size_t offset = 0;  // byte offset of the first character
  int line = 1, col = 1;
  size_t end_offset = 0;  // just past the last character
  int end_line = 1, end_col = 1;

  bool is_punct(char c) const { return kind == Tok::Punct && text.size() == 1 && text[0] == c; }
};

class Lexer {
 public:
  Lexer(std::string_view text, std::shared_ptr<const std::string> file, const ParseOptions& opts);

  /// Reads the next token into `t` (reusing its storage). Throws ParseError.
  void next(Token& t);

  /// Skips to just past the next clause-ending '.' without tokenizing (used to recover after an
  /// error; never throws).
  void skip_to_clause_end();

  bool at_eof() const { return pos_ >= text_.size(); }
  size_t pos() const { return pos_; }

  Location loc(int line, int col) const { return Location{file_, line, col}; }
  /// The text of the line containing byte `offset` (without its newline).
  std::string line_at(size_t offset) const;

  [[noreturn]] void fail(size_t offset, int line, int col, const std::string& msg) const;

 private:
  std::string_view text_;
  std::shared_ptr<const std::string> file_;
  ParseOptions opts_;
  size_t pos_ = 0;
  size_t line_start_ = 0;
  size_t bom_ = 0;  // length of a byte order mark at the start of the text
  int line_ = 1;

  int col_of(size_t off) const { return static_cast<int>(off - line_start_) + 1; }
  [[noreturn]] void fail_here(size_t off, const std::string& msg) const { fail(off, line_, col_of(off), msg); }
  uint32_t peek_cp(size_t at, int& len) const;  // throws on invalid UTF-8 / NUL
  void newline_at(size_t off) {
    ++line_;
    line_start_ = off + 1;
  }
  bool skip_layout();  // returns whether anything was skipped
  void check_len(size_t start, size_t start_line_start, int start_line) const;
  void lex_number(Token& t);
  void lex_quoted(Token& t, char q);
  // After a backslash: the code point, UINT32_MAX at end of text, UINT32_MAX - 1 for a line continuation.
  uint32_t lex_escape();
  void lex_ident(Token& t);
  void lex_symbol(Token& t);
};

}  // namespace strata::logic::lex
