// strata/ilp/bias.hpp — the language bias of a learning task: which clauses may be generated.
//
// A Bias is what Popper's bias.pl declares: the head predicate, the body predicates with their
// argument types and directions, the bounds (variables, body literals, clauses of a recursive
// program) and the flags (recursion, non-Datalog heads, singleton variables), plus the few
// clause-level constraints Popper tasks add in ASP (`:- clause(C), #count{V : var_type(C,V,ex)}
// != 1.` and the like), which strata understands as CountConstraint, LiteralBan and
// required_body_vars.
//
// A Bias can be built in code (staged learning) or read from Popper's bias.pl, which is clingo
// syntax: tuples `type(f,(list,element))`, one-element tuples `direction(empty,(in,))`, rules
// over bias facts such as `body_pred(P,1) :- constant(P,_).`
//
// Example:
//   strata::ilp::Bias b = strata::ilp::parse_bias(
//       "head_pred(f,1).\nbody_pred(p,1).\ntype(f,(t,)).\ntype(p,(t,)).\n", "bias.pl");
//   b.head.name == "f", b.body[0].types == {"t"}
//
// Errors: BiasError naming file:line and the construct; constructs strata does not implement
// (arbitrary ASP constraints, choice rules, #script...) are a BiasError with
// unsupported() true, unless BiasReadOptions::ignore_unsupported, which records them in
// Bias::notes instead (the learner then searches without them).
#pragma once

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "strata/logic/error.hpp"

namespace strata::ilp {

enum class Direction : uint8_t { in, out };

/// A predicate the learner may use: the head predicate or a body predicate.
struct PredSpec {
  std::string name;
  int arity = 0;
  std::vector<std::string> types;     ///< one per argument, or empty when the bias gives none
  std::vector<Direction> directions;  ///< one per argument, or empty when the bias gives none
};

enum class Compare : uint8_t { eq, ne, lt, le, gt, ge };

/// A per-clause count constraint: a clause is rejected when `count OP value` holds, where count
/// is the number of the clause's variables of type `name` (vars_of_type) or of its body literals
/// with predicate `name` (literals_of_pred). Popper's `:- clause(C), #count{V : var_type(C,V,ex)}
/// != 1.` is {vars_of_type, "ex", ne, 1}.
struct CountConstraint {
  enum class Of : uint8_t { vars_of_type, literals_of_pred };
  Of of = Of::vars_of_type;
  std::string name;
  Compare op = Compare::ne;
  int64_t value = 1;
};

/// `:- body_literal(Clause, Pred, Arity, _).`: no body literal of `pred` (any when empty) with
/// `arity` (any when < 0) in the clause with index `clause` (any when < 0). Clause indices follow
/// Popper's generator: 0 is a non-recursive clause (every clause of a non-recursive program, the
/// base case of a recursive one), 1, 2, ... the recursive clauses by increasing size.
struct LiteralBan {
  int clause = -1;
  std::string pred;
  int arity = -1;
};

/// A filter on body literals (Popper's `bad_body/2` rules): true rejects literal `pred(vars)`,
/// where variable 0, 1, ... are the head's arguments in order.
using LiteralFilter = std::function<bool(const std::string& pred, const std::vector<int>& vars)>;

struct Bias {
  PredSpec head;
  std::vector<PredSpec> body;
  int max_vars = 6;       ///< variables per clause, head variables included
  int max_body = 10;      ///< body literals per clause (Popper 5's default)
  int max_clauses = 2;    ///< clauses of a recursive program (Popper's max_clauses); with
                          ///< invention, of the whole program, invented clauses included
  bool recursion = false; ///< enable_recursion: the head predicate may be called in a body
  /// enable_pi: the program may define one invented predicate, `inv1`, and call it (see
  /// learner.hpp, "Predicate invention").
  bool invention = false;
  bool non_datalog = false;       ///< head variables need not occur in the body
  bool allow_singletons = false;  ///< body-only variables may occur once
  std::vector<CountConstraint> count_constraints;
  std::vector<int> required_body_vars;  ///< `:- not body_var(_,K).`: variable K occurs in the body
  std::vector<LiteralBan> literal_bans;
  LiteralFilter bad_literal;            ///< may be empty
  std::vector<std::string> notes;       ///< constructs ignored under ignore_unsupported

  /// Checks the bias: arities, type and direction lists, bounds. Throws BiasError.
  void validate() const;
};

class BiasError : public Error {
 public:
  BiasError(std::string message, bool unsupported = false, std::string construct = {})
      : Error(message), unsupported_(unsupported), construct_(std::move(construct)) {}
  /// True when the input is well-formed but uses a construct strata does not implement.
  bool unsupported() const { return unsupported_; }
  /// The construct, as written (for unsupported ones).
  const std::string& construct() const { return construct_; }

 private:
  bool unsupported_;
  std::string construct_;
};

struct BiasReadOptions {
  bool ignore_unsupported = false;
};

/// Reads a bias in Popper's syntax. `file` names the text in diagnostics. Throws BiasError (and
/// logic::ParseError for syntax errors).
Bias parse_bias(std::string_view text, const std::string& file, const BiasReadOptions& opts = {});

}  // namespace strata::ilp
