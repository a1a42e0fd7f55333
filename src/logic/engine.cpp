// The public Engine API over the machine.
#include "strata/logic/engine.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "machine.hpp"
#include "strata/logic/io.hpp"
#include "strata/logic/writer.hpp"

namespace strata::logic {

size_t Machine::count_clauses() const {
  size_t n = 0;
  for (auto& p : preds_)
    if (p && p->kind == PredKind::User && !p->library)
      for (Clause* c : *p->clauses)
        if (c->died == UINT64_MAX) ++n;
  return n;
}

void Machine::clear_tables() {
  for (auto& p : preds_)
    if (p && p->tabled) p->tables.clear();
}

Ast Machine::to_ast_safe(Cell c) {
  try {
    return to_ast(c);
  } catch (PlThrow&) {
    return Ast::atom("<cyclic term>");
  }
}

std::string Machine::describe_error(Cell ball) {
  ball = deref(ball);
  std::string text;
  try {
    text = format(ball, true);
  } catch (PlThrow&) {
    text = "<cyclic term>";
  }
  if (tag_of(ball) != TAG_STR || fun_of(*ptr_of(ball)) != functor(A_ERROR, 2)) return "Unhandled exception: " + text;
  Cell formal = deref(arg_of(ball, 0));
  auto arg = [&](uint32_t i) { return format(arg_of(formal, i), true); };
  std::string name;
  uint32_t arity = 0;
  if (tag_of(formal) == TAG_ATM) {
    name = syms.name(atom_of(formal));
  } else if (tag_of(formal) == TAG_STR) {
    const Functor& f = functors_[fun_of(*ptr_of(formal))];
    name = syms.name(f.name);
    arity = f.arity;
  }
  if (name == "instantiation_error") return "Arguments are not sufficiently instantiated";
  if (name == "existence_error" && arity == 2) {
    if (format(arg_of(formal, 0), false) == "procedure") return "Unknown procedure: " + arg(1);
    return "Existence error: " + arg(0) + " " + arg(1) + " does not exist";
  }
  if (name == "type_error" && arity == 2) return "Type error: `" + arg(0) + "' expected, found `" + arg(1) + "'";
  if (name == "domain_error" && arity == 2)
    return "Domain error: `" + arg(0) + "' expected, found `" + arg(1) + "'";
  if (name == "evaluation_error" && arity == 1) return "Arithmetic: evaluation error: " + arg(0);
  if (name == "representation_error" && arity == 1 && arg(0) == "term_depth")
    return "Cannot represent the term: it is nested more than 100000 deep (not cyclic)";
  if (name == "representation_error" && arity == 1) return "Cannot represent due to `" + arg(0) + "'";
  if (name == "permission_error" && arity == 3)
    return "No permission to " + arg(0) + " " + arg(1) + " `" + arg(2) + "'";
  return "Unhandled exception: " + text;
}

// ---------------------------------------------------------------------------------------------

Engine::Engine(EngineOptions opts) : m_(std::make_unique<Machine>(std::move(opts))) {}
Engine::~Engine() = default;

void Engine::consult_file(const std::string& path) {
  // The text is capped by the term heap too: a program larger than its heap cannot be loaded.
  consult_string(read_file(path, std::min(kMaxFileBytes, mb_bytes(m_->opts.limits.max_memory_mb))), path);
}

void Engine::consult_string(std::string_view text, const std::string& name) {
  if (m_->query_open) throw std::logic_error("strata: consult while a query is open");
  bool was = m_->loading_user;
  m_->loading_user = true;
  try {
    m_->consult(text, name);
  } catch (...) {
    m_->loading_user = was;
    throw;
  }
  m_->loading_user = was;
}

void Engine::add_clause(const Ast& clause) {
  if (m_->query_open) throw std::logic_error("strata: add_clause while a query is open");
  Cell* h0 = m_->H;
  std::unordered_map<std::string, Cell> vars;
  try {
    Cell t = m_->from_ast(clause, vars);
    bool was = m_->loading_user;
    m_->loading_user = true;
    m_->add_clause_term(t, true, &clause.loc);
    m_->loading_user = was;
  } catch (PlThrow& e) {
    std::string msg = m_->describe_error(e.ball);
    m_->H = h0;
    throw ParseError(clause.loc, msg, "");
  }
  m_->H = h0;
}

const std::vector<std::string>& Engine::warnings() const { return m_->warnings; }

Engine::Query::Query(Engine* e, size_t id, std::vector<std::string> names)
    : engine_(e), id_(id), names_(std::move(names)) {}
Engine::Query::Query(Query&& o) noexcept : engine_(o.engine_), id_(o.id_), names_(std::move(o.names_)) {
  o.engine_ = nullptr;
}
Engine::Query& Engine::Query::operator=(Query&& o) noexcept {
  if (this != &o) {
    close();
    engine_ = o.engine_;
    id_ = o.id_;
    names_ = std::move(o.names_);
    o.engine_ = nullptr;
  }
  return *this;
}
Engine::Query::~Query() { close(); }

bool Engine::Query::next() {
  if (!engine_) return false;
  return engine_->m_->next_solution();
}

Ast Engine::Query::goal() const {
  Machine& m = *engine_->m_;
  try {
    return m.to_ast(m.query_goal);
  } catch (PlThrow& t) {
    throw PrologError(Ast::atom("representation_error"), m.describe_error(t.ball));
  }
}

std::string Engine::Query::goal_text() const {
  Machine& m = *engine_->m_;
  try {
    return m.format(m.query_goal, true);
  } catch (PlThrow& t) {
    throw PrologError(Ast::atom("representation_error"), m.describe_error(t.ball));
  }
}

Ast Engine::Query::binding(const std::string& var_name) const {
  Machine& m = *engine_->m_;
  for (auto& [n, c] : m.query_vars) {
    if (n != var_name) continue;
    try {
      return m.to_ast(c);
    } catch (PlThrow& t) {
      throw PrologError(Ast::atom("representation_error"), m.describe_error(t.ball));
    }
  }
  throw std::out_of_range("strata: no variable " + var_name + " in the query");
}

namespace {
// Walks the proper list bound to a query variable, calling each(cell) per element.
template <class F>
bool walk_list(Machine& m, const std::string& var_name, F each) {
  for (auto& [n, c] : m.query_vars) {
    if (n != var_name) continue;
    Cell l = deref(c);
    size_t guard = 0;
    while (tag_of(l) == TAG_LST) {
      if (++guard > (size_t(1) << 28)) return false;  // (a cyclic list)
      if (!each(deref(ptr_of(l)[0]))) return false;
      l = deref(ptr_of(l)[1]);
    }
    return tag_of(l) == TAG_ATM && atom_of(l) == A_NIL;
  }
  throw std::out_of_range("strata: no variable " + var_name + " in the query");
}
}  // namespace

bool Engine::Query::atom_list(const std::string& var_name, std::vector<std::string>& out) const {
  Machine& m = *engine_->m_;
  std::vector<std::string> items;
  bool ok = walk_list(m, var_name, [&](Cell x) {
    if (tag_of(x) != TAG_ATM || atom_of(x) == A_NIL) return false;
    items.emplace_back(m.syms.name(atom_of(x)));
    return true;
  });
  if (ok) out = std::move(items);
  return ok;
}

bool Engine::Query::int_list(const std::string& var_name, std::vector<int64_t>& out) const {
  Machine& m = *engine_->m_;
  std::vector<int64_t> items;
  bool ok = walk_list(m, var_name, [&](Cell x) {
    if (tag_of(x) != TAG_INT) return false;
    items.push_back(int_of(x));
    return true;
  });
  if (ok) out = std::move(items);
  return ok;
}

const std::vector<std::string>& Engine::Query::var_names() const { return names_; }

void Engine::Query::close() {
  if (engine_) {
    engine_->m_->close_query();
    engine_->m_->query_vars.clear();
    engine_ = nullptr;
  }
}

Engine::Query Engine::query(std::string_view goal_text) {
  ReadClause rc = parse_term(goal_text, "<goal>", m_->ops, m_->opts.parse);
  return query(rc.term, rc.var_names);
}

Engine::Query Engine::query(const Ast& goal, std::vector<std::string> var_names) {
  if (m_->query_open || m_->in_query()) throw std::logic_error("strata: a query is already open on this engine");
  std::unordered_map<std::string, Cell> vars;
  Cell* h0 = m_->H;
  Cell g;
  try {
    g = m_->from_ast(goal, vars);  // an integer beyond the 61-bit range is an evaluation error
  } catch (PlThrow& t) {
    Ast ball = m_->to_ast_safe(t.ball);
    std::string msg = m_->describe_error(t.ball);
    m_->H = h0;
    throw PrologError(std::move(ball), msg);
  }
  m_->query_vars.clear();
  for (auto& n : var_names) {
    auto it = vars.find(n);
    if (it != vars.end()) m_->query_vars.emplace_back(n, it->second);
  }
  m_->open_query(g);
  return Query(this, 1, std::move(var_names));
}

bool Engine::prove(std::string_view goal_text) {
  Query q = query(goal_text);
  return q.next();
}

bool Engine::prove(const Ast& goal) {
  Query q = query(goal);
  return q.next();
}

std::vector<std::string> Engine::answers(std::string_view goal_text, size_t max_answers) {
  std::vector<std::string> out;
  Query q = query(goal_text);
  while (out.size() < max_answers && q.next()) out.push_back(q.goal_text());
  return out;
}

size_t Engine::push_layer() {
  ++m_->current_layer;
  return m_->layer_clauses.size();
}

void Engine::pop_layer(size_t mark) {
  Machine& m = *m_;
  while (m.layer_clauses.size() > mark) {
    Clause* c = m.layer_clauses.back();
    m.layer_clauses.pop_back();
    Pred* p = c->pred;
    auto& cl = *p->clauses;
    auto it = std::find(cl.rbegin(), cl.rend(), c);
    if (it != cl.rend()) {
      cl.erase(std::next(it).base());
      if (c->died != UINT64_MAX && p->dead) --p->dead;
    }
    m.invalidate_index(p);
    if (m.in_query())
      m.graveyard.emplace_back(c);
    else
      delete c;
  }
  if (m.current_layer) --m.current_layer;
}

void Engine::set_output(std::ostream* out) { m_->out = out; }
OpTable& Engine::ops() { return m_->ops; }
EngineOptions& Engine::options() { return m_->opts; }

EngineStats Engine::stats() const {
  EngineStats s;
  s.inferences = m_->inferences;
  s.choicepoints = m_->choicepoints_made;
  s.clauses = m_->count_clauses();
  s.ground_terms = m_->ground_term_count();
  return s;
}

}  // namespace strata::logic
