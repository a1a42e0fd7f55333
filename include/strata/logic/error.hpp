// strata/logic/error.hpp — the one error vocabulary of every layer.
//
// Every error strata's library throws derives from strata::Error: `what()` is the whole
// message, ready to print; `location()` says where in a source text the error arose, when that
// is known (a program clause, a query given on the command line, a line of a JSON file), so
// that a caller can point at it without parsing the message. Each layer keeps its own class
// (logic::ParseError, prob::ProbLogError, plan::PlanError, perception::PerceptionError, ...) so
// that a caller can catch one layer's errors, and strata::Error catches them all.
//
// A hit limit is always strata::LimitExceeded, whichever layer's limit it was (the engine's
// steps, depth, time and memory; the BDD package's node budget and deadline): `limit()` names it
// with one of the words "time", "steps", "depth", "memory", "nodes", and `value()` is the limit's
// value where one applies (steps, nodes, bytes, milliseconds; 0 otherwise).
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include "strata/logic/location.hpp"

namespace strata {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message, std::optional<logic::Location> where = std::nullopt)
      : std::runtime_error(message), where_(std::move(where)) {}
  /// Where the error arose in a source text, when known.
  const std::optional<logic::Location>& location() const noexcept { return where_; }

 private:
  std::optional<logic::Location> where_;
};

class LimitExceeded : public Error {
 public:
  LimitExceeded(std::string limit, const std::string& message, uint64_t value = 0)
      : Error(message), limit_(std::move(limit)), value_(value) {}
  /// "time", "steps", "depth", "memory" or "nodes".
  const std::string& limit() const noexcept { return limit_; }
  uint64_t value() const noexcept { return value_; }

 private:
  std::string limit_;
  uint64_t value_ = 0;
};

}  // namespace strata
