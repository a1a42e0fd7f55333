// The clause compiler and the clause database: heap terms -> templates and goal lists,
// indexing, assert/retract with the logical update view, and loading program text.
#include <algorithm>
#include <fstream>
#include <sstream>

#include "machine.hpp"
#include "strata/logic/parser.hpp"

namespace strata::logic {

struct Machine::CompileCtx {
  Clause* clause;
  std::unordered_map<Cell*, uint32_t> vars;
  uint32_t nvars = 0;
  const Location* loc;
};

// A template for t in the clause's arena. Ground compound subterms are stored once and
// referenced through a REF cell, so building them at run time shares instead of copying.
Cell Machine::compile_term(CompileCtx& cx, Cell t) {
  t = deref(t);
  switch (tag_of(t)) {
    case TAG_REF: {
      auto it = cx.vars.find(ptr_of(t));
      if (it == cx.vars.end()) {
        it = cx.vars.emplace(ptr_of(t), cx.nvars++).first;
        return mk_tvar(it->second) | kFirstOcc;
      }
      return mk_tvar(it->second);
    }
    case TAG_ATM:
    case TAG_INT: return t;
    case TAG_FLT: {
      Cell* p = cx.clause->arena.alloc(1);
      *p = *ptr_of(t);
      return mk_flt(p);
    }
    default: break;
  }
  if (is_ground(t)) return intern_ground(t);
  if (tag_of(t) == TAG_STR) {
    Cell* s = ptr_of(t);
    uint32_t n = fun_arity(s[0]);
    Cell* p = cx.clause->arena.alloc(n + 1);
    p[0] = s[0];
    for (uint32_t i = 1; i <= n; ++i) p[i] = compile_term(cx, s[i]);
    return mk_str(p);
  }
  // list: iterate along the tail
  Cell root = 0;
  Cell* dst = &root;
  while (tag_of(t) == TAG_LST && !is_ground(t)) {
    Cell* s = ptr_of(t);
    Cell* p = cx.clause->arena.alloc(2);
    p[0] = compile_term(cx, s[0]);
    *dst = mk_lst(p);
    dst = p + 1;
    t = deref(s[1]);
  }
  *dst = compile_term(cx, t);
  return root;
}

// Ground compound terms of clauses are hash-consed: one copy per engine for each distinct term,
// shared by every clause (and every run-time use) that mentions it.
Cell Machine::intern_ground(Cell t) {
  std::string key = variant_key(t);
  auto it = ground_pool_.find(key);
  if (it != ground_pool_.end()) return it->second;
  uint32_t nv = 0;
  Cell g = store(t, ground_arena_, &nv);
  Cell* box = ground_arena_.alloc(1);
  *box = g;
  Cell ref = mk_ref(box);
  ground_pool_.emplace(std::move(key), ref);
  return ref;
}

const Cell* Machine::compile_args(CompileCtx& cx, Cell goal, uint32_t n) {
  if (n == 0) return nullptr;
  Cell* args = cx.clause->arena.alloc(n);
  for (uint32_t i = 0; i < n; ++i) args[i] = compile_term(cx, arg_of(goal, i));
  return args;
}

static bool contains_cut(Machine& m, Cell g) {
  g = deref(g);
  if (tag_of(g) == TAG_ATM) return atom_of(g) == A_CUT;
  if (tag_of(g) != TAG_STR) return false;
  const Functor& f = m.functor_info(fun_of(*ptr_of(g)));
  if (f.arity == 2 && (f.name == A_COMMA || f.name == A_SEMI || f.name == A_ARROW || f.name == A_SOFTARROW))
    return contains_cut(m, m.arg_of(g, 0)) || contains_cut(m, m.arg_of(g, 1));
  return false;
}

Pred* Machine::new_aux_pred(uint32_t arity, bool transparent) {
  std::string name = "$aux" + std::to_string(aux_counter_++);
  Pred* p = pred(name, arity);
  p->transparent = transparent;
  p->defined = true;
  p->aux = true;
  return p;
}

// Makes an auxiliary predicate with one clause per body in `bodies`, over the variables of
// `construct`, and returns it; `vars_out` gets those variables (the call's arguments).
Pred* Machine::compile_aux(CompileCtx& cx, const std::vector<Cell>& bodies, bool transparent,
                           std::vector<Cell>& vars_out, Cell construct) {
  term_variables(construct, vars_out);
  uint32_t n = uint32_t(vars_out.size());
  if (n > 255) representation_error("max_arity");
  Pred* p = new_aux_pred(n, transparent);
  for (Cell b : bodies) {
    Cell head = make_struct(p->functor, vars_out.data(), n);
    Cell args[2] = {head, b};
    Cell cl = make_struct(functor(A_NECK, 2), args, 2);
    Clause* c = compile_clause(cl, cx.loc);
    add_compiled(c, true);
  }
  return p;
}

void Machine::compile_body(CompileCtx& cx, Cell body, std::vector<Goal>& out, bool transparent_context) {
  for (;;) {
    body = deref(body);
    if (tag_of(body) == TAG_STR) {
      const Functor& f = functors_[fun_of(*ptr_of(body))];
      if (f.arity == 2 && f.name == A_COMMA) {
        compile_body(cx, arg_of(body, 0), out, transparent_context);
        body = arg_of(body, 1);
        continue;
      }
    }
    break;
  }
  auto emit = [&](Pred* p, Cell goal, uint32_t n) {
    Goal g;
    g.pred = p;
    g.arity = n;
    g.args = compile_args(cx, goal, n);
    out.push_back(g);
  };
  auto emit_aux = [&](const std::vector<Cell>& bodies, bool transparent, Cell construct) {
    std::vector<Cell> vars;
    Pred* p = compile_aux(cx, bodies, transparent, vars, construct);
    Cell call = make_struct(p->functor, vars.data(), uint32_t(vars.size()));
    emit(p, call, uint32_t(vars.size()));
  };
  auto seq = [&](Cell a, Cell b) {
    Cell args[2] = {a, b};
    return make_struct(functor(A_COMMA, 2), args, 2);
  };
  auto wrap_call = [&](Cell g) {
    if (!contains_cut(*this, g)) return g;
    return make_struct(functor(A_CALL, 1), &g, 1);
  };
  Cell cut_local = atom_cell("$cut_local");
  Cell softcut = atom_cell("$softcut");

  switch (tag_of(body)) {
    case TAG_REF: {
      Cell g = body;
      emit(call1_pred_, make_struct(functor(A_CALL, 1), &g, 1), 1);
      return;
    }
    case TAG_INT:
    case TAG_FLT: type_error("callable", body);
    case TAG_ATM: {
      uint32_t a = atom_of(body);
      if (a == A_TRUE) return;
      if (a == A_CUT) {
        emit(pred("$cut", 0), body, 0);
        return;
      }
      emit(pred(functor(a, 0)), body, 0);
      return;
    }
    default: break;
  }
  uint32_t fid = principal_functor(body);
  const Functor f = functors_[fid];
  if (f.arity == 2 && (f.name == A_SEMI || f.name == A_BAR)) {
    Cell l = deref(arg_of(body, 0)), r = arg_of(body, 1);
    if (tag_of(l) == TAG_STR) {
      const Functor& lf = functors_[fun_of(*ptr_of(l))];
      if (lf.arity == 2 && lf.name == A_ARROW) {  // (C -> T ; E)
        Cell c = wrap_call(arg_of(l, 0));
        emit_aux({seq(c, seq(cut_local, arg_of(l, 1))), r}, true, body);
        return;
      }
      if (lf.arity == 2 && lf.name == A_SOFTARROW) {  // (C *-> T ; E)
        Cell c = wrap_call(arg_of(l, 0));
        emit_aux({seq(c, seq(softcut, arg_of(l, 1))), r}, true, body);
        return;
      }
    }
    emit_aux({l, r}, true, body);
    return;
  }
  if (f.arity == 2 && f.name == A_ARROW) {
    Cell c = wrap_call(arg_of(body, 0));
    emit_aux({seq(c, seq(cut_local, arg_of(body, 1)))}, true, body);
    return;
  }
  if (f.arity == 2 && f.name == A_SOFTARROW) {
    emit_aux({seq(wrap_call(arg_of(body, 0)), arg_of(body, 1))}, true, body);
    return;
  }
  if (f.arity == 1 && (f.name == A_NOT || f.name == A_NOT2)) {
    Cell g = wrap_call(arg_of(body, 0));  // a cut inside \+ is local to it
    emit_aux({seq(g, seq(cut_local, atom_cell("fail"))), atom_cell("true")}, false, body);
    return;
  }
  if (f.arity == 1 && f.name == A_CALL) {
    emit(call1_pred_, body, 1);
    return;
  }
  // findall/3,4 and forall/2 with a goal written in the clause: compile the goal into an
  // auxiliary predicate now, so that running it is a plain call rather than a meta-call.
  const std::string& fname = syms.name(f.name);
  int goal_arg = -1;
  if ((fname == "findall" && (f.arity == 3 || f.arity == 4)) || (fname == "aggregate_all" && f.arity == 3)) goal_arg = 1;
  if (fname == "forall" && f.arity == 2) goal_arg = 0;
  if (goal_arg >= 0) {
    Cell g = deref(arg_of(body, uint32_t(goal_arg)));
    bool plain_call = tag_of(g) == TAG_STR || tag_of(g) == TAG_ATM;
    if (plain_call && tag_of(g) == TAG_STR) {
      const Functor gf = functors_[fun_of(*ptr_of(g))];
      plain_call = gf.name == A_COMMA || gf.name == A_SEMI || gf.name == A_ARROW || gf.name == A_NOT ||
                   gf.name == A_NOT2 || gf.name == A_SOFTARROW;
    } else {
      plain_call = false;
    }
    if (plain_call) {
      std::vector<Cell> vars;
      Pred* aux = compile_aux(cx, {wrap_call(g)}, false, vars, g);
      std::vector<Cell> args(f.arity);
      for (uint32_t i = 0; i < f.arity; ++i) args[i] = arg_of(body, i);
      args[size_t(goal_arg)] = make_struct(aux->functor, vars.data(), uint32_t(vars.size()));
      emit(pred(fid), make_struct(fid, args.data(), f.arity), f.arity);
      return;
    }
  }
  emit(pred(fid), body, f.arity);
  (void)transparent_context;
}

static Cell index_key(Cell c) {
  c = deref(c);
  switch (tag_of(c)) {
    case TAG_ATM:
    case TAG_INT: return c;
    case TAG_STR: return *ptr_of(c);
    case TAG_LST: return TAG_LST | (uint64_t(1) << 40);
    case TAG_FLT: return TAG_FLT | (uint64_t(1) << 40);
    default: return 0;
  }
}

// Key of a template argument (templates use TVAR for variables; REF boxes hold ground terms).
static Cell template_key(Cell t) {
  switch (tag_of(t)) {
    case TAG_TVAR: return 0;
    case TAG_REF: return index_key(*ptr_of(t));
    default: return index_key(t);
  }
}

Clause* Machine::compile_clause(Cell term, const Location* loc) {
  term = deref(term);
  Cell head = term, body = atom_cell("true");
  if (tag_of(term) == TAG_STR && fun_of(*ptr_of(term)) == functor(A_NECK, 2)) {
    head = deref(arg_of(term, 0));
    body = arg_of(term, 1);
  }
  if (tag_of(head) == TAG_REF) instantiation_error();
  if (!is_callable_tag(head)) type_error("callable", head);
  Pred* p = pred(principal_functor(head));
  if (p->kind != PredKind::User) permission_error("modify", "static_procedure", pred_indicator(p->name, p->arity));

  auto c = std::make_unique<Clause>();
  c->pred = p;
  CompileCtx cx{c.get(), {}, 0, loc};
  uint32_t n = p->arity;
  if (n > 0) {
    Cell* h = c->arena.alloc(n);
    for (uint32_t i = 0; i < n; ++i) h[i] = compile_term(cx, arg_of(head, i));
    c->head = h;
    c->key0 = template_key(h[0]);
  }
  std::vector<Goal> goals;
  compile_body(cx, body, goals, false);
  if (!goals.empty()) {
    goals.push_back(proceed_goal_);
    c->goals = std::move(goals);
    c->body = c->goals.data();
  }
  c->nvars = cx.nvars;
  uint32_t nv = 0;
  c->stored_term = store(term, c->arena, &nv);
  c->stored_nvars = nv;
  return c.release();
}

void Machine::invalidate_index(Pred* p) {
  if (!p->index_valid) return;
  for (auto& ix : p->index)
    if (ix) old_indexes.push_back(std::move(ix));
  p->index.clear();
  p->index_valid = false;
  if (!in_query()) old_indexes.clear();
}

static void index_add(ArgIndex& ix, Clause* c, Cell key) {
  if (key == 0) {
    ix.var_only.push_back(c);
    for (auto& [k, v] : ix.buckets) v.push_back(c);
  } else {
    auto it = ix.buckets.find(key);
    if (it == ix.buckets.end()) it = ix.buckets.emplace(key, ix.var_only).first;
    it->second.push_back(c);
  }
}

void Machine::add_compiled(Clause* c, bool at_end) {
  Pred* p = c->pred;
  p->defined = true;
  c->born = ++generation;
  c->layer = current_layer;
  if (at_end) {
    p->clauses->push_back(c);
    if (p->index_valid) {
      for (uint32_t k = 0; k < p->index.size(); ++k)
        if (p->index[k]) index_add(*p->index[k], c, template_key(c->head[k]));
    }
  } else {
    auto fresh = std::make_unique<std::vector<Clause*>>();
    fresh->reserve(p->clauses->size() + 1);
    fresh->push_back(c);
    fresh->insert(fresh->end(), p->clauses->begin(), p->clauses->end());
    if (in_query()) old_lists.push_back(std::move(p->clauses));
    p->clauses = std::move(fresh);
    invalidate_index(p);
  }
  // Auxiliary clauses stay: a meta-call's compiled skeleton is cached across layers, and the
  // aux predicates of a layered clause are unreachable once it is gone.
  if (current_layer > 0 && !p->aux) layer_clauses.push_back(c);
}

void Machine::add_clause_term(Cell term, bool at_end, const Location* loc) {
  Cell t = deref(term);
  Cell head = t;
  if (tag_of(t) == TAG_STR && fun_of(*ptr_of(t)) == functor(A_NECK, 2)) head = deref(arg_of(t, 0));
  if (is_callable_tag(head)) {
    Pred* p = pred(principal_functor(head));
    if (p->library && loading_user) {
      // A user program defines its own version of a library predicate: it replaces ours.
      for (Clause* c : *p->clauses) {
        c->died = ++generation;
        graveyard.emplace_back(c);
      }
      p->clauses = std::make_unique<std::vector<Clause*>>();
      invalidate_index(p);
      p->library = false;
      if (p->kind == PredKind::Builtin) {  // a C++ library predicate (sum_list/2, ...)
        p->kind = PredKind::User;
        p->fn = nullptr;
      }
    }
  }
  Clause* c = compile_clause(t, loc);
  add_compiled(c, at_end);
}

void Machine::retract_clause(Clause* c) {
  if (c->died != UINT64_MAX) return;
  c->died = ++generation;
  Pred* p = c->pred;
  if (p->dead++ == 0) preds_with_dead.push_back(p);
}

void Machine::free_clause(Clause* c) { delete c; }

const std::vector<Clause*>* Machine::select_clauses(Pred* p, uint32_t arity) {
  const std::vector<Clause*>* all = p->clauses.get();
  size_t n = all->size();
  if (n < 8 || arity == 0) return all;
  if (!p->index_valid) {
    p->index.clear();
    p->index.resize(arity);
    p->index_valid = true;
  }
  // Of the bound arguments, the one whose bucket is smallest (each bucket keeps the clauses in
  // their order, so any of them gives the same answers in the same order): in(E,P,V) with E and
  // P bound tries the few clauses of position P, not every clause of example E.
  const std::vector<Clause*>* best = all;
  for (uint32_t k = 0; k < arity; ++k) {
    Cell key = index_key(A[k]);
    if (key == 0) continue;
    auto& ix = p->index[k];
    if (!ix) {
      ix = std::make_unique<ArgIndex>();
      for (Clause* c : *all) index_add(*ix, c, template_key(c->head[k]));
    }
    if (ix->var_only.size() == n) continue;  // no use: every clause has a variable here
    auto it = ix->buckets.find(key);
    const std::vector<Clause*>* b = it != ix->buckets.end() ? &it->second : &ix->var_only;
    if (b->size() < best->size()) best = b;
    if (best->size() <= 1) break;
  }
  return best;
}

// Loading --------------------------------------------------------------------------------------

void Machine::consult(std::string_view text, const std::string& name) {
  Parser parser(text, name, ops, opts.parse);
  Cell* h0 = H;
  while (auto rc = parser.next()) {
    std::unordered_map<std::string, Cell> vars;
    try {
      // (inside the try: an integer beyond the 61-bit range is an evaluation error here)
      Cell t = deref(from_ast(rc->term, vars));
      if (tag_of(t) == TAG_STR && fun_of(*ptr_of(t)) == functor(A_NECK, 1)) {
        run_directive(arg_of(t, 0), rc->loc);
      } else if (tag_of(t) == TAG_STR && fun_of(*ptr_of(t)) == functor("?-", 1)) {
        run_directive(arg_of(t, 0), rc->loc);
      } else if (tag_of(t) == TAG_STR && fun_of(*ptr_of(t)) == functor("-->", 2)) {
        Cell args[2] = {t, new_var()};
        Cell g = make_struct(functor("dcg_translate_rule", 2), args, 2);
        open_query(g);
        bool ok = next_solution();
        Cell r = ok ? deref(args[1]) : 0;
        Arena a;
        uint32_t nv = 0;
        Cell tm = ok ? store(r, a, &nv) : 0;
        close_query();
        if (!ok) throw ParseError(rc->loc, "cannot translate grammar rule", parser.line_text(rc->loc.line));
        std::vector<Cell> frame(nv, 0);
        add_clause_term(instantiate(tm, frame.data()), true, &rc->loc);
      } else {
        Cell head = t;
        if (tag_of(t) == TAG_STR && fun_of(*ptr_of(t)) == functor(A_NECK, 2)) head = deref(arg_of(t, 0));
        if (tag_of(head) == TAG_REF)
          throw ParseError(rc->loc, "the head of a clause is a variable", parser.line_text(rc->loc.line));
        add_clause_term(t, true, &rc->loc);
      }
    } catch (PlThrow& e) {
      std::string msg = describe_error(e.ball);
      H = h0;
      throw ParseError(rc->loc, msg, parser.line_text(rc->loc.line));
    } catch (PrologError& e) {
      H = h0;
      throw ParseError(rc->loc, e.what(), parser.line_text(rc->loc.line));
    } catch (LimitExceeded& e) {
      // A directive that ran into a limit: an error at the directive (the load stops there).
      H = h0;
      throw ParseError(rc->loc, std::string("directive stopped: ") + e.what(), parser.line_text(rc->loc.line));
    }
    H = h0;
  }
}

void Machine::run_directive(Cell goal, const Location& loc) {
  goal = deref(goal);
  auto warn = [&](const std::string& msg) { warnings.push_back(format_diagnostic(loc, "warning", msg, "")); };
  open_query(goal);
  try {
    bool ok = next_solution();
    if (!ok) warn("goal (directive) failed: " + format(goal));
  } catch (PrologError& e) {
    close_query();
    warn(std::string("goal (directive) raised an exception: ") + e.what());
    return;
  } catch (...) {  // a limit, halt/0,1: the directive's query is closed before it goes on
    close_query();
    throw;
  }
  close_query();
}

}  // namespace strata::logic
