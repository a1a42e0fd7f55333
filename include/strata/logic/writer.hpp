// strata/logic/writer.hpp — writing terms as SWI-Prolog writes them.
//
// format_term(t, ops) with the default options writes what SWI-Prolog's print/1 (and
// writeq/1) writes: atoms quoted where needed, operators in operator form with SWI's spacing,
// lists in bracket notation, `{}`/1 as braces, floats in the shortest form that reads back the
// same, '$VAR'(N) as a variable name (A, B, ..., Z, A1, ...).
#pragma once

#include <string>

#include "strata/logic/ast.hpp"

namespace strata::logic {

struct WriteOptions {
  bool quoted = true;          ///< writeq/print (true) or write (false)
  bool ignore_ops = false;     ///< write_canonical-style functional notation
  bool numbervars = true;      ///< '$VAR'(N) written as a variable name
  int max_depth = 0;           ///< 0: unlimited
};

/// Writes `t`. Variables are written by name as they appear in the AST (the engine names
/// unbound variables `_G123`, `_123` or as it chooses before calling this).
std::string format_term(const Ast& t, const OpTable& ops, const WriteOptions& opts = {});

/// Writes an atom as writeq would (quoted when needed).
std::string format_atom(const std::string& name, bool quoted = true);

}  // namespace strata::logic
