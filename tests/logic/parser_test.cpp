// parser_test.cpp — reading Prolog text: syntax, operators, directives, errors and limits.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "strata/logic/parser.hpp"
#include "strata/logic/writer.hpp"

namespace strata::logic {
namespace {

// The term in functional notation (write_canonical style), to check structure.
std::string canon(const Ast& t, const OpTable& ops) {
  WriteOptions o;
  o.ignore_ops = true;
  o.numbervars = false;
  return format_term(t, ops, o);
}

std::string read1(const std::string& text, ParseOptions po = {}) {
  OpTable ops;
  return canon(parse_term(text, "t", ops, po).term, ops);
}

ParseError error_of(const std::string& text, ParseOptions po = {}) {
  OpTable ops;
  try {
    parse_program(text, "err.pl", ops, po);
  } catch (const ParseError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for: " << text;
  return ParseError(Location{}, "none", "");
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

TEST(Parser, FactsAndRules) {
  OpTable ops;
  auto cs = parse_program("p(a).\nq(X) :-\n  p(X), \\+ r(X).\n", "bk.pl", ops);
  ASSERT_EQ(cs.size(), 2u);
  EXPECT_EQ(canon(cs[0].term, ops), "p(a)");
  EXPECT_EQ(canon(cs[1].term, ops), ":-(q(X),','(p(X),\\+(r(X))))");
  EXPECT_EQ(cs[1].loc.line, 2);
  EXPECT_EQ(cs[1].loc.col, 1);
  EXPECT_EQ(cs[1].loc.file_name(), "bk.pl");
  EXPECT_EQ(cs[1].var_names, std::vector<std::string>{"X"});
  EXPECT_TRUE(cs[1].singletons.empty());
  // Locations: every node knows where its text starts.
  const Ast& body = cs[1].term.args[1];
  EXPECT_EQ(body.loc.line, 3);
  EXPECT_EQ(body.loc.col, 3);
  EXPECT_EQ(body.args[1].loc.col, 9);
  EXPECT_EQ(body.args[1].args[0].loc.col, 12);
}

TEST(Parser, VariablesAndSingletons) {
  OpTable ops;
  auto cs = parse_program("f(X, Y, _Z, _, X, _) :- g(W, _Z).", "v.pl", ops);
  ASSERT_EQ(cs.size(), 1u);
  EXPECT_EQ(cs[0].var_names, (std::vector<std::string>{"X", "Y", "_Z", "W"}));
  EXPECT_EQ(cs[0].singletons, (std::vector<std::string>{"Y", "W"}));
  const Ast& head = cs[0].term.args[0];
  EXPECT_EQ(head.args[3].kind, Ast::Kind::Var);
  EXPECT_EQ(head.args[3].name, "_");
  EXPECT_EQ(head.args[5].name, "_");
  auto one = parse_program("p(_Single).", "v.pl", ops);
  EXPECT_TRUE(one[0].singletons.empty());
}

TEST(Parser, Directives) {
  OpTable ops;
  auto cs = parse_program(":- dynamic foo/1, bar/2.\n?- main.\n:- initialization(main).\n", "d.pl", ops);
  ASSERT_EQ(cs.size(), 3u);
  EXPECT_EQ(canon(cs[0].term, ops), ":-(dynamic(','(/(foo,1),/(bar,2))))");
  EXPECT_EQ(canon(cs[1].term, ops), ":-(main)");
  EXPECT_EQ(canon(cs[2].term, ops), ":-(initialization(main))");
}

TEST(Parser, OpDirectivesApplyImmediately) {
  OpTable ops;
  auto cs = parse_program(
      ":- op(700, xfx, ===>).\n"
      "a ===> b.\n"
      ":- op(200, xfy, [++, --]), op(100, fy, ~).\n"
      "x ++ ~ y -- z.\n"
      ":- module(m, [p/1, op(650, xfx, in_set)]).\n"
      "q :- X in_set Y.\n",
      "ops.pl", ops);
  ASSERT_EQ(cs.size(), 6u);
  EXPECT_EQ(canon(cs[1].term, ops), "===>(a,b)");
  EXPECT_EQ(canon(cs[3].term, ops), "++(x,--(~(y),z))");
  EXPECT_EQ(canon(cs[5].term, ops), ":-(q,in_set(X,Y))");
  EXPECT_EQ(ops.infix("===>").priority, 700);
  // Removing an operator.
  parse_program(":- op(0, xfx, ===>).", "ops.pl", ops);
  EXPECT_FALSE(ops.is_op("===>"));
  EXPECT_THROW(parse_program("a ===> b.", "ops.pl", ops), ParseError);
}

TEST(Parser, BadOpDirectives) {
  EXPECT_EQ(error_of(":- op(1201, xfx, foo).").message(), "op/3: the priority must be an integer between 0 and 1200");
  EXPECT_EQ(error_of(":- op(700, xxx, foo).").message(),
            "op/3: the operator type must be one of xfx, xfy, yfx, fy, fx, xf, yf");
  EXPECT_EQ(error_of(":- op(700, xfx, f(x)).").message(), "op/3: the operator name must be an atom or a list of atoms");
  EXPECT_EQ(error_of(":- op(700, xfx, [a, 1]).").message(), "op/3: the operator name must be an atom");
  EXPECT_EQ(error_of(":- op(700, xfx, ',').").message(), "op/3: the operator ',' cannot be changed");
  EXPECT_EQ(error_of(":- op(700, xfx, '|').").message(), "op/3: '|' can only be an infix operator of priority 1001 or more");
  ParseError e = error_of("a.\n:- op(700, xfx,\n  f(x)).");
  EXPECT_EQ(e.location().line, 3);
  EXPECT_EQ(e.location().col, 3);
}

TEST(Parser, Integers) {
  EXPECT_EQ(read1("42"), "42");
  EXPECT_EQ(read1("0'a"), "97");
  EXPECT_EQ(read1("0' "), "32");
  EXPECT_EQ(read1("0'\\n"), "10");
  EXPECT_EQ(read1("0'''"), "39");
  EXPECT_EQ(read1("0''"), "39");
  EXPECT_EQ(read1("0'\\x41\\"), "65");
  EXPECT_EQ(read1("0'é"), "233");
  EXPECT_EQ(read1("0x1F"), "31");
  EXPECT_EQ(read1("0o17"), "15");
  EXPECT_EQ(read1("0b101"), "5");
  EXPECT_EQ(read1("9223372036854775807"), "9223372036854775807");
  EXPECT_EQ(read1("-9223372036854775808"), "-9223372036854775808");
  EXPECT_EQ(error_of("X = 9223372036854775808.").message(), "integer too large (does not fit in 64 bits)");
  EXPECT_EQ(error_of("X = 99999999999999999999999.").message(), "integer too large (does not fit in 64 bits)");
  EXPECT_EQ(error_of("X = 0x.").message(), "illegal number");
}

TEST(Parser, NegativeNumbersAndPrefixMinus) {
  EXPECT_EQ(read1("-1"), "-1");
  EXPECT_EQ(read1("- 1"), "-(1)");
  EXPECT_EQ(read1("-(1)"), "-(1)");
  EXPECT_EQ(read1("- (1)"), "-(1)");
  EXPECT_EQ(read1("-(-(1))"), "-(-(1))");
  EXPECT_EQ(read1("- -1"), "-(-1)");
  EXPECT_EQ(read1("-1.5"), "-1.5");
  EXPECT_EQ(read1("-0x10"), "-16");
  EXPECT_EQ(read1("a-1"), "-(a,1)");
  EXPECT_EQ(read1("a - -1"), "-(a,-1)");
  EXPECT_EQ(read1("a- (-1)"), "-(a,-1)");
  EXPECT_EQ(read1("-2^2"), "^(-2,2)");
  EXPECT_EQ(read1("- 2^2"), "-(^(2,2))");
  EXPECT_EQ(read1("-(1,2)"), "-(1,2)");
  EXPECT_EQ(read1("-a"), "-(a)");
  EXPECT_EQ(read1("- - a"), "-(-(a))");
  EXPECT_EQ(read1("'-'1"), "-(1)");  // only an unquoted '-' makes a negative number
}

TEST(Parser, Floats) {
  EXPECT_EQ(read1("1.5"), "1.5");
  EXPECT_EQ(read1("1.0e10"), "10000000000.0");
  EXPECT_EQ(read1("1.5E-3"), "0.0015");
  EXPECT_EQ(read1("1e10"), "10000000000.0");
  EXPECT_EQ(read1("1.0e+2"), "100.0");
  EXPECT_EQ(read1("1.0Inf"), "1.0Inf");
  EXPECT_EQ(read1("-1.0Inf"), "-1.0Inf");
  EXPECT_EQ(read1("1.5NaN"), "1.5NaN");
  EXPECT_EQ(read1("1e-400"), "0.0");
  EXPECT_EQ(error_of("X = 1e400.").message(), "float overflow");
  EXPECT_EQ(read1("X = 1.e"), "=(X,'.'(1,e))");  // `1.e` is 1 '.' e, as in SWI-Prolog
  EXPECT_THROW(read1("1e"), ParseError);
}

TEST(Parser, QuotedAtomsAndEscapes) {
  OpTable ops;
  auto name = [&](const std::string& text) { return parse_term(text, "q", ops).term.name; };
  EXPECT_EQ(name("'it''s'"), "it's");
  EXPECT_EQ(name("'\\n'"), "\n");
  EXPECT_EQ(name("'\\\\'"), "\\");
  EXPECT_EQ(name("'\\x41\\'"), "A");
  EXPECT_EQ(name("'\\x41'"), "A");
  EXPECT_EQ(name("'\\101\\'"), "A");
  EXPECT_EQ(name("'\\u00e9'"), "é");
  EXPECT_EQ(name("'\\U0001F600'"), "\xF0\x9F\x98\x80");
  EXPECT_EQ(name("'a\\\nb'"), "ab");
  EXPECT_EQ(name("'a\nb'"), "a\nb");
  EXPECT_EQ(name("'\\t\\a\\b\\f\\v\\r\\e\\s\\'\\\"\\`'"), "\t\a\b\f\v\r\x1b '\"`");
  EXPECT_EQ(name("'\\0\\'"), std::string(1, '\0'));
  EXPECT_EQ(name("'hello world'"), "hello world");
  EXPECT_EQ(name("''"), "");
  EXPECT_EQ(read1("`ab`"), "[97,98]");
  EXPECT_EQ(error_of("X = '\\z'.").message(), "undefined escape sequence '\\z'");
  EXPECT_EQ(error_of("X = '\\u00'.").message(), "illegal \\u escape sequence");
  EXPECT_EQ(error_of("X = '\\x110000\\'.").message(), "illegal character code in escape sequence");
}

TEST(Parser, DoubleQuotes) {
  ParseOptions po;
  EXPECT_EQ(read1("\"ab\"", po), "[97,98]");
  EXPECT_EQ(read1("\"\"", po), "[]");
  EXPECT_EQ(read1("\"é\"", po), "[233]");
  po.double_quotes = ParseOptions::DoubleQuotes::Chars;
  EXPECT_EQ(read1("\"aé\"", po), "[a,é]");
  po.double_quotes = ParseOptions::DoubleQuotes::Atom;
  EXPECT_EQ(read1("\"a b\"", po), "'a b'");
  po.double_quotes = ParseOptions::DoubleQuotes::String;
  OpTable ops;
  Ast s = parse_term("\"a\\n\"\"b\"", "s", ops, po).term;
  EXPECT_EQ(s.kind, Ast::Kind::String);
  EXPECT_EQ(s.name, "a\n\"b");
}

TEST(Parser, ListsAndCurlyTerms) {
  OpTable ops;
  EXPECT_EQ(read1("[a,b|T]"), "[a,b|T]");
  EXPECT_EQ(read1("[a|[b|[c]]]"), "[a,b,c]");
  EXPECT_EQ(read1("[a|[]]"), "[a]");
  EXPECT_EQ(read1("[ ]"), "[]");
  EXPECT_EQ(read1("'[]'"), "[]");
  EXPECT_EQ(read1("{}"), "{}");
  EXPECT_EQ(read1("{a,b}"), "{','(a,b)}");
  EXPECT_EQ(read1("'{}'(x)"), "{x}");
  EXPECT_EQ(read1("[](a)"), "[](a)");
  EXPECT_EQ(read1("'[|]'(a,[])"), "[a]");
  Ast l = parse_term("[a|[b|[c|T]]]", "l", ops).term;
  ASSERT_EQ(l.kind, Ast::Kind::List);
  EXPECT_EQ(l.args.size(), 3u);
  ASSERT_TRUE(l.tail);
  EXPECT_EQ(l.tail->kind, Ast::Kind::Var);
  EXPECT_TRUE(parse_term("[]", "l", ops).term.is_nil());
  EXPECT_EQ(read1("[a:-b, (c,d)]"), "[:-(a,b),','(c,d)]");
}

TEST(Parser, OperatorsAsAtoms) {
  EXPECT_EQ(read1("f(+, -)"), "f(+,-)");
  EXPECT_EQ(read1("X = (-)"), "=(X,-)");
  EXPECT_EQ(read1("X = -"), "=(X,-)");
  EXPECT_EQ(read1("[-]"), "[-]");
  EXPECT_EQ(read1("- = a"), "=(-,a)");
  EXPECT_EQ(read1("f(;, '|', ',', !)"), "f(;,'|',',',!)");
  EXPECT_EQ(read1("f(:-)"), "f(:-)");
  EXPECT_EQ(read1("f((:-))"), "f(:-)");
  EXPECT_EQ(read1("- (-)"), "-(-)");
  EXPECT_EQ(read1("\\+ (-)"), "\\+(-)");
  EXPECT_EQ(read1("a = \\+"), "=(a,\\+)");
  EXPECT_EQ(read1("- =(a,b)"), "-(=(a,b))");
  EXPECT_EQ(read1("[a|-]"), "[a|-]");
  EXPECT_EQ(read1("f(dynamic)"), "f(dynamic)");
  EXPECT_EQ(read1("x(=.., \\==, -->)"), "x(=..,\\==,-->)");
}

TEST(Parser, OperatorPriorities) {
  EXPECT_EQ(read1("1-2-3"), "-(-(1,2),3)");
  EXPECT_EQ(read1("1-(2-3)"), "-(1,-(2,3))");
  EXPECT_EQ(read1("1+2*3"), "+(1,*(2,3))");
  EXPECT_EQ(read1("2^3^4"), "^(2,^(3,4))");
  EXPECT_EQ(read1("a:b:c"), ":(a,:(b,c))");
  EXPECT_EQ(read1("(a:-b,c;d->e)"), ":-(a,;(','(b,c),->(d,e)))");
  EXPECT_EQ(read1("a:-b,c;d->e"), ":-(a,;(','(b,c),->(d,e)))");
  EXPECT_EQ(read1("\\+a,b"), "','(\\+(a),b)");
  EXPECT_EQ(read1("\\+ (a,b)"), "\\+(','(a,b))");
  EXPECT_EQ(read1("\\+(a,b)"), "\\+(a,b)");
  EXPECT_EQ(read1("f((a,b))"), "f(','(a,b))");
  EXPECT_EQ(read1("f(a:-b)"), "f(:-(a,b))");  // SWI-Prolog accepts priority > 999 in arguments
  EXPECT_EQ(read1("f(:- a, b)"), "f(:-(a),b)");
  EXPECT_EQ(read1("X is 1 + 2 * 3"), "is(X,+(1,*(2,3)))");
  EXPECT_EQ(read1("a = b, c \\== d"), "','(=(a,b),\\==(c,d))");
  EXPECT_EQ(read1("x mod y rem z"), "rem(mod(x,y),z)");
  EXPECT_EQ(read1("a --> b, {c}"), "-->(a,','(b,{c}))");
  EXPECT_EQ(read1("p :- (a *-> b ; c)"), ":-(p,;(*->(a,b),c))");
  EXPECT_EQ(read1("X #= Y + 1"), "#=(X,+(Y,1))");
  EXPECT_EQ(read1("a #==> b #<== c"), "#<==(#==>(a,b),c)");  // as SWI-Prolog reads it
  EXPECT_EQ(read1("dynamic a/1"), "dynamic(/(a,1))");
  EXPECT_EQ(error_of("a :- b :- c.").message(), "operator priority clash");
  EXPECT_EQ(error_of("x = a = b.").message(), "operator priority clash");
  EXPECT_EQ(error_of("x = \\+ a.").message(), "operator priority clash");
  EXPECT_EQ(error_of("2 ** 3 ** 4.").message(), "operator priority clash");
}

TEST(Parser, ProbLogSyntax) {
  OpTable ops;
  auto cs = parse_program(
      "0.7::a.\n"
      "0.6::a; 0.4::b :- c.\n"
      "P::a(X) :- b(X, P).\n"
      "1/3::a.\n"
      "t(0.5)::burglary.\n"
      "evidence(alarm, true).\n",
      "m.pl", ops);
  ASSERT_EQ(cs.size(), 6u);
  EXPECT_EQ(canon(cs[0].term, ops), "::(0.7,a)");
  EXPECT_EQ(canon(cs[1].term, ops), ":-(;(::(0.6,a),::(0.4,b)),c)");
  EXPECT_EQ(canon(cs[2].term, ops), ":-(::(P,a(X)),b(X,P))");
  EXPECT_EQ(canon(cs[3].term, ops), "::(/(1,3),a)");
  EXPECT_EQ(canon(cs[4].term, ops), "::(t(0.5),burglary)");
  EXPECT_EQ(format_term(cs[1].term, ops), "0.6::a;0.4::b:-c");
}

TEST(Parser, BarIsDisjunctionInBodies) {
  EXPECT_EQ(read1("(a | b)"), ";(a,b)");
  EXPECT_EQ(read1("p :- a | b"), ":-(p,;(a,b))");
  EXPECT_EQ(read1("[a | b]"), "[a|b]");
  EXPECT_EQ(read1("'|'(a, b)"), "'|'(a,b)");
  EXPECT_EQ(error_of("[a|b|c].").message(), "unexpected '|' (expected ']')");
  EXPECT_EQ(error_of("[a|b,c].").message(), "unexpected ',' (expected ']')");
}

TEST(Parser, CommentsAndLayout) {
  OpTable ops;
  auto cs = parse_program(
      "% a comment\n"
      "a. % after\n"
      "/* block\n comment */ b.\n"
      "c.%glued\n"
      "f(/* c */ a, b /* d */).\n"
      "d.\t\n"
      "e(\xC2\xA0x).\n",  // a no-break space is layout
      "c.pl", ops);
  ASSERT_EQ(cs.size(), 6u);
  EXPECT_THROW(parse_program("b /* inside */ (x).", "c.pl", ops), ParseError);  // b (x) is not b(x)
  EXPECT_EQ(canon(cs[3].term, ops), "f(a,b)");
  EXPECT_EQ(canon(cs[5].term, ops), "e(x)");
  ParseError e = error_of("a.\n/* never\nclosed\n");
  EXPECT_EQ(e.message(), "unterminated block comment");
  EXPECT_EQ(e.location().line, 2);
  EXPECT_EQ(e.location().col, 1);
}

// (text, message, line, col) of the first error.
struct ErrorCase {
  const char* text;
  const char* message;
  int line, col;
};

TEST(Parser, ErrorMessagesAndLocations) {
  const ErrorCase cases[] = {
      {"foo(a b).", "operator expected", 1, 7},
      {"a b.", "operator expected", 1, 3},
      {"foo(a) bar.", "operator expected", 1, 8},
      {"a).", "unbalanced ')'", 1, 2},
      {"f(a].", "unbalanced ']' (expected ')')", 1, 4},
      {"[a).", "unbalanced ')' (expected ']')", 1, 3},
      {"x :- ].", "unbalanced ']'", 1, 6},
      {"f(,).", "illegal start of term", 1, 3},
      {"f(a,,b).", "illegal start of term", 1, 5},
      {"[a,].", "illegal start of term", 1, 4},
      {"foo :- .", "unexpected end of clause", 1, 8},
      {"f(a.", "unexpected end of clause (missing ')')", 1, 4},
      {"p :-\n  q", "unexpected end of file in clause (missing '.')", 2, 4},
      {"p :- f(a,\n", "unexpected end of file in clause (missing ')')", 1, 10},
      {"x = 'abc.\n", "unterminated quoted atom", 1, 5},
      {"x = \"abc.\n", "unterminated string", 1, 5},
      {"x = `abc.\n", "unterminated back-quoted string", 1, 5},
      {"a.\nb :- c,\n  d e.", "operator expected", 3, 5},
      {"x = \x01.", "illegal character", 1, 5},
      {"x = 'a\xff'.", "invalid UTF-8", 1, 7},
      {"% \xc3\x28\n", "invalid UTF-8", 1, 3},
      {"a :- b :- c.", "operator priority clash", 1, 8},
      {"X = 1 2.", "operator expected", 1, 7},
      {"f (a).", "operator expected", 1, 3},
  };
  for (const ErrorCase& c : cases) {
    ParseError e = error_of(c.text);
    EXPECT_EQ(e.message(), c.message) << c.text;
    EXPECT_EQ(e.location().line, c.line) << c.text;
    EXPECT_EQ(e.location().col, c.col) << c.text;
    EXPECT_EQ(e.location().file_name(), "err.pl");
  }
  ParseError nul = error_of(std::string("a.\nb(\0).", 8));
  EXPECT_EQ(nul.message(), "NUL byte");
  EXPECT_EQ(nul.location().line, 2);
  EXPECT_EQ(nul.location().col, 3);
}

TEST(Parser, WhatIsTheFullDiagnostic) {
  ParseError e = error_of("ok.\nfoo(a b).\n");
  EXPECT_STREQ(e.what(), "err.pl:2:7: error: operator expected\n  foo(a b).\n        ^\n");
  EXPECT_EQ(e.source_line(), "foo(a b).");
}

TEST(Parser, DiagnosticFormat) {
  auto file = std::make_shared<const std::string>("x.pl");
  EXPECT_EQ(format_diagnostic(Location{file, 3, 1}, "warning", "singleton variable X", "p(X)."),
            "x.pl:3:1: warning: singleton variable X\n  p(X).\n  ^\n");
  EXPECT_EQ(format_diagnostic(Location{nullptr, 1, 2}, "note", "here", ""), "<input>:1:2: note: here\n");
  // Tabs are kept so that the caret lines up; multi-byte characters count as one column.
  EXPECT_EQ(format_diagnostic(Location{file, 1, 6}, "error", "m", "\tαb c"), "x.pl:1:6: error: m\n  \tαb c\n  \t   ^\n");
  // Control characters are shown as '?'.
  EXPECT_EQ(format_diagnostic(Location{file, 1, 3}, "error", "m", "a\x01x"), "x.pl:1:3: error: m\n  a?x\n    ^\n");
  // A long line is shown as a window around the column.
  std::string line = std::string(5000, 'a') + "XYZ" + std::string(5000, 'b');
  std::string d = format_diagnostic(Location{file, 1, 5001}, "error", "m", line);
  std::istringstream in(d);
  std::string first, shown, caret;
  std::getline(in, first);
  std::getline(in, shown);
  std::getline(in, caret);
  EXPECT_LT(shown.size(), 100u);
  EXPECT_EQ(shown.substr(0, 5), "  ...");
  EXPECT_EQ(shown.substr(shown.size() - 3), "...");
  EXPECT_EQ(shown.substr(caret.size() - 1, 3), "XYZ");
  EXPECT_EQ(caret.back(), '^');
  // Past the end of the line (an error at the end of the text).
  EXPECT_EQ(format_diagnostic(Location{file, 1, 4}, "error", "m", "abc"), "x.pl:1:4: error: m\n  abc\n     ^\n");
}

TEST(Parser, TermsNestedTooDeeply) {
  const std::string msg = "term nested too deeply (limit 10000)";
  struct Shape {
    std::string open, close;
  };
  const Shape shapes[] = {{"[", "]"}, {"f(", ")"}, {"(", ")"}, {"{", "}"}, {"- ", ""}, {"\\+ ", ""}, {"[a|", "]"}};
  for (const Shape& s : shapes) {
    // Within the limit: fine (and safe on the stack).
    std::string ok;
    for (int i = 0; i < 9990; ++i) ok += s.open;
    ok += "a";
    for (int i = 0; i < 9990; ++i) ok += s.close;
    OpTable ops;
    EXPECT_NO_THROW(parse_program(ok + ".", "deep.pl", ops)) << s.open;
    // A million deep: a clean error, quickly.
    std::string bad;
    for (int i = 0; i < 1000000; ++i) bad += s.open;
    bad += "a.";
    auto t0 = std::chrono::steady_clock::now();
    ParseError e = error_of(bad);
    EXPECT_EQ(e.message(), msg) << s.open;
    EXPECT_LT(seconds_since(t0), 2.0);
  }
  // Right-nested and left-nested operator chains.
  std::string commas = "a :- b";
  for (int i = 0; i < 1000000; ++i) commas += ",b";
  EXPECT_EQ(error_of(commas + ".").message(), msg);
  std::string sums = "X = 1";
  for (int i = 0; i < 1000000; ++i) sums += "+1";
  EXPECT_EQ(error_of(sums + ".").message(), msg);
  std::string hats = "X = 1";
  for (int i = 0; i < 20000; ++i) hats += "^1";
  EXPECT_EQ(error_of(hats + ".").message(), msg);
  // The limit is an option.
  ParseOptions po;
  po.max_depth = 50;
  EXPECT_EQ(error_of(std::string(60, '[') + std::string(60, ']') + ".", po).message(),
            "term nested too deeply (limit 50)");
}

TEST(Parser, HugeFlatListsAndPrograms) {
  std::string text = "l([";
  for (int i = 0; i < 1000000; ++i) {
    if (i > 0) text += ',';
    text += std::to_string(i % 1000);
  }
  text += "]).";
  OpTable ops;
  auto t0 = std::chrono::steady_clock::now();
  auto cs = parse_program(text, "big.pl", ops);
  ASSERT_EQ(cs.size(), 1u);
  EXPECT_EQ(cs[0].term.args[0].kind, Ast::Kind::List);
  EXPECT_EQ(cs[0].term.args[0].args.size(), 1000000u);
  EXPECT_LT(seconds_since(t0), 5.0);
  std::string facts;
  for (int i = 0; i < 300000; ++i) facts += "edge(n" + std::to_string(i) + ", n" + std::to_string(i + 1) + ").\n";
  t0 = std::chrono::steady_clock::now();
  Parser p(facts, "facts.pl", ops);
  size_t n = 0;
  while (auto c = p.next()) ++n;
  EXPECT_EQ(n, 300000u);
  EXPECT_LT(seconds_since(t0), 5.0);
}

TEST(Parser, TokenTooLong) {
  std::string atom(2 << 20, 'a');
  ParseError e = error_of("x(" + atom + ").");
  EXPECT_EQ(e.message(), "token too long (limit 1048576 bytes)");
  EXPECT_EQ(e.location().col, 3);
  EXPECT_EQ(error_of("x('" + atom + "').").message(), "token too long (limit 1048576 bytes)");
  EXPECT_EQ(error_of("x(" + std::string(2 << 20, '7') + ").").message(), "token too long (limit 1048576 bytes)");
  EXPECT_EQ(error_of("x(" + std::string(2 << 20, '+') + ").").message(), "token too long (limit 1048576 bytes)");
  ParseOptions po;
  po.max_token_bytes = 8;
  EXPECT_EQ(error_of("x(abcdefghij).", po).message(), "token too long (limit 8 bytes)");
  EXPECT_NO_THROW(read1("abcdefgh", po));
  // A long comment is not a token.
  OpTable ops;
  EXPECT_EQ(parse_program("% " + atom + "\na.", "c.pl", ops).size(), 1u);
}

TEST(Parser, RecoversAfterAnError) {
  OpTable ops;
  Parser p("a.\nb(.\nc.\nd(x y).\ne.", "r.pl", ops);
  EXPECT_EQ(canon(p.next()->term, ops), "a");
  EXPECT_THROW(p.next(), ParseError);
  EXPECT_EQ(canon(p.next()->term, ops), "c");
  EXPECT_THROW(p.next(), ParseError);
  EXPECT_EQ(canon(p.next()->term, ops), "e");
  EXPECT_FALSE(p.next().has_value());
  EXPECT_EQ(p.line_text(2), "b(.");
  EXPECT_EQ(p.line_text(5), "e.");
  EXPECT_EQ(p.line_text(6), "");
  // An error in a directive, found after its end: reading goes on with the next clause.
  Parser q(":- op(9999, xfx, foo).\nok.\n'unterminated\n", "r.pl", ops);
  EXPECT_THROW(q.next(), ParseError);
  EXPECT_EQ(canon(q.next()->term, ops), "ok");
  EXPECT_THROW(q.next(), ParseError);
  EXPECT_FALSE(q.next().has_value());
}

TEST(Parser, ParseTerm) {
  OpTable ops;
  ReadClause q = parse_term("member(X, [1,2|T])", "query", ops);
  EXPECT_EQ(canon(q.term, ops), "member(X,[1,2|T])");
  EXPECT_EQ(q.var_names, (std::vector<std::string>{"X", "T"}));
  EXPECT_EQ(canon(parse_term("foo. ", "q", ops).term, ops), "foo");
  EXPECT_EQ(canon(parse_term("a :- b", "q", ops).term, ops), ":-(a,b)");
  EXPECT_THROW(parse_term("a. b", "q", ops), ParseError);
  EXPECT_THROW(parse_term("", "q", ops), ParseError);
  EXPECT_THROW(parse_term("f(", "q", ops), ParseError);
  // parse_term reads a term, not a directive: op/3 is not applied.
  parse_term(":- op(700, xfx, ===>)", "q", ops);
  EXPECT_FALSE(ops.is_op("===>"));
}

TEST(Parser, EndOfClause) {
  OpTable ops;
  EXPECT_EQ(parse_program("a.", "e.pl", ops).size(), 1u);
  EXPECT_EQ(parse_program("a.%c", "e.pl", ops).size(), 1u);
  EXPECT_EQ(parse_program("a.\r\nb.\r\n", "e.pl", ops).size(), 2u);
  EXPECT_EQ(canon(parse_program("x('.', '..', =..).", "e.pl", ops)[0].term, ops), "x('.',..,=..)");
  EXPECT_EQ(canon(parse_program("X = \"a\".", "e.pl", ops)[0].term, ops), "=(X,[97])");
  EXPECT_EQ(canon(parse_program("x :- a.b.", "e.pl", ops)[0].term, ops), ":-(x,'.'(a,b))");
  EXPECT_EQ(parse_program("", "e.pl", ops).size(), 0u);
  EXPECT_EQ(parse_program("  % only a comment\n", "e.pl", ops).size(), 0u);
  EXPECT_EQ(error_of("a").message(), "unexpected end of file in clause (missing '.')");
  // A UTF-8 byte order mark is skipped (and not counted in columns).
  auto bom = parse_program("\xEF\xBB\xBF" "a.\nb.", "e.pl", ops);
  ASSERT_EQ(bom.size(), 2u);
  EXPECT_EQ(bom[0].loc.col, 1);
  ParseError e = error_of("\xEF\xBB\xBF  x y.");
  EXPECT_EQ(e.location().col, 5);
  EXPECT_EQ(e.source_line(), "  x y.");
}

TEST(Parser, Unicode) {
  OpTable ops;
  EXPECT_EQ(parse_term("αβ", "u", ops).term.kind, Ast::Kind::Atom);
  EXPECT_EQ(parse_term("Ωmega", "u", ops).term.kind, Ast::Kind::Var);
  EXPECT_EQ(parse_term("Ärger", "u", ops).term.kind, Ast::Kind::Var);
  EXPECT_EQ(parse_term("日本", "u", ops).term.name, "日本");
  EXPECT_EQ(read1("x(→, 'a→', →→)"), "x(→,'a→',→→)");
  EXPECT_EQ(error_of("x(a → b).").message(), "operator expected");
}

TEST(Parser, OpTableBasics) {
  OpTable ops;
  EXPECT_EQ(ops.infix(":-").priority, 1200);
  EXPECT_EQ(ops.prefix(":-").priority, 1200);
  EXPECT_EQ(ops.prefix(":-").type, OpType::fx);
  EXPECT_EQ(ops.infix("::").priority, 1000);
  EXPECT_EQ(ops.infix("::").type, OpType::xfx);
  EXPECT_EQ(ops.infix("|").priority, 1105);
  EXPECT_EQ(ops.prefix("-").type, OpType::fy);
  EXPECT_EQ(ops.infix("-").type, OpType::yfx);
  EXPECT_EQ(ops.infix("#=").priority, 700);
  EXPECT_EQ(ops.infix("#<==>").priority, 760);
  EXPECT_EQ(ops.prefix("#\\").priority, 710);
  EXPECT_EQ(ops.infix("#\\").priority, 730);
  EXPECT_EQ(ops.prefix("dynamic").priority, 1150);
  EXPECT_EQ(ops.prefix("table").priority, 1150);
  EXPECT_EQ(ops.postfix("-").priority, 0);
  EXPECT_FALSE(ops.is_op("foo"));
  ops.add(100, OpType::xf, "foo");
  EXPECT_TRUE(ops.is_op("foo"));
  EXPECT_EQ(ops.postfix("foo").type, OpType::xf);
  ops.add(0, OpType::xf, "foo");
  EXPECT_FALSE(ops.is_op("foo"));
  ops.add(0, OpType::fy, "-");
  EXPECT_EQ(ops.prefix("-").priority, 0);
  EXPECT_EQ(ops.infix("-").priority, 500);
  OpTable fresh;  // tables are independent
  EXPECT_EQ(fresh.prefix("-").priority, 200);
}

TEST(Parser, PostfixOperators) {
  OpTable ops;
  auto cs = parse_program(":- op(200, xf, ~~).\n:- op(300, yfx, ++).\nx :- a ~~, b ~~ ++ c.\n", "p.pl", ops);
  EXPECT_EQ(canon(cs[2].term, ops), ":-(x,','(~~(a),++(~~(b),c)))");
  EXPECT_EQ(format_term(cs[2].term, ops), "x:-a~~,b~~ ++ c");
}

TEST(Parser, PopperBiasTuples) {
  OpTable ops;
  auto cs = parse_program(
      "head_pred(f,1).\n"
      "type(f,(list,)).\n"
      "type(cons,(element,list,list)).\n"
      "direction(empty,(out,)).\n"
      "body_pred(P,1):-constant(P,bool).\n",
      "bias.pl", ops);
  ASSERT_EQ(cs.size(), 5u);
  EXPECT_EQ(canon(cs[1].term, ops), "type(f,','(list))");
  EXPECT_EQ(canon(cs[2].term, ops), "type(cons,','(element,','(list,list)))");
  EXPECT_EQ(canon(cs[3].term, ops), "direction(empty,','(out))");
  EXPECT_EQ(error_of("t((a,b,)).").message(), "illegal start of term");
  EXPECT_EQ(error_of("t(a,).").message(), "illegal start of term");
  EXPECT_EQ(error_of("t([a,)]).").message(), "unbalanced ')' (expected ']')");
  ParseOptions strict;
  strict.trailing_comma_tuples = false;
  EXPECT_EQ(error_of("type(f,(list,)).", strict).message(), "illegal start of term");
}

TEST(Parser, AstCopyIsDeep) {
  OpTable ops;
  Ast t = parse_term("f(g(X), [a,b|T], \"s\", 1.5)", "c", ops).term;
  Ast c = t;
  t.args[0].args[0].name.assign(1, 'Y');
  t.args[1].args[0].name.assign(1, 'z');
  EXPECT_EQ(canon(c, ops), "f(g(X),[a,b|T],[115],1.5)");
  Ast d;
  d = c;
  EXPECT_EQ(canon(d, ops), canon(c, ops));
  EXPECT_EQ(d.args[1].tail->name, "T");
  EXPECT_NE(d.args[1].tail.get(), c.args[1].tail.get());
}

// Every file of the fuzzing corpus parses or fails with a ParseError (never anything else).
TEST(Parser, FuzzCorpus) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(STRATA_SOURCE_DIR) / "tests" / "fuzz" / "corpus";
  ASSERT_TRUE(fs::is_directory(dir));
  size_t files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    std::ifstream in(entry.path(), std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    OpTable ops;
    try {
      parse_program(ss.str(), entry.path().filename().string(), ops);
    } catch (const ParseError&) {
    }
    ++files;
  }
  EXPECT_GE(files, 10u);
}

}  // namespace
}  // namespace strata::logic
