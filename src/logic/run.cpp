// Execution: the main loop, clause selection, choicepoints, cut, exceptions, meta-calls,
// findall, catch, tabling and top-level queries.
#include <algorithm>
#include <cstring>

#include "machine.hpp"

namespace strata::logic {

inline void Machine_set_hb(Machine& m) { m.HB = m.B ? m.cps[m.B - 1].h : m.heap_base; }

Env* Machine::make_env(const Goal* body, uint32_t nslots, Env* ce, const Goal* cp, uint64_t cut_b, uint64_t depth) {
  (void)body;
  Env* e = reinterpret_cast<Env*>(alloc(kEnvHeader + nslots));
  e->ce = ce;
  e->cp = cp;
  e->cut_b = cut_b;
  e->local_b = cut_b;
  e->depth = depth;
  Cell* s = env_slots(e);
  for (uint32_t i = 0; i < nslots; ++i) s[i] = mk_ref(s + i);
  return e;
}

Choice& Machine::push_choice(ChoiceKind k, uint32_t arity, Env* ce, const Goal* cp, uint64_t cut_b, uint64_t depth) {
  if (B >= cp_limit) throw LimitExceeded("memory", "memory limit exceeded (choicepoint stack full)");
  Cell* args = nullptr;
  if (arity) {
    args = alloc(arity);
    std::memcpy(args, A, arity * sizeof(Cell));
  }
  Choice& c = cps[B++];
  c.kind = k;
  c.arity = arity;
  c.args = args;
  c.h = H;
  c.tr = trail.size();
  c.ce = ce;
  c.cp = cp;
  c.cut_b = cut_b;
  c.depth = depth;
  HB = H;
  ++choicepoints_made;
  return c;
}

void Machine::cut_to(size_t b) {
  if (B > b) {
    B = b;
    Machine_set_hb(*this);
  }
}

Cell Machine::build(Cell t, Cell* frame) {
  switch (tag_of(t)) {
    case TAG_TVAR: {
      Cell& s = frame[tvar_of(t)];
      if (t & kFirstOcc) s = new_var();
      return s;
    }
    case TAG_STR: {
      Cell* s = ptr_of(t);
      uint32_t n = fun_arity(s[0]);
      Cell* p = alloc(n + 1);
      p[0] = s[0];
      for (uint32_t i = 1; i <= n; ++i) p[i] = build_arg(s[i], frame);
      return mk_str(p);
    }
    case TAG_LST: {
      Cell root;
      Cell* dst = &root;
      while (tag_of(t) == TAG_LST) {
        Cell* s = ptr_of(t);
        Cell* p = alloc(2);
        *dst = mk_lst(p);
        p[0] = build_arg(s[0], frame);
        dst = p + 1;
        t = s[1];
      }
      *dst = build_arg(t, frame);
      return root;
    }
    default: return t;  // atoms, integers, floats and boxed ground terms are shared
  }
}

bool Machine::head_unify(Cell t, Cell g, Cell* frame) {
  for (;;) {
    switch (tag_of(t)) {
      case TAG_TVAR: {
        Cell& s = frame[tvar_of(t)];
        if (t & kFirstOcc) {
          s = deref(g);
          return true;
        }
        return unify(s, g);
      }
      case TAG_ATM:
      case TAG_INT: {
        Cell d = deref(g);
        if (d == t) return true;
        if (tag_of(d) == TAG_REF) {
          bind(ptr_of(d), t);
          return true;
        }
        return false;
      }
      case TAG_FLT: {
        Cell d = deref(g);
        if (tag_of(d) == TAG_REF) {
          bind(ptr_of(d), t);
          return true;
        }
        return tag_of(d) == TAG_FLT && *ptr_of(d) == *ptr_of(t);
      }
      case TAG_REF: return unify(*ptr_of(t), g);
      case TAG_STR: {
        Cell d = deref(g);
        if (tag_of(d) == TAG_REF) {
          bind(ptr_of(d), build(t, frame));
          return true;
        }
        if (tag_of(d) != TAG_STR) return false;
        Cell* ts = ptr_of(t);
        Cell* ds = ptr_of(d);
        if (ts[0] != ds[0]) return false;
        uint32_t n = fun_arity(ts[0]);
        for (uint32_t i = 1; i < n; ++i)
          if (!unify_arg(ts[i], ds[i], frame)) return false;
        t = ts[n];
        g = ds[n];
        continue;
      }
      case TAG_LST: {
        Cell d = deref(g);
        if (tag_of(d) == TAG_REF) {
          bind(ptr_of(d), build(t, frame));
          return true;
        }
        if (tag_of(d) != TAG_LST) return false;
        Cell* ts = ptr_of(t);
        Cell* ds = ptr_of(d);
        if (!unify_arg(ts[0], ds[0], frame)) return false;
        t = ts[1];
        g = ds[1];
        continue;
      }
      default: return false;
    }
  }
}

void Machine::check_limits() {
  const Limits& L = opts.limits;
  if (step_limit_ && inferences >= step_limit_)
    throw LimitExceeded("steps", "inference step limit (" + std::to_string(L.max_steps) + ") exceeded");
  if (has_deadline_ || L.max_resident_bytes) {
    auto now = std::chrono::steady_clock::now();
    if (has_deadline_ && now > deadline_) {
      if (!(L.timeout > 0 && L.timeout < kNoTimeLimit))
        throw LimitExceeded("time", "time limit exceeded (the deadline passed)");
      char buf[64];
      std::snprintf(buf, sizeof buf, "%g", L.timeout);
      throw LimitExceeded("time", std::string("time limit (") + buf + " s) exceeded");
    }
    if (L.max_resident_bytes && now >= next_rss_sample_) check_resident();
  }
  if (trail.size() * sizeof(TrailEntry) > mb_bytes(L.max_memory_mb)) memory_exceeded();
  uint64_t next = inferences + 4096;
  if (step_limit_ && step_limit_ < next) next = step_limit_;
  next_time_check_ = next;
}

static inline bool alive(const Clause* c, uint64_t gen) { return c->born <= gen && gen < c->died; }

// Tries the clauses list[from..end) of p against A[0..arity). `ch` is the choicepoint being
// retried (or null for a first call). Sets up E/P on success.
[[gnu::always_inline]] inline bool Machine::try_clauses(Choice* ch, Pred* p, const std::vector<Clause*>* list, uint32_t from, uint32_t end,
                          uint64_t gen, Env* ce, const Goal* cp, uint64_t cut_b, uint64_t depth,
                          uint64_t caller_cut) {
  uint32_t arity = p->arity;
  Cell key = 0;
  if (arity && list == p->clauses.get()) {
    Cell a0 = deref(A[0]);
    switch (tag_of(a0)) {
      case TAG_ATM:
      case TAG_INT: key = a0; break;
      case TAG_STR: key = *ptr_of(a0); break;
      case TAG_LST: key = TAG_LST | (uint64_t(1) << 40); break;
      case TAG_FLT: key = TAG_FLT | (uint64_t(1) << 40); break;
      default: break;
    }
  }
  Clause* const* cl = list->data();
  auto usable = [&](uint32_t i) {
    const Clause* c = cl[i];
    return alive(c, gen) && (key == 0 || c->key0 == 0 || c->key0 == key);
  };
  uint32_t i = from;
  while (i < end && !usable(i)) ++i;
  if (i >= end) {
    if (ch) {
      --B;
      Machine_set_hb(*this);
    }
    return false;
  }
  uint32_t j = i + 1;
  while (j < end && !usable(j)) ++j;
  if (j < end) {
    if (!ch) {
      ch = &push_choice(ChoiceKind::Clauses, arity, ce, cp, cut_b, depth);
      ch->pred = p;
      ch->list = list;
      ch->end = end;
      ch->gen = gen;
      ch->i1 = int64_t(caller_cut);
    }
    ch->next = j;
  } else if (ch) {
    --B;
    Machine_set_hb(*this);
  }
  Clause* c = cl[i];
  if (c->body) {
    if (depth > opts.limits.max_depth)
      throw LimitExceeded("depth", "proof depth limit (" + std::to_string(opts.limits.max_depth) + ") exceeded");
    uint32_t nv = c->nvars;
    Env* e = reinterpret_cast<Env*>(alloc(kEnvHeader + nv));
    Cell* s = env_slots(e);
    const Cell* head = c->head;
    for (uint32_t k = 0; k < arity; ++k) {
      Cell t = head[k];
      if (!unify_arg(t, A[k], s)) return false;
    }
    e->ce = ce;
    e->cp = cp;
    e->cut_b = p->transparent ? caller_cut : cut_b;
    e->local_b = cut_b;
    e->depth = depth;
    E = e;
    P = c->body;
    return true;
  }
  if (c->nvars > scratch_.size()) scratch_.resize(c->nvars * 2);
  Cell* s = scratch_.data();
  const Cell* head = c->head;
  for (uint32_t k = 0; k < arity; ++k) {
    Cell t = head[k];
    if (!unify_arg(t, A[k], s)) return false;
  }
  E = ce;
  P = cp;
  return true;
}

[[gnu::always_inline]] inline bool Machine::call_user(Pred* p, uint32_t arity, Env* ce, const Goal* cp,
                                                     uint64_t depth, uint64_t caller_cut) {
  if (++inferences >= next_time_check_) check_limits();
  if (p->tabled) return call_tabled(p, arity, ce, cp, depth);
  const std::vector<Clause*>* list = p->clauses.get();
  if (list->empty()) {
    if (!p->defined && !p->dynamic && !opts.unknown_fails)
      existence_error("procedure", pred_indicator(p->name, p->arity));
    return false;
  }
  if (list->size() >= 8) list = select_clauses(p, arity);
  return try_clauses(nullptr, p, list, 0, uint32_t(list->size()), generation, ce, cp, B, depth, caller_cut);
}

bool Machine::call_pred(Pred* p, uint32_t arity, Env* ce, const Goal* cp, uint64_t cut_b, uint64_t depth) {
  switch (p->kind) {
    case PredKind::User: return call_user(p, arity, ce, cp, depth, B);  // cut local to the call
    case PredKind::Builtin:
      if (++inferences >= next_time_check_) check_limits();
      if (!p->fn(*this, A)) return false;
      E = ce;
      P = cp;
      return true;
    case PredKind::Control: return control(p, arity, nullptr, ce, cp, cut_b, depth);
    default: return false;
  }
}

// call(G, Extra...): G with the extra arguments appended, its cut local to the call.
bool Machine::meta_call(Cell goal, const Cell* extra, uint32_t nextra, Env* ce, const Goal* cp, uint64_t depth) {
  goal = deref(goal);
  switch (tag_of(goal)) {
    case TAG_REF: instantiation_error();
    case TAG_ATM:
    case TAG_STR:
    case TAG_LST: break;
    default: type_error("callable", goal);
  }
  uint32_t f = principal_functor(goal);
  const Functor fi = functors_[f];
  uint32_t n = fi.arity + nextra;
  if (n > 255) representation_error("max_arity");
  Cell args[256];
  for (uint32_t i = 0; i < fi.arity; ++i) args[i] = arg_of(goal, i);
  for (uint32_t i = 0; i < nextra; ++i) args[fi.arity + i] = extra[i];
  uint32_t nf = nextra ? functor(fi.name, n) : f;
  bool control_construct =
      (n == 2 && (fi.name == A_COMMA || fi.name == A_SEMI || fi.name == A_ARROW || fi.name == A_SOFTARROW ||
                  fi.name == A_BAR)) ||
      (n == 1 && (fi.name == A_NOT || fi.name == A_NOT2)) || (n == 0 && fi.name == A_CUT);
  if (!control_construct) {
    Pred* p = lookup_pred(nf);
    if (!p) p = pred(nf);
    std::memcpy(A, args, n * sizeof(Cell));
    return call_pred(p, n, ce, cp, B, depth);
  }
  if (n == 0) {  // call(!)
    E = ce;
    P = cp;
    return true;
  }
  // Control constructs: compile the goal's skeleton (its control structure and the functors
  // of its leaves) once into an auxiliary predicate whose arguments are the leaves' arguments.
  Cell full = nextra ? make_struct(nf, args, n) : goal;
  std::string key;
  std::vector<Cell> params;
  std::vector<Cell> stack{full};
  while (!stack.empty()) {
    Cell g = deref(stack.back());
    stack.pop_back();
    if (tag_of(g) == TAG_REF) {
      key += "V;";
      params.push_back(g);
      continue;
    }
    if (tag_of(g) != TAG_ATM && tag_of(g) != TAG_STR && tag_of(g) != TAG_LST) type_error("callable", full);
    uint32_t gf = principal_functor(g);
    const Functor& gi = functors_[gf];
    bool ctl = (gi.arity == 2 && (gi.name == A_COMMA || gi.name == A_SEMI || gi.name == A_ARROW ||
                                  gi.name == A_SOFTARROW || gi.name == A_BAR)) ||
               (gi.arity == 1 && (gi.name == A_NOT || gi.name == A_NOT2));
    key += std::to_string(gf);
    key += ctl ? "c;" : ";";
    if (ctl) {
      for (uint32_t i = gi.arity; i-- > 0;) stack.push_back(arg_of(g, i));
    } else {
      for (uint32_t i = 0; i < gi.arity; ++i) params.push_back(arg_of(g, i));
    }
  }
  if (params.size() > 255) representation_error("max_arity");
  auto it = meta_cache_.find(key);
  Pred* aux;
  if (it != meta_cache_.end()) {
    aux = it->second;
  } else {
    // Rebuild the goal with fresh variables in the parameter positions.
    std::vector<Cell> fresh;
    std::function<Cell(Cell)> rebuild = [&](Cell g) -> Cell {
      g = deref(g);
      if (tag_of(g) == TAG_REF) {
        Cell v = new_var();
        fresh.push_back(v);
        return v;
      }
      uint32_t gf = principal_functor(g);
      const Functor gi = functors_[gf];
      bool ctl = (gi.arity == 2 && (gi.name == A_COMMA || gi.name == A_SEMI || gi.name == A_ARROW ||
                                    gi.name == A_SOFTARROW || gi.name == A_BAR)) ||
                 (gi.arity == 1 && (gi.name == A_NOT || gi.name == A_NOT2));
      if (gi.arity == 0) return g;
      std::vector<Cell> a(gi.arity);
      for (uint32_t i = 0; i < gi.arity; ++i) {
        if (ctl) {
          a[i] = rebuild(arg_of(g, i));
        } else {
          a[i] = new_var();
          fresh.push_back(a[i]);
        }
      }
      return make_struct(gf, a.data(), gi.arity);
    };
    Cell body = rebuild(full);
    aux = new_aux_pred(uint32_t(fresh.size()), false);
    Cell head = make_struct(aux->functor, fresh.data(), uint32_t(fresh.size()));
    Cell cl[2] = {head, body};
    Clause* c = compile_clause(make_struct(functor(A_NECK, 2), cl, 2), nullptr);
    add_compiled(c, true);
    meta_cache_.emplace(key, aux);
  }
  if (!params.empty()) std::memcpy(A, params.data(), params.size() * sizeof(Cell));  // (never from null)
  return call_user(aux, uint32_t(params.size()), ce, cp, depth, B);
}

bool Machine::control(Pred* p, uint32_t arity, Env* e, Env* ce, const Goal* cp, uint64_t cut_b, uint64_t depth) {
  (void)arity;
  switch (p->control) {
    case C_TRUE:
      E = ce;
      P = cp;
      return true;
    case C_FAIL: return false;
    case C_CUT:
      if (e) cut_to(e->cut_b);
      E = ce;
      P = cp;
      return true;
    case C_CUT_LOCAL:
      if (e) cut_to(e->local_b);
      E = ce;
      P = cp;
      return true;
    case C_SOFTCUT:
      if (e && B > e->local_b) {
        Choice& c = cps[e->local_b];
        if (c.kind == ChoiceKind::Clauses && c.pred->transparent) c.next = c.end;
      }
      E = ce;
      P = cp;
      return true;
    case C_CALL: {
      ++inferences;
      return meta_call(A[0], A + 1, p->arity - 1, ce, cp, depth);
    }
    case C_NOT_PROVABLE: {
      Cell g = A[0];
      Cell fa[1] = {g};
      Cell goal = make_struct(functor(A_NOT, 1), fa, 1);
      return meta_call(goal, nullptr, 0, ce, cp, depth);
    }
    case C_FINDALL:
    case C_FINDALL4: {
      ++inferences;
      size_t ci = push_collector();
      Choice& c = push_choice(ChoiceKind::Findall, p->arity, ce, cp, cut_b, depth);
      c.aux = ci;
      Env* ke = make_env(fa_body_, 2, nullptr, nullptr, 0, depth);
      env_slots(ke)[0] = c.args[0];
      env_slots(ke)[1] = mk_int(int64_t(ci));
      return meta_call(c.args[1], nullptr, 0, ke, fa_body_, depth + 1);
    }
    case C_FA_COLLECT: {
      Collector& col = *collectors_[size_t(int_of(deref(A[1])))];
      uint32_t nv = 0;
      Cell t = store(A[0], col.arena, &nv);
      col.items.emplace_back(t, nv);
      E = ce;
      P = cp;
      return true;
    }
    case C_CATCH: {
      ++inferences;
      Choice& c = push_choice(ChoiceKind::Catch, 3, ce, cp, cut_b, depth);
      c.active = 1;
      Env* ke = make_env(catch_exit_body_, 1, ce, cp, cut_b, depth);
      env_slots(ke)[0] = mk_int(int64_t(B - 1));
      return meta_call(c.args[0], nullptr, 0, ke, catch_exit_body_, depth + 1);
    }
    case C_CATCH_EXIT: {
      size_t idx = size_t(int_of(deref(A[0])));
      if (B == idx + 1 && cps[idx].kind == ChoiceKind::Catch) {
        --B;
        Machine_set_hb(*this);
      } else if (B > idx && cps[idx].kind == ChoiceKind::Catch) {
        trail_value(&cps[idx].active);
        cps[idx].active = 0;
      }
      E = ce;
      P = cp;
      return true;
    }
    case C_THROW: {
      Cell ball = deref(A[0]);
      if (tag_of(ball) == TAG_REF) instantiation_error();
      throw_term(copy_term(ball));
    }
    case C_TABLE_ADD: {
      Table* t = reinterpret_cast<Table*>(uintptr_t(int_of(deref(A[1]))));
      std::string k = variant_key(A[0]);
      if (t->keys.insert(k).second) {
        uint32_t nv = 0;
        Cell tm = store(A[0], t->arena, &nv);
        t->answers.emplace_back(tm, nv);
        ++table_answers_total_;
      }
      return false;
    }
    case C_STOP: return true;
    case C_BETWEEN: {
      ++inferences;
      Cell lo = deref(A[0]), hi = deref(A[1]), x = deref(A[2]);
      if (tag_of(lo) == TAG_REF || tag_of(hi) == TAG_REF) instantiation_error();
      if (tag_of(lo) != TAG_INT) type_error("integer", lo);
      int64_t h;
      if (tag_of(hi) == TAG_INT) {
        h = int_of(hi);
      } else if (tag_of(hi) == TAG_ATM &&
                 (syms.name(atom_of(hi)) == "inf" || syms.name(atom_of(hi)) == "infinite")) {
        h = kIntMax;
      } else {
        type_error("integer", hi);
      }
      int64_t l = int_of(lo);
      if (tag_of(x) == TAG_INT) {
        if (int_of(x) < l || int_of(x) > h) return false;
        E = ce;
        P = cp;
        return true;
      }
      if (tag_of(x) != TAG_REF) type_error("integer", x);
      if (l > h) return false;
      if (l < h) {
        Choice& c = push_choice(ChoiceKind::Between, 3, ce, cp, cut_b, depth);
        c.i1 = l + 1;
        c.i2 = h;
      }
      bind(ptr_of(x), mk_int(l));
      E = ce;
      P = cp;
      return true;
    }
    default: return false;
  }
}

bool Machine::handle_throw(Cell ball, bool& ok) {
  Arena tmp;
  uint32_t nv = 0;
  Cell tm = store(ball, tmp, &nv);
  while (B > 0) {
    Choice& c = cps[B - 1];
    if (c.kind == ChoiceKind::Barrier) {
      // Leave the barrier to its owner: it rethrows after restoring its own state.
      undo_trail(c.tr);
      H = c.h;
      std::vector<Cell> frame(nv, 0);
      thrown_ = instantiate(tm, frame.data());
      return false;
    }
    if (c.kind == ChoiceKind::Catch && c.active) {
      undo_trail(c.tr);
      H = c.h;
      --B;
      Machine_set_hb(*this);
      std::vector<Cell> frame(nv, 0);
      Cell b2 = instantiate(tm, frame.data());
      size_t tr0 = trail.size();
      Cell* hb = HB;
      HB = H;  // trail every binding so a failed match can be undone
      bool match = unify(c.args[1], b2);
      HB = hb;
      if (match) {
        ok = meta_call(c.args[2], nullptr, 0, c.ce, c.cp, c.depth);
        return true;
      }
      undo_trail(tr0);
      continue;
    }
    if (c.kind == ChoiceKind::Findall) pop_collectors(c.aux);
    --B;
  }
  std::vector<Cell> frame(nv, 0);
  thrown_ = instantiate(tm, frame.data());
  return false;
}

bool Machine::backtrack() {
  for (;;) {
    if (B == 0) return false;
    // A redo is a step: limits hold in loops of pure backtracking (between(1,inf,_), fail).
    if (++inferences >= next_time_check_) check_limits();
    Choice& c = cps[B - 1];
    undo_trail(c.tr);
    H = c.h;
    HB = c.h;
    switch (c.kind) {
      case ChoiceKind::Clauses:
        if (c.arity) std::memcpy(A, c.args, c.arity * sizeof(Cell));
        if (try_clauses(&c, c.pred, c.list, c.next, c.end, c.gen, c.ce, c.cp, c.cut_b, c.depth, uint64_t(c.i1)))
          return true;
        continue;
      case ChoiceKind::Barrier:
        --B;
        Machine_set_hb(*this);
        return false;
      case ChoiceKind::Catch:
        --B;
        Machine_set_hb(*this);
        continue;
      case ChoiceKind::Findall: {
        Collector& col = *collectors_[c.aux];
        Cell result = c.args[2];
        Cell tail = c.arity == 4 ? c.args[3] : mk_atom(A_NIL);
        Env* ce = c.ce;
        const Goal* cp = c.cp;
        --B;
        Machine_set_hb(*this);
        std::vector<Cell>& items = findall_items_;
        items.clear();
        for (auto& [t, nv] : col.items) {
          if (nv == 0 && tag_of(t) != TAG_STR && tag_of(t) != TAG_LST && tag_of(t) != TAG_FLT) {
            items.push_back(t);  // atomic
            continue;
          }
          findall_frame_.assign(nv, 0);
          items.push_back(instantiate(t, findall_frame_.data()));
        }
        pop_collectors(c.aux);
        Cell list = make_list(items, tail);
        if (unify(result, list)) {
          E = ce;
          P = cp;
          return true;
        }
        continue;
      }
      case ChoiceKind::TableAnswers: {
        if (c.arity) std::memcpy(A, c.args, c.arity * sizeof(Cell));
        Table* t = c.table;
        size_t idx = size_t(c.i1);
        Env* ce = c.ce;
        const Goal* cp = c.cp;
        if (idx + 1 < size_t(c.i2)) {
          c.i1 = int64_t(idx + 1);
        } else {
          --B;
          Machine_set_hb(*this);
        }
        auto [tm, nv] = t->answers[idx];
        std::vector<Cell> frame(nv, 0);
        Cell tuple = instantiate(tm, frame.data());
        bool ok = true;
        for (uint32_t k = 0; k < c.arity && ok; ++k) ok = unify(A[k], arg_of(tuple, k));
        if (ok) {
          E = ce;
          P = cp;
          return true;
        }
        continue;
      }
      case ChoiceKind::Between: {
        int64_t v = c.i1;
        Cell x = c.args[2];
        Env* ce = c.ce;
        const Goal* cp = c.cp;
        if (v >= c.i2) {
          --B;
          Machine_set_hb(*this);
        } else {
          c.i1 = v + 1;
        }
        unify(x, mk_int(v));
        E = ce;
        P = cp;
        return true;
      }
      case ChoiceKind::Stop:
        --B;
        Machine_set_hb(*this);
        continue;
    }
  }
}

bool Machine::run(bool resume) {
  bool need_bt = resume;
  for (;;) {
    try {
      if (need_bt) {
        need_bt = false;
        if (!backtrack()) return false;
      }
      for (;;) {
        const Goal* g = P;
        Pred* p = g->pred;
        Env* e = E;
        if (p->kind == PredKind::Proceed) {
          P = e->cp;
          E = e->ce;
          continue;
        }
        uint32_t n = g->arity;
        Cell* slots = env_slots(e);
        for (uint32_t i = 0; i < n; ++i) {
          Cell t = g->args[i];
          switch (tag_of(t)) {
            case TAG_TVAR: {
              Cell& s = slots[tvar_of(t)];
              if (t & kFirstOcc) s = mk_ref(&s);  // a fresh variable: the slot itself
              A[i] = s;
              break;
            }
            case TAG_STR:
            case TAG_LST: A[i] = build(t, slots); break;
            default: A[i] = t; break;
          }
        }
        const Goal* next = g + 1;
        Env* ce;
        const Goal* cp;
        uint64_t depth;
        if (next->pred == proceed_pred_) {
          ce = e->ce;
          cp = e->cp;
          depth = e->depth;
        } else {
          ce = e;
          cp = next;
          depth = e->depth + 1;
        }
        bool ok;
        switch (p->kind) {
          case PredKind::User: ok = call_user(p, n, ce, cp, depth, e->cut_b); break;
          case PredKind::Builtin:
            ++inferences;
            ok = p->fn(*this, A);
            if (ok) {
              E = ce;
              P = cp;
            }
            break;
          default:
            if (p->control == C_STOP) return true;
            ok = control(p, n, e, ce, cp, B, depth);
            break;
        }
        if (!ok && !backtrack()) return false;
      }
    } catch (PlThrow& t) {
      bool ok = false;
      if (!handle_throw(t.ball, ok)) throw PlThrow{thrown_};
      if (!ok) need_bt = true;
    }
  }
}

// Nested proofs (directives while loading, table evaluation) --------------------------------

bool Machine::solve_nested(Cell goal, const Goal* body, Env* env) {
  const Goal* saved_p = P;
  Env* saved_e = E;
  Cell saved_a[256];
  std::memcpy(saved_a, A, sizeof saved_a);
  size_t b0 = B;
  push_choice(ChoiceKind::Barrier, 0, nullptr, nullptr, 0, 0);
  if (!env) {
    env = make_env(nullptr, 1, nullptr, nullptr, B, 1);
    env_slots(env)[0] = goal;
    body = nested_body_;
  }
  E = env;
  P = body;
  bool ok;
  try {
    ok = run(false);
  } catch (...) {
    cut_to(b0);
    P = saved_p;
    E = saved_e;
    std::memcpy(A, saved_a, sizeof saved_a);
    throw;
  }
  if (ok) {
    // drop everything above (and including) the barrier but keep the bindings
    cut_to(b0);
  }
  P = saved_p;
  E = saved_e;
  std::memcpy(A, saved_a, sizeof saved_a);
  return ok;
}

// Tabling -------------------------------------------------------------------------------------

bool Machine::return_answers(Table* t, uint32_t arity, Env* ce, const Goal* cp, uint64_t depth, size_t from) {
  size_t end = t->answers.size();
  if (from >= end) return false;
  if (from + 1 < end) {
    Choice& c = push_choice(ChoiceKind::TableAnswers, arity, ce, cp, B, depth);
    c.table = t;
    c.i1 = int64_t(from + 1);
    c.i2 = int64_t(end);
  }
  auto [tm, nv] = t->answers[from];
  std::vector<Cell> frame(nv, 0);
  Cell tuple = instantiate(tm, frame.data());
  for (uint32_t k = 0; k < arity; ++k)
    if (!unify(A[k], arg_of(tuple, k))) return false;
  E = ce;
  P = cp;
  return true;
}

// One pass over the clauses of tabled `p` for the call of `t`, adding new answers to `t`.
// `t` is on the table stack (Evaluating) while it runs; calls of tables on the stack, or of
// Incomplete tables waiting on a leader, consume the answers found so far and record the
// dependency in the caller's min_dep.
void Machine::table_pass(Pred* p, Table* t) {
  uint32_t n = p->arity;
  size_t b0 = B;
  try {
    push_choice(ChoiceKind::Barrier, 0, nullptr, nullptr, 0, 0);
    std::vector<Cell> frame(t->call_nvars, 0);
    Cell tuple = instantiate(t->call_template, frame.data());
    Env* ke = make_env(table_body_, 2, nullptr, nullptr, B, 1);
    env_slots(ke)[0] = tuple;
    env_slots(ke)[1] = mk_int(int64_t(reinterpret_cast<uintptr_t>(t)));
    for (uint32_t k = 0; k < n; ++k) A[k] = arg_of(tuple, k);
    const std::vector<Clause*>* list = p->clauses->size() >= 8 ? select_clauses(p, n) : p->clauses.get();
    E = ke;
    P = table_body_;
    bool ok = try_clauses(nullptr, p, list, 0, uint32_t(list->size()), generation, ke, table_body_, B, 2, B);
    run(!ok);  // the table body always fails: run() ends at the barrier
    if (B > b0) cut_to(b0);
  } catch (...) {
    cut_to(b0);
    throw;
  }
}

// Evaluates a table met for the first time (SCC-level linear tabling). `t` stays on the table
// stack while it is evaluated. If its passes depend only on complete tables and tables above it,
// it leads its strongly connected component: it repeats passes over itself and every table that
// waits on it (its `scc`) until no new answer appears anywhere, then completes them all. If a
// pass depends on a table below it on the stack, `t` becomes Incomplete and joins the component
// of that table's leader, which repeats its passes from then on.
void Machine::evaluate_table(Pred* p, Table* t) {
  t->pred = p;
  t->scc.clear();
  t->leader = nullptr;
  int pos = int(table_stack_.size());
  t->state = Table::Evaluating;
  t->stack_pos = pos;
  t->min_dep = pos;
  table_stack_.push_back(t);
  int dep = pos;
  try {
    for (;;) {
      uint64_t before = table_answers_total_;
      t->read_incomplete = false;
      table_pass(p, t);
      dep = std::min(dep, t->min_dep);
      if (dep < pos) break;  // not a leader: the leader below repeats our passes
      // A pass that read only complete tables (and no table waits on this one) found every
      // answer: another pass would repeat the same derivations.
      if (!t->read_incomplete && t->scc.empty()) break;
      for (size_t i = 0; i < t->scc.size(); ++i) {  // the component may grow while passing
        Table* x = t->scc[i];
        x->state = Table::Evaluating;
        x->stack_pos = int(table_stack_.size());
        x->min_dep = x->stack_pos;
        table_stack_.push_back(x);
        try {
          table_pass(x->pred, x);
        } catch (...) {
          table_stack_.pop_back();
          x->stack_pos = -1;
          x->state = Table::Incomplete;
          throw;
        }
        table_stack_.pop_back();
        x->stack_pos = -1;
        x->state = Table::Incomplete;
        dep = std::min(dep, x->min_dep);
      }
      if (dep < pos) break;
      if (table_answers_total_ == before) break;
    }
  } catch (...) {
    table_stack_.pop_back();
    for (Table* x : t->scc) {
      x->state = Table::Fresh;
      x->answers.clear();
      x->keys.clear();
      x->leader = nullptr;
    }
    t->scc.clear();
    t->stack_pos = -1;
    t->state = Table::Fresh;
    t->answers.clear();
    t->keys.clear();
    throw;
  }
  table_stack_.pop_back();
  t->stack_pos = -1;
  if (dep >= pos) {
    t->state = Table::Complete;
    for (Table* x : t->scc) {
      x->state = Table::Complete;
      x->leader = nullptr;
    }
    t->scc.clear();
    return;
  }
  // Wait for the leader of the table on the stack at position `dep`.
  Table* leader = table_stack_[size_t(dep)];
  while (leader->leader) leader = leader->leader;
  t->state = Table::Incomplete;
  t->leader = leader;
  leader->scc.push_back(t);
  for (Table* x : t->scc) {
    x->leader = leader;
    leader->scc.push_back(x);
  }
  t->scc.clear();
  if (!table_stack_.empty()) {
    Table* parent = table_stack_.back();
    parent->min_dep = std::min(parent->min_dep, dep);
  }
}

bool Machine::call_tabled(Pred* p, uint32_t arity, Env* ce, const Goal* cp, uint64_t depth) {
  Cell tuple = make_struct(functor("$t", arity), A, arity);
  std::string key = variant_key(tuple);
  auto& slot = p->tables[key];
  if (!slot) {
    slot = std::make_unique<Table>();
    uint32_t nv = 0;
    slot->call_template = store(tuple, slot->arena, &nv);
    slot->call_nvars = nv;
  }
  Table* t = slot.get();
  if (t->state == Table::Evaluating) {
    Table* top = table_stack_.back();
    top->min_dep = std::min(top->min_dep, t->stack_pos);
    top->read_incomplete = true;
  } else if (t->state == Table::Incomplete) {
    if (!table_stack_.empty()) table_stack_.back()->read_incomplete = true;
    // waiting on a leader that is still being evaluated: consume the answers so far
    Table* leader = t->leader;
    while (leader && leader->leader) leader = leader->leader;
    if (!table_stack_.empty() && leader && leader->stack_pos >= 0) {
      Table* top = table_stack_.back();
      top->min_dep = std::min(top->min_dep, leader->stack_pos);
    }
  } else if (t->state != Table::Complete) {
    if (table_stack_.size() > 10000) throw LimitExceeded("depth", "tabling nesting limit (10000 tables) exceeded");
    Cell* saved = alloc(arity ? arity : 1);
    std::memcpy(saved, A, arity * sizeof(Cell));
    const Goal* sp = P;
    Env* se = E;
    evaluate_table(p, t);
    P = sp;
    E = se;
    std::memcpy(A, saved, arity * sizeof(Cell));
  }
  return return_answers(t, arity, ce, cp, depth, 0);
}

// Top-level queries ---------------------------------------------------------------------------

void Machine::open_query(Cell goal) {
  if (query_depth_ > 0) {
    nested_goal_ = goal;
    nested_open_ = true;
    return;
  }
  ++query_depth_;
  query_base_b_ = B;
  query_base_h_ = H;
  query_base_tr_ = trail.size();
  inferences_at_start_ = inferences;
  step_limit_ = opts.limits.max_steps ? inferences + opts.limits.max_steps : 0;
  // timeout: 0, NaN, infinity or anything beyond kNoTimeLimit is no limit (and no overflow).
  const Limits& L = opts.limits;
  deadline_ = std::chrono::steady_clock::time_point::max();
  if (L.timeout > 0 && L.timeout < kNoTimeLimit)
    deadline_ = std::chrono::steady_clock::now() + std::chrono::microseconds(int64_t(L.timeout * 1e6));
  if (L.deadline != std::chrono::steady_clock::time_point{} && L.deadline < deadline_) deadline_ = L.deadline;
  has_deadline_ = deadline_ != std::chrono::steady_clock::time_point::max();
  // The first check (at the first step) samples resident memory, unless the caller runs so many
  // short queries that a sample each (three system calls) would cost more than the queries
  // (Limits::sample_resident_per_query; it made 1d_flip's search spend a third of its time in
  // the kernel): then every 5 ms across queries, the soft heap bound of the last sample staying.
  if (L.sample_resident_per_query) {
    next_rss_sample_ = {};
    heap_limit = heap_end_;
  }
  next_time_check_ = inferences + 1;
  push_choice(ChoiceKind::Barrier, 0, nullptr, nullptr, 0, 0);
  Env* qe = make_env(nullptr, 1, nullptr, nullptr, B, 1);
  env_slots(qe)[0] = goal;
  query_env_ = qe;
  query_goal = goal;
  query_started_ = false;
  query_open = true;
}

bool Machine::next_solution() {
  if (nested_open_) {
    // A directive run while another query is open (consult/1 inside a proof).
    nested_open_ = false;
    return solve_nested(nested_goal_, nullptr, nullptr);
  }
  if (!query_open) return false;
  try {
    bool ok;
    if (!query_started_) {
      query_started_ = true;
      E = query_env_;
      P = nested_body_;
      ok = run(false);
    } else {
      ok = run(true);
    }
    if (!ok) query_open = false;
    return ok;
  } catch (PlThrow& t) {
    Ast ball = to_ast_safe(t.ball);
    std::string msg = describe_error(t.ball);
    abort_query();
    throw PrologError(std::move(ball), msg);
  } catch (...) {
    abort_query();
    throw;
  }
}

void Machine::abort_query() {
  for (Table* t : table_stack_) {
    for (Table* x : t->scc) {
      x->state = Table::Fresh;
      x->answers.clear();
      x->keys.clear();
      x->leader = nullptr;
      x->stack_pos = -1;
    }
    t->scc.clear();
    t->state = Table::Fresh;
    t->answers.clear();
    t->keys.clear();
    t->leader = nullptr;
    t->stack_pos = -1;
  }
  table_stack_.clear();
  query_open = false;
}

void Machine::close_query() {
  if (nested_open_) {
    nested_open_ = false;
    return;
  }
  if (query_depth_ == 0) return;
  abort_query();
  B = query_base_b_;
  undo_trail(query_base_tr_);
  H = query_base_h_;
  Machine_set_hb(*this);
  pop_collectors(0);
  --query_depth_;
  if (query_depth_ == 0) {
    graveyard.clear();
    old_lists.clear();
    old_indexes.clear();
    for (Pred* p : preds_with_dead) purge_dead(p);
    preds_with_dead.clear();
  }
}

void Machine::purge_dead(Pred* p) {
  if (p->dead == 0) return;
  auto fresh = std::make_unique<std::vector<Clause*>>();
  for (Clause* c : *p->clauses) {
    if (c->died == UINT64_MAX)
      fresh->push_back(c);
    else if (c->layer == 0)
      delete c;  // clauses of an open layer are freed by pop_layer
  }
  p->clauses = std::move(fresh);
  p->dead = 0;
  p->index.clear();
  p->index_valid = false;
}

}  // namespace strata::logic
