// strata/logic/ast.hpp — the located, owning term tree produced by the parser.
//
// The AST is the first of strata's two term layers: it owns its strings, carries a source
// Location on every node and is what diagnostics and the writer work on. Execution uses the
// engine's compact cells (strata/logic/engine.hpp); the engine converts between the two.
//
// Lists are a node kind of their own (elements plus an optional tail) rather than nested
// '[|]'/2 compounds, so that a list of a million elements is a flat vector: building,
// writing and destroying it never recurses on the list's length.
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "strata/logic/error.hpp"
#include "strata/logic/location.hpp"

namespace strata::logic {


/// One term of the source language.
struct Ast {
  enum class Kind : uint8_t {
    Var,       ///< `name` is the variable's name ("_" for an anonymous variable)
    Atom,      ///< `name` is the atom's text (unquoted)
    Int,       ///< `ival`
    Float,     ///< `fval`
    String,    ///< `name` holds the characters of a double-quoted string (see ParseOptions)
    Compound,  ///< `name`(`args`...), arity >= 1
    List       ///< [`args`... | `tail`]; `tail` empty means the list ends in []
  };

  Kind kind = Kind::Atom;
  std::string name;
  int64_t ival = 0;
  double fval = 0.0;
  std::vector<Ast> args;            ///< compound arguments, or list elements
  std::unique_ptr<Ast> tail;        ///< List only: the tail when it is not []
  Location loc;

  Ast() = default;
  Ast(const Ast& o);
  Ast& operator=(const Ast& o);
  Ast(Ast&&) noexcept = default;
  Ast& operator=(Ast&&) noexcept = default;
  ~Ast() = default;

  static Ast var(std::string n, Location l = {});
  static Ast atom(std::string n, Location l = {});
  static Ast integer(int64_t v, Location l = {});
  static Ast real(double v, Location l = {});
  static Ast string(std::string s, Location l = {});
  static Ast compound(std::string n, std::vector<Ast> a, Location l = {});
  static Ast list(std::vector<Ast> elems, std::unique_ptr<Ast> tail = nullptr, Location l = {});

  bool is_atom(std::string_view n) const { return kind == Kind::Atom && name == n; }
  bool is_compound(std::string_view n, size_t arity) const {
    return kind == Kind::Compound && name == n && args.size() == arity;
  }
  /// True for [] written as an atom or as an empty List node.
  bool is_nil() const { return (kind == Kind::Atom && name == "[]") || (kind == Kind::List && args.empty() && !tail); }
  size_t arity() const { return kind == Kind::Compound ? args.size() : 0; }
  /// True when no variable occurs in it.
  bool is_ground() const;
};

/// Operator types of ISO Prolog.
enum class OpType : uint8_t { xfx, xfy, yfx, fy, fx, xf, yf };

/// A table of operators, per parser/engine (never process-global). Starts with the standard
/// operators of SWI-Prolog that Popper and ProbLog files use, ProbLog's `::` and clpfd's `#=`
/// family included.
class OpTable {
 public:
  struct Def {
    int priority = 0;  ///< 0 means "not an operator of this class"
    OpType type = OpType::xfx;
  };
  OpTable();  ///< the standard table
  /// Adds, replaces or (priority 0) removes an operator, as op/3 does.
  void add(int priority, OpType type, const std::string& name);
  /// The prefix / infix / postfix definition of `name`, priority 0 when there is none.
  Def prefix(const std::string& name) const;
  Def infix(const std::string& name) const;
  Def postfix(const std::string& name) const;
  bool is_op(const std::string& name) const;

 private:
  struct Entry {
    Def pre, in, post;
  };
  std::vector<std::pair<std::string, Entry>> entries_;  // sorted by name
  Entry* find(const std::string& name);
  const Entry* find(const std::string& name) const;
};

/// An error in a program text: where, and what. `what()` gives the full diagnostic in the
/// compiler form `file:line:col: error: message`, then the offending source line and a caret.
class ParseError : public Error {
 public:
  ParseError(Location loc, std::string message, std::string source_line);
  const Location& location() const { return loc_; }
  const std::string& message() const { return message_; }
  const std::string& source_line() const { return source_line_; }

 private:
  Location loc_;
  std::string message_;
  std::string source_line_;
};

/// Formats a diagnostic: "file:line:col: error: message\n  source line\n  ^\n" (the caret line
/// only when the source line is known). `severity` is "error", "warning" or "note".
std::string format_diagnostic(const Location& loc, std::string_view severity, std::string_view message,
                              std::string_view source_line);

}  // namespace strata::logic
