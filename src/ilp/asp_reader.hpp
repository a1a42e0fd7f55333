// src/ilp/asp_reader.hpp — a reader for the subset of clingo's input language that Popper's bias
// files use (internal to strata::ilp).
//
// Popper hands bias.pl to clingo, so bias files are ASP text, not Prolog: one-element tuples
// `(in,)`, `!=`, `not`, `#count{V : ...} != 1`, ranges `1..N`, and rules over bias facts.
// This reader turns such a text into statements (facts, rules, constraints, directives) made of
// AspTerm trees; src/ilp/bias.cpp gives them their meaning. It knows nothing of Popper.
//
// Example:
//   auto prog = read_asp("head_pred(f,1).\ntype(f,(list,)).\n", "bias.pl");
//   prog.statements[1].head.args[1]   // the tuple (list,), kind Tuple with one element
//
// Errors: throws AspSyntaxError (a ParseError: file:line:col, source line and caret).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "strata/logic/ast.hpp"

namespace strata::ilp::detail {

/// A term of clingo's language: constants and functions (`a`, `f(x)`), integers, variables,
/// tuples `(a,b)` / `(a,)`, strings, arithmetic `X+1`, ranges `1..N`, and (inside bodies only)
/// aggregates `#count{Terms : Conditions}`.
struct AspTerm {
  enum class Kind : uint8_t { Func, Int, Var, Tuple, Str, BinOp, Neg, Aggregate };
  Kind kind = Kind::Func;
  std::string name;            ///< Func: symbol; Var: name ("_" anonymous); BinOp: operator; Aggregate: count/sum/min/max
  int64_t ival = 0;
  std::vector<AspTerm> args;   ///< Func/Tuple elements, BinOp operands, Aggregate: the element terms
  std::vector<struct AspLiteral> conds;  ///< Aggregate only: the conditions after ':'
  int line = 0, col = 0;

  bool is_func(std::string_view n, size_t arity) const {
    return kind == Kind::Func && name == n && args.size() == arity;
  }
  bool is_anon() const { return kind == Kind::Var && name == "_"; }
};

/// A body literal: an atom, `not atom`, or a comparison `lhs OP rhs` (OP among = == != < > <= >=).
struct AspLiteral {
  enum class Kind : uint8_t { Atom, NotAtom, Compare };
  Kind kind = Kind::Atom;
  AspTerm atom;      ///< Atom/NotAtom
  std::string op;    ///< Compare
  AspTerm lhs, rhs;  ///< Compare (either may be an Aggregate)
  int line = 0, col = 0;
};

/// One statement. Fact: head, empty body. Rule: head :- body. Constraint: no head.
/// Directive: `#name ...` (text kept as written, up to its final '.').
struct AspStatement {
  enum class Kind : uint8_t { Fact, Rule, Constraint, Directive, Choice };
  Kind kind = Kind::Fact;
  AspTerm head;
  std::vector<AspLiteral> body;
  std::string directive;  ///< Directive: its name ("show", "defined", "script", ...)
  std::string text;       ///< the statement's source text (for diagnostics)
  int line = 0, col = 0;
};

struct AspProgram {
  std::vector<AspStatement> statements;
  std::shared_ptr<const std::string> file;
};

/// Reads the whole text. `file` names the source in diagnostics.
AspProgram read_asp(std::string_view text, const std::string& file);

/// Writes a term back in clingo syntax (for diagnostics).
std::string asp_to_string(const AspTerm& t);

}  // namespace strata::ilp::detail
