// src/ilp/prolog_reader.hpp — reading Prolog files as SWI-Prolog's consult does (internal).
//
// Popper reads bk.pl and exs.pl with SWI-Prolog, which reports a syntax error and goes on
// after the end of the offending clause. read_clauses() does the same over strata's parser:
// `each` gets every clause read; each syntax error becomes a warning diagnostic (file:line:col,
// source line, caret) in `warnings` and reading resumes after the next end token ('.' followed
// by layout). Without `warnings` (null) the first syntax error is thrown as logic::ParseError.
#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "strata/logic/parser.hpp"

namespace strata::ilp::detail {

void read_clauses(std::string_view text, const std::string& file, logic::OpTable& ops, const logic::ParseOptions& po,
                  const std::function<void(logic::ReadClause&, const logic::Parser&)>& each,
                  std::vector<std::string>* warnings);

}  // namespace strata::ilp::detail
