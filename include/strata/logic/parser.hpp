// strata/logic/parser.hpp — reading Prolog text (the subset Popper and ProbLog files use).
//
// Example:
//   strata::logic::OpTable ops;
//   strata::logic::Parser p(text, "bk.pl", ops);
//   while (auto clause = p.next()) { ... clause->term ... }   // throws ParseError
//
// The parser reads one clause (a term followed by `.`) at a time. Directives `:- op(P,T,N)`
// are applied to the OpTable as soon as they are read, so later clauses parse with the new
// operator; every directive is also returned to the caller, who decides what else it means.
//
// Reading follows SWI-Prolog 9, with these choices: `'[]'` and `[]` are the same atom "[]";
// an infix `|` of priority >= 1100 is read as `;` ((a|b) is ;(a,b)); `-` directly followed by a
// number is a negative number (`- 1` is -(1)); arguments and list elements may be operator terms
// of any priority but ','. Every Ast node's `loc` is where its text starts. `?- G` directives are
// returned as `:-(G)`. After a ParseError, next() resumes after the end of the failing clause.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "strata/logic/ast.hpp"

namespace strata::logic {

struct ParseOptions {
  /// Deepest nesting of terms (arguments, operators, brackets) before the parser gives up
  /// with an error instead of exhausting the stack. Lists do not nest per element.
  int max_depth = 10000;
  /// Longest single token (atom, number, string, variable name) in bytes.
  size_t max_token_bytes = 1 << 20;
  /// How "text" is read: as a code list (ISO, the default), a char list, an atom, or a String node.
  enum class DoubleQuotes { Codes, Chars, Atom, String } double_quotes = DoubleQuotes::Codes;
  /// Read `(t,)` as the one-element tuple ','(t), as Popper's bias files (clingo syntax) write
  /// them: `type(empty,(list,)).` When false, the trailing comma is a syntax error.
  bool trailing_comma_tuples = true;
};

/// A clause as read: the term and the names of its variables in order of first appearance.
struct ReadClause {
  Ast term;
  std::vector<std::string> var_names;  ///< named variables (not "_"), first-appearance order
  std::vector<std::string> singletons; ///< named variables that occur once and do not start with "_"
  Location loc;                        ///< where the clause starts
};

class Parser {
 public:
  /// `text` must outlive the parser. `file` names the source in diagnostics.
  Parser(std::string_view text, std::string file, OpTable& ops, ParseOptions opts = {});
  /// The next clause, or nullopt at the end of the text. Throws ParseError.
  std::optional<ReadClause> next();
  /// The 1-based line text at `line`, for diagnostics made later by callers (no newline).
  std::string line_text(int line) const;

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

/// Parses every clause of `text`. Throws ParseError at the first error.
std::vector<ReadClause> parse_program(std::string_view text, const std::string& file, OpTable& ops,
                                      ParseOptions opts = {});

/// Parses a single term given without a final `.` (a query typed on a command line; a trailing
/// `.` is allowed). Throws ParseError.
ReadClause parse_term(std::string_view text, const std::string& file, OpTable& ops, ParseOptions opts = {});

}  // namespace strata::logic
