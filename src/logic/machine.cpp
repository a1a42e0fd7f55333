// Terms, tables, unification, ordering, templates and conversions of the abstract machine.
#include "machine.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>

#include "strata/logic/writer.hpp"

namespace strata::logic {

uint32_t Symbols::intern(std::string_view s) {
  auto it = map_.find(s);
  if (it != map_.end()) return it->second;
  names_.emplace_back(s);
  uint32_t id = uint32_t(names_.size() - 1);
  map_.emplace(std::string_view(names_.back()), id);
  return id;
}

Cell* Arena::alloc(size_t n) {
  if (used_ + n > cap_) {
    // Chunks grow from 32 cells to 4096: a clause's arena (one per clause) stays small, a
    // table's or a ground-term store's soon uses large chunks.
    size_t next = chunks_.empty() ? 32 : std::min<size_t>(4096, cap_ * 2);
    size_t size = std::max<size_t>(n, next);
    chunks_.emplace_back(new Cell[size]);
    used_ = 0;
    cap_ = size;
    if (chunks_.size() == 1) first_cap_ = size;
  }
  Cell* p = chunks_.back().get() + used_;
  used_ += n;
  return p;
}

Region::Region(size_t bytes) : size_(bytes) {
  void* p = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
  if (p == MAP_FAILED) throw std::bad_alloc();
  base_ = static_cast<char*>(p);
}

Region::~Region() {
  if (base_) munmap(base_, size_);
}

// ---------------------------------------------------------------------------------------------

Machine::Machine(EngineOptions o) : opts(std::move(o)) {
  static const char* const kWellKnown[] = {"[]", "true", "fail", "false", ",", ";", "->", "*->", "\\+", "not", "!",
                                           "call", ":-", "[|]", "{}", "-", "+", "=", "error", "$VAR", "", "|",
                                           "^", "/", "end_of_file", "<", ">"};
  static_assert(sizeof(kWellKnown) / sizeof(kWellKnown[0]) == A_COUNT);
  for (const char* s : kWellKnown) syms.intern(s);

  // The heap is reserved (MAP_NORESERVE), but a reservation beyond the physical memory fails
  // or would only end in the kernel's OOM killer: clamp it.
  size_t heap_bytes = std::max<size_t>(mb_bytes(opts.limits.max_memory_mb), size_t(1) << 20);
  long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  if (pages > 0 && page > 0 && heap_bytes / size_t(page) > size_t(pages)) {
    heap_bytes = size_t(pages) * size_t(page);
    opts.limits.max_memory_mb = heap_bytes >> 20;
  }
  heap_region_ = Region(heap_bytes);
  heap_base_init();
  size_t cp_entries = std::max<size_t>(heap_bytes / 64 / sizeof(Choice), 1 << 16);
  cp_region_ = Region(cp_entries * sizeof(Choice));
  cps = reinterpret_cast<Choice*>(cp_region_.base());
  cp_limit = cp_entries;

  proceed_pred_ = pred("$proceed", 0);
  proceed_pred_->kind = PredKind::Proceed;
  proceed_goal_.pred = proceed_pred_;
  for (uint32_t i = 0; i < 4; ++i) tmpl_vars_[i] = mk_tvar(i);
  init_builtins();
  load_library();
}

void Machine::heap_base_init() {
  heap_base = reinterpret_cast<Cell*>(heap_region_.base());
  heap_limit = heap_base + heap_region_.size() / sizeof(Cell);
  heap_end_ = heap_limit;
  heap_touched_ = heap_base;
  H = heap_base;
  HB = heap_base;
}

// Clauses are held by raw pointers in their predicates' lists (the graveyard owns retracted
// ones, which may still be listed): every other clause is freed here, once.
Machine::~Machine() {
  std::unordered_set<Clause*> owned, live;
  for (const auto& g : graveyard) owned.insert(g.get());
  auto collect = [&](const std::vector<Clause*>& list) {
    for (Clause* c : list)
      if (c && !owned.count(c)) live.insert(c);
  };
  for (const auto& p : preds_)
    if (p && p->clauses) collect(*p->clauses);
  for (const auto& l : old_lists)
    if (l) collect(*l);
  // An open layer's clauses: in their lists, or, retracted and purged, only here (purge_dead
  // leaves them to pop_layer).
  for (Clause* c : layer_clauses)
    if (c && !owned.count(c)) live.insert(c);
  for (Clause* c : live) delete c;
}

uint32_t Machine::functor(uint32_t name, uint32_t arity) {
  uint64_t key = (uint64_t(name) << 32) | arity;
  auto it = functor_map_.find(key);
  if (it != functor_map_.end()) return it->second;
  uint32_t id = uint32_t(functors_.size());
  functors_.push_back({name, arity});
  functor_map_.emplace(key, id);
  return id;
}

Pred* Machine::pred(uint32_t f) {
  if (f >= preds_.size()) preds_.resize(f + 1);
  auto& p = preds_[f];
  if (!p) {
    p = std::make_unique<Pred>();
    p->functor = f;
    p->name = functors_[f].name;
    p->arity = functors_[f].arity;
  }
  return p.get();
}

std::string Machine::pred_name(const Pred* p) const {
  return format_atom(syms.name(p->name)) + "/" + std::to_string(p->arity);
}

Cell Machine::new_int(int64_t v) {
  if (!fits_int(v)) evaluation_error("int_overflow");
  return mk_int(v);
}

Cell Machine::make_struct(uint32_t f, const Cell* args, uint32_t n) {
  if (n == 0) return mk_atom(functors_[f].name);
  if (n == 2 && functors_[f].name == A_DOT_LIST) return make_cons(args[0], args[1]);
  Cell* p = alloc(n + 1);
  p[0] = mk_fun(f, n);
  for (uint32_t i = 0; i < n; ++i) p[i + 1] = args[i];
  return mk_str(p);
}

Cell Machine::make_list(const std::vector<Cell>& items, Cell tail) {
  if (items.empty()) return tail;
  Cell* p = alloc(2 * items.size());
  for (size_t i = 0; i < items.size(); ++i) {
    p[2 * i] = items[i];
    p[2 * i + 1] = i + 1 < items.size() ? mk_lst(p + 2 * i + 2) : tail;
  }
  return mk_lst(p);
}

void Machine::undo_trail(size_t to) {
  while (trail.size() > to) {
    TrailEntry& t = trail.back();
    *t.addr = t.old;
    trail.pop_back();
  }
}

bool Machine::unify_compound(Cell a, Cell b) {
  size_t base = ustack_.size();
  // After many steps, remember the compound pairs under way: meeting one again means the
  // terms are cyclic (rational trees), and the pair is taken as equal (bisimulation).
  size_t steps = 0;
  std::unique_ptr<std::unordered_set<std::pair<Cell*, Cell*>, PairHash>> seen;
  auto revisit = [&](Cell* pa, Cell* pb) {
    if (++steps < (size_t(1) << 16)) return false;
    if (!seen) seen = std::make_unique<std::unordered_set<std::pair<Cell*, Cell*>, PairHash>>();
    return !seen->emplace(pa, pb).second;
  };
  for (;;) {
    a = deref(a);
    b = deref(b);
    if (a != b) {
      uint64_t ta = tag_of(a), tb = tag_of(b);
      if (ta == TAG_REF) {
        if (tb == TAG_REF) {
          if (ptr_of(a) < ptr_of(b))
            bind(ptr_of(b), a);
          else
            bind(ptr_of(a), b);
        } else {
          bind(ptr_of(a), b);
        }
      } else if (tb == TAG_REF) {
        bind(ptr_of(b), a);
      } else if (ta != tb) {
        goto fail;
      } else if (ta == TAG_STR) {
        Cell* pa = ptr_of(a);
        Cell* pb = ptr_of(b);
        if (pa[0] != pb[0]) goto fail;
        if (!revisit(pa, pb)) {
          uint32_t n = fun_arity(pa[0]);
          for (uint32_t i = 1; i < n; ++i) ustack_.emplace_back(pa[i], pb[i]);
          a = pa[n];
          b = pb[n];
          continue;
        }
      } else if (ta == TAG_LST) {
        Cell* pa = ptr_of(a);
        Cell* pb = ptr_of(b);
        if (revisit(pa, pb)) goto next;
        ustack_.emplace_back(pa[0], pb[0]);
        a = pa[1];
        b = pb[1];
        continue;
      } else if (ta == TAG_FLT) {
        if (*ptr_of(a) != *ptr_of(b)) goto fail;
      } else {
        goto fail;  // distinct atoms or integers
      }
    }
  next:
    if (ustack_.size() == base) return true;
    a = ustack_.back().first;
    b = ustack_.back().second;
    ustack_.pop_back();
  }
fail:
  ustack_.resize(base);
  return false;
}

void Machine::check_node_budget(size_t& visited) {
  if (++visited > size_t(H - heap_base) * 4 + (size_t(1) << 22)) representation_error("cyclic_term");
}

// Standard order: Var < Number < Atom < Compound.
static int type_rank(Cell c) {
  switch (tag_of(c)) {
    case TAG_REF: return 0;
    case TAG_FLT:
    case TAG_INT: return 1;
    case TAG_ATM: return 3;
    default: return 4;
  }
}

int Machine::compare(Cell a, Cell b) {
  std::vector<std::pair<Cell, Cell>> stack;
  size_t visited = 0;
  for (;;) {
    check_node_budget(visited);
    a = deref(a);
    b = deref(b);
    if (a != b) {
      int ra = type_rank(a), rb = type_rank(b);
      if (ra != rb) return ra < rb ? -1 : 1;
      switch (ra) {
        case 0: return ptr_of(a) < ptr_of(b) ? -1 : 1;
        case 1: {
          bool fa = tag_of(a) == TAG_FLT, fb = tag_of(b) == TAG_FLT;
          if (!fa && !fb) return int_of(a) < int_of(b) ? -1 : 1;
          double x = fa ? flt_of(a) : double(int_of(a));
          double y = fb ? flt_of(b) : double(int_of(b));
          if (x < y) return -1;
          if (x > y) return 1;
          if (fa != fb) return fa ? -1 : 1;  // 1.0 @< 1
          if (fa && std::signbit(x) != std::signbit(y)) return std::signbit(x) ? -1 : 1;  // -0.0 @< 0.0
          break;
        }
        case 3: {
          int c = syms.name(atom_of(a)).compare(syms.name(atom_of(b)));
          if (c != 0) return c < 0 ? -1 : 1;
          break;
        }
        default: {
          uint32_t fa = principal_functor(a), fb = principal_functor(b);
          const Functor& x = functors_[fa];
          const Functor& y = functors_[fb];
          if (x.arity != y.arity) return x.arity < y.arity ? -1 : 1;
          if (x.name != y.name) {
            int c = syms.name(x.name).compare(syms.name(y.name));
            return c < 0 ? -1 : 1;
          }
          // push arguments right to left so the first is compared first
          for (uint32_t i = x.arity; i-- > 1;) stack.emplace_back(arg_of(a, i), arg_of(b, i));
          a = arg_of(a, 0);
          b = arg_of(b, 0);
          continue;
        }
      }
    }
    if (stack.empty()) return 0;
    a = stack.back().first;
    b = stack.back().second;
    stack.pop_back();
  }
}

uint32_t Machine::principal_functor(Cell c) {
  switch (tag_of(c)) {
    case TAG_STR: return fun_of(*ptr_of(c));
    case TAG_LST: return functor(A_DOT_LIST, 2);
    case TAG_ATM: return functor(atom_of(c), 0);
    default: return UINT32_MAX;
  }
}

Cell Machine::arg_of(Cell c, uint32_t i) {
  Cell* p = ptr_of(c);
  return tag_of(c) == TAG_LST ? p[i] : p[i + 1];
}

bool Machine::is_list(Cell l) {
  Cell slow = deref(l);
  l = slow;
  for (size_t n = 0;; ++n) {
    if (tag_of(l) == TAG_ATM) return atom_of(l) == A_NIL;
    if (tag_of(l) != TAG_LST) return false;
    l = deref(ptr_of(l)[1]);
    if (n & 1) slow = deref(ptr_of(slow)[1]);
    if (l == slow) return false;  // cyclic
  }
}

bool Machine::list_to_vector(Cell l, std::vector<Cell>& out) {
  if (!is_list(l)) return false;
  l = deref(l);
  while (tag_of(l) == TAG_LST) {
    out.push_back(ptr_of(l)[0]);
    l = deref(ptr_of(l)[1]);
  }
  return true;
}

void Machine::term_variables(Cell t, std::vector<Cell>& vars) {
  std::unordered_set<Cell*> seen;
  std::vector<Cell> stack{t};
  size_t visited = 0;
  while (!stack.empty()) {
    check_node_budget(visited);
    Cell c = deref(stack.back());
    stack.pop_back();
    switch (tag_of(c)) {
      case TAG_REF:
        if (seen.insert(ptr_of(c)).second) vars.push_back(c);
        break;
      case TAG_STR: {
        Cell* p = ptr_of(c);
        uint32_t n = fun_arity(p[0]);
        for (uint32_t i = n; i >= 1; --i) stack.push_back(p[i]);
        break;
      }
      case TAG_LST:
        stack.push_back(ptr_of(c)[1]);
        stack.push_back(ptr_of(c)[0]);
        break;
      default: break;
    }
  }
}

bool Machine::is_ground(Cell t) {
  t = deref(t);
  if (tag_of(t) != TAG_STR && tag_of(t) != TAG_LST) return tag_of(t) != TAG_REF;
  std::vector<Cell>& stack = walk_stack_;
  size_t base = stack.size();
  stack.push_back(t);
  size_t visited = 0;
  struct Restore {
    std::vector<Cell>& s;
    size_t b;
    ~Restore() { s.resize(b); }
  } restore{stack, base};
  while (stack.size() > base) {
    check_node_budget(visited);
    Cell c = deref(stack.back());
    stack.pop_back();
    switch (tag_of(c)) {
      case TAG_REF: return false;
      case TAG_STR: {
        Cell* p = ptr_of(c);
        uint32_t n = fun_arity(p[0]);
        for (uint32_t i = 1; i <= n; ++i) stack.push_back(p[i]);
        break;
      }
      case TAG_LST:
        stack.push_back(ptr_of(c)[0]);
        stack.push_back(ptr_of(c)[1]);
        break;
      default: break;
    }
  }
  return true;
}

// Templates ---------------------------------------------------------------------------------

Cell Machine::store(Cell t, Arena& arena, uint32_t* nvars, std::unordered_map<Cell*, uint32_t>* varmap) {
  std::unordered_map<Cell*, uint32_t> local;
  auto& vm = varmap ? *varmap : local;
  uint32_t count = nvars ? *nvars : 0;
  // Iterative copy: (source cell, destination slot).
  Cell root = 0;
  std::vector<std::pair<Cell, Cell*>> work{{t, &root}};
  size_t visited = 0;
  while (!work.empty()) {
    check_node_budget(visited);
    auto [c, dst] = work.back();
    work.pop_back();
    c = deref(c);
    switch (tag_of(c)) {
      case TAG_REF: {
        auto it = vm.find(ptr_of(c));
        if (it == vm.end()) it = vm.emplace(ptr_of(c), count++).first;
        *dst = mk_tvar(it->second);
        break;
      }
      case TAG_ATM:
      case TAG_INT: *dst = c; break;
      case TAG_FLT: {
        Cell* p = arena.alloc(1);
        *p = *ptr_of(c);
        *dst = mk_flt(p);
        break;
      }
      case TAG_STR: {
        Cell* s = ptr_of(c);
        uint32_t n = fun_arity(s[0]);
        Cell* p = arena.alloc(n + 1);
        p[0] = s[0];
        for (uint32_t i = n; i >= 1; --i) work.emplace_back(s[i], p + i);
        *dst = mk_str(p);
        break;
      }
      case TAG_LST: {
        Cell* s = ptr_of(c);
        Cell* p = arena.alloc(2);
        work.emplace_back(s[1], p + 1);
        work.emplace_back(s[0], p);
        *dst = mk_lst(p);
        break;
      }
      default: *dst = c; break;
    }
  }
  if (nvars) *nvars = count;
  return root;
}

Cell Machine::instantiate(Cell tmpl, Cell* frame) {
  Cell root = 0;
  std::vector<std::pair<Cell, Cell*>> work{{tmpl, &root}};
  while (!work.empty()) {
    auto [c, dst] = work.back();
    work.pop_back();
    switch (tag_of(c)) {
      case TAG_TVAR: {
        Cell& s = frame[tvar_of(c)];
        if (s == 0) s = new_var();
        *dst = s;
        break;
      }
      case TAG_FLT: *dst = new_float(flt_of(c)); break;
      case TAG_STR: {
        Cell* s = ptr_of(c);
        uint32_t n = fun_arity(s[0]);
        Cell* p = alloc(n + 1);
        p[0] = s[0];
        for (uint32_t i = n; i >= 1; --i) work.emplace_back(s[i], p + i);
        *dst = mk_str(p);
        break;
      }
      case TAG_LST: {
        Cell* s = ptr_of(c);
        Cell* p = alloc(2);
        work.emplace_back(s[1], p + 1);
        work.emplace_back(s[0], p);
        *dst = mk_lst(p);
        break;
      }
      default: *dst = c; break;
    }
  }
  return root;
}

Cell Machine::copy_term(Cell t) {
  Arena a;
  uint32_t n = 0;
  Cell tm = store(t, a, &n);
  std::vector<Cell> frame(n, 0);
  return instantiate(tm, frame.data());
}

std::string Machine::variant_key(Cell t) {
  std::string key;
  std::vector<Cell*>& vm = key_vars_;  // variables in order of appearance (few, usually)
  vm.clear();
  std::unordered_map<Cell*, uint32_t> big_vars;  // used once there are more than 32
  std::vector<Cell>& stack = key_stack_;
  stack.clear();
  stack.push_back(t);
  auto put64 = [&](uint64_t v) { key.append(reinterpret_cast<const char*>(&v), 8); };
  size_t visited = 0;
  while (!stack.empty()) {
    check_node_budget(visited);
    Cell c = deref(stack.back());
    stack.pop_back();
    switch (tag_of(c)) {
      case TAG_REF: {
        size_t idx;
        if (vm.size() <= 32) {
          idx = size_t(std::find(vm.begin(), vm.end(), ptr_of(c)) - vm.begin());
          if (idx == vm.size()) vm.push_back(ptr_of(c));
          if (vm.size() > 32)
            for (size_t i = 0; i < vm.size(); ++i) big_vars.emplace(vm[i], uint32_t(i));
        } else {
          auto it = big_vars.emplace(ptr_of(c), uint32_t(big_vars.size())).first;
          idx = it->second;
          vm.push_back(nullptr);  // keeps vm.size() > 32
        }
        put64(mk_tvar(uint32_t(idx)));
        break;
      }
      case TAG_FLT:
        put64(TAG_FLT);
        put64(*ptr_of(c));
        break;
      case TAG_STR: {
        Cell* p = ptr_of(c);
        put64(p[0]);
        uint32_t n = fun_arity(p[0]);
        for (uint32_t i = n; i >= 1; --i) stack.push_back(p[i]);
        break;
      }
      case TAG_LST:
        put64(TAG_LST);
        stack.push_back(ptr_of(c)[1]);
        stack.push_back(ptr_of(c)[0]);
        break;
      default: put64(c); break;
    }
  }
  return key;
}

bool Machine::variant(Cell a, Cell b) { return variant_key(a) == variant_key(b); }

// AST conversion ------------------------------------------------------------------------------

Cell Machine::from_ast(const Ast& a, std::unordered_map<std::string, Cell>& vars) {
  switch (a.kind) {
    case Ast::Kind::Var: {
      if (a.name == "_") return new_var();
      auto it = vars.find(a.name);
      if (it != vars.end()) return it->second;
      Cell v = new_var();
      vars.emplace(a.name, v);
      return v;
    }
    case Ast::Kind::Atom: return mk_atom(syms.intern(a.name));
    case Ast::Kind::Int:
      if (!fits_int(a.ival)) representation_error("integer_61_bit");
      return mk_int(a.ival);
    case Ast::Kind::Float: return new_float(a.fval);
    case Ast::Kind::String: {
      std::vector<Cell> codes;
      // UTF-8 decode to code points
      const std::string& s = a.name;
      for (size_t i = 0; i < s.size();) {
        unsigned char c = static_cast<unsigned char>(s[i]);
        uint32_t cp = c;
        int len = 1;
        if (c >= 0xF0) { cp = c & 0x07; len = 4; }
        else if (c >= 0xE0) { cp = c & 0x0F; len = 3; }
        else if (c >= 0xC0) { cp = c & 0x1F; len = 2; }
        for (int k = 1; k < len && i + k < s.size(); ++k) cp = (cp << 6) | (static_cast<unsigned char>(s[i + k]) & 0x3F);
        i += len;
        codes.push_back(mk_int(cp));
      }
      return make_list(codes, mk_atom(A_NIL));
    }
    case Ast::Kind::Compound: {
      uint32_t n = uint32_t(a.args.size());
      std::vector<Cell> args(n);
      for (uint32_t i = 0; i < n; ++i) args[i] = from_ast(a.args[i], vars);
      return make_struct(functor(a.name, n), args.data(), n);
    }
    case Ast::Kind::List: {
      std::vector<Cell> items;
      items.reserve(a.args.size());
      for (const Ast& e : a.args) items.push_back(from_ast(e, vars));
      Cell tail = a.tail ? from_ast(*a.tail, vars) : mk_atom(A_NIL);
      return make_list(items, tail);
    }
  }
  return mk_atom(A_NIL);
}

namespace {
struct ToAst {
  Machine& m;
  std::unordered_map<Cell*, std::string>* names;
  std::unordered_set<Cell*> path;
  int depth = 0;

  std::string var_name(Cell c) {
    if (names) {
      auto it = names->find(ptr_of(c));
      if (it != names->end()) return it->second;
    }
    return "_G" + std::to_string(ptr_of(c) - m.heap_base);  // SWI writes _123; tests fold both
  }

  [[noreturn]] void cyclic() { m.representation_error("cyclic_term"); }
  // An acyclic term nested deeper than kMaxAstDepth (the path set finds real cycles): too deep
  // to convert with bounded stack, which is a different error from a cycle.
  static constexpr int kMaxAstDepth = 100000;
  // Past it, conv stops descending and sets too_deep; to_ast discards the partial result and
  // raises representation_error(term_depth) once the recursion has unwound (throwing from
  // 100,000 frames deep is what AddressSanitizer cannot follow, and it is slow).
  bool too_deep = false;

  Ast conv(Cell c) {
    if (too_deep) return Ast::atom("$too_deep");
    c = deref(c);
    switch (tag_of(c)) {
      case TAG_REF: return Ast::var(var_name(c));
      case TAG_ATM: return Ast::atom(m.syms.name(atom_of(c)));
      case TAG_INT: return Ast::integer(int_of(c));
      case TAG_FLT: return Ast::real(flt_of(c));
      case TAG_LST: {
        if (depth + 1 > kMaxAstDepth) {
          too_deep = true;
          return Ast::atom("$too_deep");
        }
        ++depth;
        std::vector<Ast> items;
        std::vector<Cell*> added;
        while (tag_of(c) == TAG_LST) {
          Cell* p = ptr_of(c);
          if (!path.insert(p).second) cyclic();
          added.push_back(p);
          items.push_back(conv(p[0]));
          c = deref(p[1]);
        }
        std::unique_ptr<Ast> tail;
        if (!(tag_of(c) == TAG_ATM && atom_of(c) == A_NIL)) tail = std::make_unique<Ast>(conv(c));
        for (Cell* p : added) path.erase(p);
        --depth;
        return Ast::list(std::move(items), std::move(tail));
      }
      case TAG_STR: {
        Cell* p = ptr_of(c);
        if (depth + 1 > kMaxAstDepth) {
          too_deep = true;
          return Ast::atom("$too_deep");
        }
        ++depth;
        if (!path.insert(p).second) cyclic();
        const Functor& f = m.functor_info(fun_of(p[0]));
        std::vector<Ast> args;
        args.reserve(f.arity);
        for (uint32_t i = 1; i <= f.arity; ++i) args.push_back(conv(p[i]));
        path.erase(p);
        --depth;
        return Ast::compound(m.syms.name(f.name), std::move(args));
      }
      default: return Ast::atom("$bad_cell");
    }
  }
};
}  // namespace

Ast Machine::to_ast(Cell c, std::unordered_map<Cell*, std::string>* names) {
  ToAst t{*this, names, {}, 0};
  Ast a = t.conv(c);
  if (t.too_deep) representation_error("term_depth");
  return a;
}

std::string Machine::format(Cell c, bool quoted, bool ignore_ops) {
  WriteOptions wo;
  wo.quoted = quoted;
  wo.ignore_ops = ignore_ops;
  wo.numbervars = true;
  std::unordered_map<Cell*, std::string> names;
  // Name unbound variables `_G<n>` consistently with their heap position, like SWI's `_<n>`.
  return format_term(to_ast(c, &names), ops, wo);
}

std::string Machine::text_of(Cell c) {
  c = deref(c);
  switch (tag_of(c)) {
    case TAG_ATM: return syms.name(atom_of(c));
    case TAG_INT: return std::to_string(int_of(c));
    case TAG_FLT: return format(c, false);
    case TAG_REF: instantiation_error();
    case TAG_LST: {
      std::vector<Cell> items;
      if (!list_to_vector(c, items)) type_error("text", c);
      std::string s;
      for (Cell x : items) {
        x = deref(x);
        uint32_t cp;
        if (tag_of(x) == TAG_INT) {
          cp = uint32_t(int_of(x));
        } else if (tag_of(x) == TAG_ATM) {
          const std::string& n = syms.name(atom_of(x));
          s += n;
          continue;
        } else if (tag_of(x) == TAG_REF) {
          instantiation_error();
        } else {
          type_error("text", c);
        }
        if (cp < 0x80) {
          s += char(cp);
        } else if (cp < 0x800) {
          s += char(0xC0 | (cp >> 6));
          s += char(0x80 | (cp & 0x3F));
        } else if (cp < 0x10000) {
          s += char(0xE0 | (cp >> 12));
          s += char(0x80 | ((cp >> 6) & 0x3F));
          s += char(0x80 | (cp & 0x3F));
        } else {
          s += char(0xF0 | (cp >> 18));
          s += char(0x80 | ((cp >> 12) & 0x3F));
          s += char(0x80 | ((cp >> 6) & 0x3F));
          s += char(0x80 | (cp & 0x3F));
        }
      }
      return s;
    }
    default: type_error("text", c);
  }
}

// Errors --------------------------------------------------------------------------------------

void Machine::throw_term(Cell ball) { throw PlThrow{ball}; }

static Cell error_term(Machine& m, Cell formal) {
  Cell args[2] = {formal, m.new_var()};
  return m.make_struct(m.functor(A_ERROR, 2), args, 2);
}

void Machine::instantiation_error() { throw_term(error_term(*this, atom_cell("instantiation_error"))); }

void Machine::type_error(std::string_view type, Cell culprit) {
  Cell a[2] = {atom_cell(type), culprit};
  throw_term(error_term(*this, make_struct(functor("type_error", 2), a, 2)));
}

void Machine::domain_error(std::string_view domain, Cell culprit) {
  Cell a[2] = {atom_cell(domain), culprit};
  throw_term(error_term(*this, make_struct(functor("domain_error", 2), a, 2)));
}

void Machine::existence_error(std::string_view kind, Cell culprit) {
  Cell a[2] = {atom_cell(kind), culprit};
  throw_term(error_term(*this, make_struct(functor("existence_error", 2), a, 2)));
}

void Machine::evaluation_error(std::string_view what) {
  Cell a[1] = {atom_cell(what)};
  throw_term(error_term(*this, make_struct(functor("evaluation_error", 1), a, 1)));
}

void Machine::representation_error(std::string_view what) {
  Cell a[1] = {atom_cell(what)};
  throw_term(error_term(*this, make_struct(functor("representation_error", 1), a, 1)));
}

void Machine::permission_error(std::string_view action, std::string_view type, Cell culprit) {
  Cell a[3] = {atom_cell(action), atom_cell(type), culprit};
  throw_term(error_term(*this, make_struct(functor("permission_error", 3), a, 3)));
}

size_t resident_bytes() {
  static const long page = sysconf(_SC_PAGESIZE);
  int fd = ::open("/proc/self/statm", O_RDONLY | O_CLOEXEC);
  if (fd < 0) return 0;
  char buf[128];
  ssize_t n = ::read(fd, buf, sizeof buf - 1);
  ::close(fd);
  if (n <= 0 || page <= 0) return 0;
  buf[n] = 0;
  unsigned long size = 0, rss = 0;
  if (std::sscanf(buf, "%lu %lu", &size, &rss) != 2) return 0;
  return size_t(rss) * size_t(page);
}

void Machine::check_resident() {
  size_t ceiling = opts.limits.max_resident_bytes;
  if (ceiling == 0) {
    heap_limit = heap_end_;
    return;
  }
  next_rss_sample_ = std::chrono::steady_clock::now() + std::chrono::milliseconds(5);
  size_t r = resident_bytes();
  if (r == 0) {
    heap_limit = heap_end_;
    return;
  }
  if (r > ceiling)
    throw LimitExceeded("memory", "memory limit exceeded (resident memory " + std::to_string((r + (1u << 20) - 1) >> 20) +
                                      " MB, above the limit of " + std::to_string(ceiling >> 20) + " MB)");
  if (H > heap_touched_) heap_touched_ = H;
  // The heap may grow past the pages it has touched by what the ceiling still allows.
  size_t room = (ceiling - r) / sizeof(Cell);
  Cell* top = heap_touched_;
  heap_limit = size_t(heap_end_ - top) > room ? top + room : heap_end_;
}

void Machine::heap_overflow(size_t n) {
  if (heap_limit != heap_end_) {
    check_resident();
    if (static_cast<size_t>(heap_limit - H) >= n) return;
  }
  memory_exceeded();
}

void Machine::memory_exceeded() {
  throw LimitExceeded("memory", "memory limit exceeded (term heap full at the limit of " +
                                    std::to_string(opts.limits.max_memory_mb) + " MB)");
}

Cell Machine::pred_indicator(uint32_t name, uint32_t arity) {
  Cell a[2] = {mk_atom(name), mk_int(arity)};
  return make_struct(functor(A_SLASH, 2), a, 2);
}

}  // namespace strata::logic
