// parser_fuzz.cpp — libFuzzer target: arbitrary bytes through the parser and the writer.
//
// Any input must either parse or fail with a ParseError; nothing else may escape, crash, leak or
// hit undefined behaviour. For what parses, the canonical (ignore_ops) writing of every clause
// must read back as the same term, and so must the print/1 writing, except where SWI-Prolog's
// writer itself is ambiguous (see swi_ambiguous) or the parser deliberately differs ('|').
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "strata/logic/parser.hpp"
#include "strata/logic/writer.hpp"

using namespace strata::logic;

namespace {

std::string canonical(const Ast& t, const OpTable& ops) {
  WriteOptions o;
  o.ignore_ops = true;
  o.numbervars = false;
  return format_term(t, ops, o);
}

// Terms whose print/1 form does not read back as themselves: an xfy (or fy) operator of
// priority P over a yfx (or yf) operator term of the same priority, which SWI-Prolog writes
// without brackets and reads the other way round; '.'(A,B), which SWI-Prolog writes A.B (5.5 for
// '.'(5,5)); '|'(A,B), which the parser reads as ';'; and names that are postfix as well as
// infix or prefix operators (which ISO forbids).
bool swi_ambiguous(const Ast& t, const OpTable& ops) {
  if (t.kind == Ast::Kind::Atom || t.kind == Ast::Kind::Compound) {
    if (ops.postfix(t.name).priority > 0 && (ops.infix(t.name).priority > 0 || ops.prefix(t.name).priority > 0))
      return true;
  }
  if (t.kind == Ast::Kind::List) {
    for (const Ast& e : t.args)
      if (swi_ambiguous(e, ops)) return true;
    return t.tail && swi_ambiguous(*t.tail, ops);
  }
  if (t.kind != Ast::Kind::Compound) return false;
  if (t.is_compound("|", 2) || t.is_compound(".", 2)) return true;
  auto left_assoc_of = [&](const Ast& a, int p) {
    if (a.kind != Ast::Kind::Compound) return false;
    OpTable::Def in = ops.infix(a.name), post = ops.postfix(a.name);
    return (a.args.size() == 2 && in.priority == p && in.type == OpType::yfx) ||
           (a.args.size() == 1 && ops.prefix(a.name).priority == 0 && post.priority == p && post.type == OpType::yf);
  };
  if (t.args.size() == 2) {
    OpTable::Def in = ops.infix(t.name);
    if (in.priority > 0 && in.type == OpType::xfy && left_assoc_of(t.args[1], in.priority)) return true;
  }
  if (t.args.size() == 1) {
    OpTable::Def pre = ops.prefix(t.name);
    if (pre.priority > 0 && pre.type == OpType::fy && left_assoc_of(t.args[0], pre.priority)) return true;
  }
  for (const Ast& a : t.args)
    if (swi_ambiguous(a, ops)) return true;
  return false;
}

void check_round_trip(const Ast& t, OpTable& ops) {
  const std::string c = canonical(t, ops);
  ParseOptions po;
  po.max_token_bytes = SIZE_MAX;  // escapes can make a written token longer than the read one
  po.double_quotes = ParseOptions::DoubleQuotes::String;
  ReadClause back = parse_term(c, "canonical", ops, po);  // a ParseError here escapes: a bug
  if (canonical(back.term, ops) != c) __builtin_trap();
  WriteOptions wo;
  wo.numbervars = false;
  const std::string printed = format_term(t, ops, wo);  // print/1 style
  if (!swi_ambiguous(t, ops)) {
    ReadClause again = parse_term(printed, "printed", ops, po);
    if (canonical(again.term, ops) != c) __builtin_trap();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  // Sanitizers make stack frames several times larger: stay well inside the default stack.
  ParseOptions po;
  po.max_depth = 1500;
  po.double_quotes = ParseOptions::DoubleQuotes::String;
  {
    OpTable ops;
    Parser p(text, "fuzz.pl", ops, po);
    for (int errors = 0; errors < 64;) {  // keep reading after errors, as a REPL would
      try {
        auto clause = p.next();
        if (!clause) break;
        check_round_trip(clause->term, ops);
      } catch (const ParseError& e) {
        (void)e.what();
        ++errors;
      }
    }
  }
  {
    OpTable ops;
    ParseOptions codes = po;
    codes.double_quotes = ParseOptions::DoubleQuotes::Codes;
    try {
      ReadClause rc = parse_term(text, "term", ops, codes);
      (void)format_term(rc.term, ops);
    } catch (const ParseError& e) {
      (void)e.what();
    }
  }
  return 0;
}
