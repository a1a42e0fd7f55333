#include "prolog_reader.hpp"

#include <cctype>

namespace strata::ilp::detail {

namespace {

size_t offset_of(const std::string& s, int line, int col) {
  size_t i = 0;
  for (int l = 1; l < line && i < s.size(); ++i)
    if (s[i] == '\n') ++l;
  return std::min(s.size(), i + size_t(col > 0 ? col - 1 : 0));
}

// The offset just after the first end token ('.' then layout, '%' or the end) at or after `from`,
// skipping quoted items; npos when there is none.
size_t clause_end(const std::string& s, size_t from) {
  for (size_t i = from; i < s.size(); ++i) {
    char c = s[i];
    if (c == '\'' || c == '"' || c == '`') {
      if (i > 0 && s[i - 1] == '0' && c == '\'') {  // 0'c character code
        ++i;
        continue;
      }
      for (++i; i < s.size() && s[i] != c && s[i] != '\n'; ++i)
        if (s[i] == '\\') ++i;
      continue;
    }
    if (c == '%') {
      while (i < s.size() && s[i] != '\n') ++i;
      continue;
    }
    if (c == '.' && (i + 1 == s.size() || std::isspace(static_cast<unsigned char>(s[i + 1])) || s[i + 1] == '%'))
      return i + 1;
  }
  return std::string::npos;
}

}  // namespace

void read_clauses(std::string_view text, const std::string& file, logic::OpTable& ops, const logic::ParseOptions& po,
                  const std::function<void(logic::ReadClause&, const logic::Parser&)>& each,
                  std::vector<std::string>* warnings) {
  std::string buf(text);
  for (;;) {
    logic::Parser parser(buf, file, ops, po);
    try {
      while (auto rc = parser.next()) each(*rc, parser);
      return;
    } catch (const logic::ParseError& e) {
      if (!warnings) throw;
      warnings->push_back(logic::format_diagnostic(e.location(), "warning",
                                                   "syntax error, clause skipped (as SWI-Prolog does): " + e.message(),
                                                   e.source_line()));
      size_t end = clause_end(buf, offset_of(buf, e.location().line, e.location().col));
      if (end == std::string::npos) return;
      // Blank what has been read, keeping newlines so that positions stay right.
      for (size_t i = 0; i < end; ++i)
        if (buf[i] != '\n') buf[i] = ' ';
    }
  }
}

}  // namespace strata::ilp::detail
