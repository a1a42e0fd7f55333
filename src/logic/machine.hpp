// The engine's internals: cells, symbol tables, the clause database and the abstract machine.
//
// Terms at run time are 64-bit cells on a heap (one mmap'd region per engine, so cells never
// move). The low three bits are a tag:
//   REF  pointer to a cell (an unbound variable points to itself)
//   ATM  symbol id << 3            INT  61-bit signed value << 3
//   STR  pointer to a FUN header cell followed by the arguments
//   FUN  functor id << 3 (only as the first cell of a structure)
//   FLT  pointer to one cell holding the raw bits of a double
//   LST  pointer to two cells, head and tail (the '[|]'/2 structure, without a header)
//   TVAR variable index << 3 (only in clause templates)
// Clause templates (the compiled form of stored clauses, findall results, table answers and
// exception balls) use the same cells in arena memory, with TVAR for their variables.
//
// Control: environments (continuation frames) live on the heap; choicepoints on their own
// stack. Head unification runs directly against templates, binding first occurrences of clause
// variables without creating cells (the WAM's get_variable). Disjunction, if-then-else and
// negation in clause bodies are compiled into auxiliary predicates whose cut is transparent.
#pragma once

#include <chrono>
#include <cstdint>
#include <cstring>
#include <deque>
#include <memory>
#include <ostream>
#include <string>
#include <string_view>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "strata/logic/engine.hpp"

namespace strata::logic {

using Cell = uint64_t;

enum : uint64_t { TAG_REF = 0, TAG_ATM = 1, TAG_INT = 2, TAG_STR = 3, TAG_FUN = 4, TAG_FLT = 5, TAG_TVAR = 6, TAG_LST = 7 };

inline uint64_t tag_of(Cell c) { return c & 7; }
inline Cell* ptr_of(Cell c) { return reinterpret_cast<Cell*>(c & ~uint64_t(7)); }
inline Cell mk_ref(Cell* p) { return reinterpret_cast<uint64_t>(p); }
inline Cell mk_str(Cell* p) { return reinterpret_cast<uint64_t>(p) | TAG_STR; }
inline Cell mk_lst(Cell* p) { return reinterpret_cast<uint64_t>(p) | TAG_LST; }
inline Cell mk_flt(Cell* p) { return reinterpret_cast<uint64_t>(p) | TAG_FLT; }
inline Cell mk_atom(uint32_t s) { return (uint64_t(s) << 3) | TAG_ATM; }
inline Cell mk_int(int64_t v) { return (uint64_t(v) << 3) | TAG_INT; }
// A FUN header carries the functor id and, in its top 24 bits, the arity.
inline Cell mk_fun(uint32_t f, uint32_t arity) { return (uint64_t(arity) << 40) | (uint64_t(f) << 3) | TAG_FUN; }
inline uint32_t fun_arity(Cell c) { return uint32_t(c >> 40); }
inline Cell mk_tvar(uint32_t i) { return (uint64_t(i) << 3) | TAG_TVAR; }
// In clause code, the first occurrence of a variable (in head-then-body order) carries this
// bit, so head unification binds it without looking and environments need no initialisation.
constexpr uint64_t kFirstOcc = uint64_t(1) << 63;
inline int64_t int_of(Cell c) { return int64_t(c) >> 3; }
inline uint32_t atom_of(Cell c) { return uint32_t(c >> 3); }
inline uint32_t fun_of(Cell c) { return uint32_t((c >> 3) & 0xFFFFFFFFu); }
inline uint32_t tvar_of(Cell c) { return uint32_t((c >> 3) & 0xFFFFFFFFu); }
inline double flt_of(Cell c) {
  double d;
  std::memcpy(&d, ptr_of(c), sizeof d);
  return d;
}
constexpr int64_t kIntMax = (int64_t(1) << 60) - 1;
constexpr int64_t kIntMin = -(int64_t(1) << 60);
inline bool fits_int(int64_t v) { return v >= kIntMin && v <= kIntMax; }

inline Cell deref(Cell c) {
  while (tag_of(c) == TAG_REF) {
    Cell n = *ptr_of(c);
    if (n == c) return c;
    c = n;
  }
  return c;
}
inline bool is_unbound(Cell c) { return tag_of(c) == TAG_REF; }  // on a dereferenced cell
inline bool is_callable_tag(Cell c) { return tag_of(c) == TAG_ATM || tag_of(c) == TAG_STR || tag_of(c) == TAG_LST; }

// ---------------------------------------------------------------------------------------------
// Symbols and functors, per engine.

class Symbols {
 public:
  uint32_t intern(std::string_view s);
  const std::string& name(uint32_t id) const { return names_[id]; }
  size_t size() const { return names_.size(); }

 private:
  std::deque<std::string> names_;  // stable addresses for the string_view keys
  std::unordered_map<std::string_view, uint32_t> map_;
};

struct Functor {
  uint32_t name;
  uint32_t arity;
};

// Well-known atoms, interned first so their ids are constants.
enum WellKnown : uint32_t {
  A_NIL, A_TRUE, A_FAIL, A_FALSE, A_COMMA, A_SEMI, A_ARROW, A_SOFTARROW, A_NOT, A_NOT2, A_CUT, A_CALL,
  A_NECK, A_DOT_LIST, A_CURLY, A_MINUS, A_PLUS, A_EQ, A_ERROR, A_VAR_NAME, A_EMPTY_ATOM, A_BAR,
  A_CARET, A_SLASH, A_END_OF_FILE, A_LT, A_GT, A_COUNT
};

// ---------------------------------------------------------------------------------------------
// Arena: chunked memory that never moves, for templates and code.

class Arena {
 public:
  Cell* alloc(size_t n);
  void clear() { chunks_.clear(); used_ = cap_ = 0; }
  /// Forgets the contents but keeps the first chunk for reuse.
  void reset() {
    if (chunks_.size() > 1) chunks_.resize(1);
    if (!chunks_.empty()) {
      used_ = 0;
      cap_ = first_cap_;
    }
  }

 private:
  std::vector<std::unique_ptr<Cell[]>> chunks_;
  size_t used_ = 0, cap_ = 0, first_cap_ = 0;
};

// ---------------------------------------------------------------------------------------------
// The clause database.

struct Pred;
class Machine;

using BuiltinFn = bool (*)(Machine&, Cell* args);

struct Goal {
  Pred* pred = nullptr;
  uint32_t arity = 0;
  const Cell* args = nullptr;  // template cells
};

struct Clause {
  Pred* pred = nullptr;
  const Cell* head = nullptr;  // arity template cells
  const Goal* body = nullptr;  // null for a fact; else ends with a Goal whose pred is the PROCEED pred
  uint32_t nvars = 0;
  uint64_t born = 0;
  uint64_t died = UINT64_MAX;
  size_t layer = 0;
  Arena arena;
  std::vector<Goal> goals;
  Cell stored_term = 0;  // template of the whole clause (H :- B), for clause/2 and retract/1
  uint32_t stored_nvars = 0;
  Cell key0 = 0;         // first-argument index key, 0 when a variable (or arity 0)
};

struct ArgIndex {
  std::unordered_map<Cell, std::vector<Clause*>> buckets;
  std::vector<Clause*> var_only;  // clauses whose indexed argument is a variable
};

enum class PredKind : uint8_t { User, Builtin, Control, Proceed };

enum ControlId : uint8_t {
  C_NONE, C_CUT, C_CUT_LOCAL, C_SOFTCUT, C_CALL, C_FINDALL, C_FINDALL4, C_FA_COLLECT, C_CATCH, C_CATCH_EXIT,
  C_THROW, C_NOT_PROVABLE, C_TABLE_ADD, C_STOP, C_TRUE, C_FAIL, C_BETWEEN, C_FORALL, C_CALL_CLEANUP
};

struct Table;

struct Pred {
  uint32_t functor = 0;
  uint32_t name = 0;
  uint32_t arity = 0;
  PredKind kind = PredKind::User;
  ControlId control = C_NONE;
  BuiltinFn fn = nullptr;
  bool dynamic = false;
  bool defined = false;      // has had clauses or a dynamic declaration
  bool library = false;      // defined by strata's library: a user file's clauses replace it
  bool transparent = false;  // auxiliary predicate: `!` cuts the caller's clause
  bool aux = false;  // an auxiliary predicate (control constructs, meta-call skeletons): never in a layer
  bool tabled = false;
  std::unique_ptr<std::vector<Clause*>> clauses = std::make_unique<std::vector<Clause*>>();
  std::vector<std::unique_ptr<ArgIndex>> index;  // per argument, built lazily
  size_t dead = 0;                                // retracted clauses still in `clauses`
  bool index_valid = false;
  std::unordered_map<std::string, std::unique_ptr<Table>> tables;
};

// ---------------------------------------------------------------------------------------------
// Tabling.

struct Table {
  enum State : uint8_t { Fresh, Evaluating, Incomplete, Complete } state = Fresh;
  std::vector<std::pair<Cell, uint32_t>> answers;  // templates of the argument tuple '$t'(A1..An), nvars
  std::unordered_set<std::string> keys;
  Arena arena;
  int stack_pos = -1;
  int min_dep = 0;
  bool read_incomplete = false;  // its current pass consumed answers of a table not yet complete
  std::vector<Table*> scc;  // for a leader: tables whose completion waits on it
  Table* leader = nullptr;  // for an Incomplete table: the leader of its SCC
  Pred* pred = nullptr;
  Cell call_template = 0;
  uint32_t call_nvars = 0;
};

// ---------------------------------------------------------------------------------------------
// Control structures.

struct Env {
  Env* ce;            // continuation environment
  const Goal* cp;     // continuation goal
  uint64_t cut_b;     // choicepoint height `!` cuts back to
  uint64_t local_b;   // choicepoint height at this call (for if-then-else in auxiliaries)
  uint64_t depth;
  // followed by the clause's variable slots
};
constexpr size_t kEnvHeader = 5;
static_assert(sizeof(Env) == kEnvHeader * sizeof(Cell));
inline Cell* env_slots(Env* e) { return reinterpret_cast<Cell*>(e) + kEnvHeader; }

enum class ChoiceKind : uint8_t { Clauses, Barrier, Catch, Findall, TableAnswers, Between, Stop };

struct Choice {
  ChoiceKind kind;
  uint32_t arity;
  Cell* h;
  size_t tr;
  Env* ce;
  const Goal* cp;
  uint64_t cut_b;
  uint64_t depth;
  Cell* args;
  // Clauses
  Pred* pred;
  const std::vector<Clause*>* list;
  uint32_t next, end;
  uint64_t gen;
  // Catch: active flag (trailed), Findall: collector index, TableAnswers: table, Between: counter
  Cell active;
  size_t aux;
  Table* table;
  int64_t i1, i2;
};

struct TrailEntry {
  Cell* addr;
  Cell old;
};

// A Prolog exception in flight inside the machine (ball is a heap term).
struct PlThrow {
  Cell ball;
};

struct Collector {
  Arena arena;
  std::vector<std::pair<Cell, uint32_t>> items;  // templates and their variable counts
};

// A region of virtual memory reserved up front; pages are committed as they are touched.
class Region {
 public:
  Region() = default;
  explicit Region(size_t bytes);
  ~Region();
  Region(const Region&) = delete;
  Region& operator=(const Region&) = delete;
  Region& operator=(Region&& o) noexcept {
    std::swap(base_, o.base_);
    std::swap(size_, o.size_);
    return *this;
  }
  char* base() const { return base_; }
  size_t size() const { return size_; }

 private:
  char* base_ = nullptr;
  size_t size_ = 0;
};

// ---------------------------------------------------------------------------------------------

struct Number {
  bool is_int = true;
  int64_t i = 0;
  double f = 0;
  double as_double() const { return is_int ? double(i) : f; }
};

struct PairHash {
  size_t operator()(const std::pair<Cell*, Cell*>& p) const {
    return std::hash<uint64_t>()(reinterpret_cast<uint64_t>(p.first) * 0x9E3779B97F4A7C15ULL ^
                                 reinterpret_cast<uint64_t>(p.second));
  }
};

class Machine {
 public:
  explicit Machine(EngineOptions opts);
  ~Machine();

  EngineOptions opts;
  Symbols syms;
  OpTable ops;
  std::ostream* out = nullptr;
  std::vector<std::string> warnings;

  // --- functors and predicates
  uint32_t functor(uint32_t name, uint32_t arity);
  uint32_t functor(std::string_view name, uint32_t arity) { return functor(syms.intern(name), arity); }
  const Functor& functor_info(uint32_t f) const { return functors_[f]; }
  Pred* pred(uint32_t functor_id);
  Pred* pred(std::string_view name, uint32_t arity) { return pred(functor(name, arity)); }
  Pred* lookup_pred(uint32_t functor_id) const {
    return functor_id < preds_.size() ? preds_[functor_id].get() : nullptr;
  }
  std::string pred_name(const Pred* p) const;

  // --- heap
  Cell* H = nullptr;
  Cell* heap_base = nullptr;
  Cell* heap_limit = nullptr;
  Cell* alloc(size_t n) {
    Cell* p = H;
    if (static_cast<size_t>(heap_limit - H) < n) heap_overflow(n);
    H += n;
    return p;
  }
  /// Checks, before a builtin builds a structure of `n` cells through a C++ buffer (length/2's
  /// list), that the heap (and Limits::max_resident_bytes) has room for it: the buffer must not
  /// take the memory the heap would be refused.
  void need_heap(size_t n) {
    if (static_cast<size_t>(heap_limit - H) < n) heap_overflow(n);
  }
  Cell new_var() {
    Cell* p = alloc(1);
    *p = mk_ref(p);
    return *p;
  }
  Cell new_float(double d) {
    Cell* p = alloc(1);
    std::memcpy(p, &d, sizeof d);
    return mk_flt(p);
  }
  Cell new_int(int64_t v);  // throws an evaluation error outside the 61-bit range
  Cell make_struct(uint32_t functor_id, const Cell* args, uint32_t n);
  Cell make_list(const std::vector<Cell>& items, Cell tail);
  Cell make_cons(Cell head, Cell tail) {
    Cell* p = alloc(2);
    p[0] = head;
    p[1] = tail;
    return mk_lst(p);
  }

  // --- binding and trail
  std::vector<TrailEntry> trail;
  Cell* HB = nullptr;  // heap top at the most recent choicepoint
  [[gnu::always_inline]] void bind(Cell* var, Cell value) {
    if (var < HB) trail.push_back({var, *var});
    *var = value;
  }
  void trail_value(Cell* addr) { trail.push_back({addr, *addr}); }
  void undo_trail(size_t to);
  bool unify(Cell a, Cell b) {
    a = deref(a);
    b = deref(b);
    if (a == b) return true;
    if (tag_of(a) == TAG_REF) {
      if (tag_of(b) == TAG_REF && ptr_of(b) > ptr_of(a))
        bind(ptr_of(b), a);  // the younger variable points to the older
      else
        bind(ptr_of(a), b);
      return true;
    }
    if (tag_of(b) == TAG_REF) {
      bind(ptr_of(b), a);
      return true;
    }
    if (tag_of(a) != tag_of(b) || tag_of(a) == TAG_ATM || tag_of(a) == TAG_INT) return false;
    return unify_compound(a, b);
  }
  bool unify_compound(Cell a, Cell b);

  // --- term utilities
  int compare(Cell a, Cell b);  // standard order: <0, 0, >0
  bool is_list(Cell c);
  bool list_to_vector(Cell l, std::vector<Cell>& out);  // false unless a proper list
  Cell copy_term(Cell t);
  bool variant(Cell a, Cell b);
  void term_variables(Cell t, std::vector<Cell>& vars);
  bool is_ground(Cell t);
  // Walks over terms count their nodes against a budget that only a cyclic term (or one far
  // larger than the heap) exceeds; then they raise representation_error(cyclic_term).
  void check_node_budget(size_t& visited);
  uint32_t principal_functor(Cell c);  // STR, LST, ATM (arity 0); c dereferenced and callable
  Cell arg_of(Cell c, uint32_t i);     // i 0-based, c STR or LST

  // Templates: heap term -> arena cells with TVAR variables (numbered in first-appearance
  // order; `nvars` out), and back.
  Cell store(Cell t, Arena& arena, uint32_t* nvars, std::unordered_map<Cell*, uint32_t>* varmap = nullptr);
  Cell instantiate(Cell tmpl, Cell* frame);  // frame: nvars cells, 0 = fresh
  std::string variant_key(Cell t);           // a string equal for variants, different otherwise

  // AST conversion
  Cell from_ast(const Ast& a, std::unordered_map<std::string, Cell>& vars);
  Ast to_ast(Cell c, std::unordered_map<Cell*, std::string>* names = nullptr);
  std::string format(Cell c, bool quoted = true, bool ignore_ops = false);
  Cell atom_cell(std::string_view s) { return mk_atom(syms.intern(s)); }
  std::string text_of(Cell c);  // atom, number or code/char list as text; throws type errors

  // --- errors (throw PlThrow with an ISO error term)
  [[noreturn]] void throw_term(Cell ball);
  [[noreturn]] void instantiation_error();
  [[noreturn]] void type_error(std::string_view type, Cell culprit);
  [[noreturn]] void domain_error(std::string_view domain, Cell culprit);
  [[noreturn]] void existence_error(std::string_view kind, Cell culprit);
  [[noreturn]] void evaluation_error(std::string_view what);
  [[noreturn]] void representation_error(std::string_view what);
  [[noreturn]] void permission_error(std::string_view action, std::string_view type, Cell culprit);
  [[noreturn]] void memory_exceeded();
  /// alloc(n) past heap_limit: throws unless heap_limit is a soft bound below the heap's end
  /// (set from Limits::max_resident_bytes) that a fresh sample of resident memory raises.
  void heap_overflow(size_t n);
  /// Samples resident memory (Limits::max_resident_bytes): throws when it is above the ceiling,
  /// else sets heap_limit so that the heap grows by no more than the memory still allowed.
  void check_resident();
  Cell pred_indicator(uint32_t name, uint32_t arity);

  // --- arithmetic
  Number eval(Cell c, int depth = 0);
  Cell number_cell(const Number& n);
  int num_compare(const Number& a, const Number& b);

  // --- the database
  void consult(std::string_view text, const std::string& name);
  void add_clause_term(Cell term, bool at_end, const Location* loc);
  Clause* compile_clause(Cell term, const Location* loc);
  void run_directive(Cell goal, const Location& loc);
  uint64_t generation = 1;
  size_t current_layer = 0;
  std::vector<Clause*> layer_clauses;  // in order of addition, for pop_layer
  std::vector<std::unique_ptr<Clause>> graveyard;  // retracted clauses, freed when no query runs
  std::vector<std::unique_ptr<std::vector<Clause*>>> old_lists;
  std::vector<std::unique_ptr<ArgIndex>> old_indexes;
  std::vector<Pred*> preds_with_dead;
  void invalidate_index(Pred* p);
  void retract_clause(Clause* c);
  void free_clause(Clause* c);
  bool loading_user = false;  // consulting a user file (library predicates become replaceable)
  bool in_query() const { return query_depth_ > 0; }

  // --- running
  /// Opens a top-level query for `goal`; returns false if another is open.
  void open_query(Cell goal);
  bool next_solution();  // throws PrologError, LimitExceeded, HaltRequest
  void close_query();
  Cell query_goal = 0;
  bool query_open = false;
  std::vector<std::pair<std::string, Cell>> query_vars;
  size_t count_clauses() const;
  size_t ground_term_count() const { return ground_pool_.size(); }

  // --- statistics
  uint64_t inferences = 0;
  uint64_t choicepoints_made = 0;

  // Called by builtins
  std::unordered_set<std::string> remembered;  // '$remember'/1
  void clear_tables();
  uint64_t rng_state_ = 0x853c49e6748fea9bULL;
  void push_between(Cell* args, int64_t next, int64_t hi);
  // findall/3 collectors, a stack; objects are kept for reuse (collector_top_ is the live size).
  std::vector<std::unique_ptr<Collector>> collectors_;
  size_t collector_top_ = 0;
  size_t push_collector() {
    if (collector_top_ == collectors_.size()) collectors_.push_back(std::make_unique<Collector>());
    Collector& c = *collectors_[collector_top_];
    c.arena.reset();
    c.items.clear();
    return collector_top_++;
  }
  void pop_collectors(size_t to) { collector_top_ = std::min(collector_top_, to); }
  std::unordered_map<uint32_t, std::pair<std::unique_ptr<Arena>, Cell>> globals;  // nb_setval
  uint64_t flag_unknown_fails() const { return opts.unknown_fails; }

  // Choicepoint stack (public for builtins that inspect it)
  Choice* cps = nullptr;
  size_t B = 0;
  size_t cp_limit = 0;

  // Registers of the running machine
  const Goal* P = nullptr;
  Env* E = nullptr;
  Cell A[256];

 private:
  friend class Engine;
  std::deque<Functor> functors_;
  std::unordered_map<uint64_t, uint32_t> functor_map_;
  std::vector<std::unique_ptr<Pred>> preds_;
  Region heap_region_, cp_region_;
  Arena code_;  // static bodies (query, proceed, ...)

  Pred* proceed_pred_ = nullptr;
  Pred* stop_pred_ = nullptr;
  Pred* fail_pred_ = nullptr;
  Pred* fa_collect_pred_ = nullptr;
  Pred* catch_exit_pred_ = nullptr;
  Pred* table_add_pred_ = nullptr;
  Pred* call1_pred_ = nullptr;
  Goal proceed_goal_;
  Goal stop_body_[1];
  Goal fa_body_[3];
  Goal catch_exit_body_[2];
  Goal table_body_[2];
  Cell tmpl_vars_[4];

  // Meta-call cache: skeleton key -> auxiliary predicate.
  std::unordered_map<std::string, Pred*> meta_cache_;
  uint32_t aux_counter_ = 0;

  // Tabling
  std::vector<Table*> table_stack_;
  uint64_t table_answers_total_ = 0;

  // Limits
  uint64_t step_limit_ = 0;
  std::chrono::steady_clock::time_point deadline_;
  bool has_deadline_ = false;
  uint64_t next_time_check_ = 0;
  Cell* heap_end_ = nullptr;       ///< the heap region's end (heap_limit may be a soft bound below it)
  Cell* heap_touched_ = nullptr;   ///< the highest heap top seen (its pages are resident already)
  std::chrono::steady_clock::time_point next_rss_sample_{};
  int query_depth_ = 0;
  size_t query_base_b_ = 0;
  Cell* query_base_h_ = nullptr;

  std::vector<std::pair<Cell, Cell>> ustack_;  // unification work stack
  // Hash-consed ground terms of clause code (see intern_ground).
  std::unordered_map<std::string, Cell> ground_pool_;
  Arena ground_arena_;
  Cell intern_ground(Cell t);
  std::vector<Cell> findall_items_, findall_frame_;
  std::vector<Cell> walk_stack_, key_stack_;  // scratch stacks of is_ground and variant_key
  std::vector<Cell*> key_vars_;

  void init_builtins();
  void load_library();
  Pred* make_control(std::string_view name, uint32_t arity, ControlId id);
  Pred* new_aux_pred(uint32_t arity, bool transparent);

  // Compilation
  struct CompileCtx;
  void compile_body(CompileCtx& cx, Cell body, std::vector<Goal>& out, bool transparent_context);
  const Cell* compile_args(CompileCtx& cx, Cell goal, uint32_t n);
  Cell compile_term(CompileCtx& cx, Cell t);
  Pred* compile_aux(CompileCtx& cx, const std::vector<Cell>& bodies, bool transparent, std::vector<Cell>& vars_out,
                    Cell construct);
  void add_compiled(Clause* c, bool at_end);

  // Execution
  // Runs until a solution (true) or until backtracking pops the innermost barrier (false).
  // `resume`: start by backtracking into the most recent choicepoint.
  bool run(bool resume);
  bool backtrack();
  bool try_clauses(Choice* cp_or_null, Pred* p, const std::vector<Clause*>* list, uint32_t from, uint32_t end,
                   uint64_t gen, Env* ce, const Goal* cp, uint64_t cut_b, uint64_t depth, uint64_t caller_cut);
  bool call_pred(Pred* p, uint32_t arity, Env* ce, const Goal* cp, uint64_t cut_b, uint64_t depth);
  bool call_user(Pred* p, uint32_t arity, Env* ce, const Goal* cp, uint64_t depth, uint64_t caller_cut);
  bool meta_call(Cell goal, const Cell* extra, uint32_t nextra, Env* ce, const Goal* cp, uint64_t depth);
  bool control(Pred* p, uint32_t arity, Env* e, Env* ce, const Goal* cp, uint64_t cut_b, uint64_t depth);
  bool head_unify(Cell tmpl, Cell t, Cell* frame);
  Cell build(Cell tmpl, Cell* frame);
  // Inline first steps of build/head_unify for the common argument kinds.
  Cell build_arg(Cell t, Cell* frame) {
    switch (tag_of(t)) {
      case TAG_TVAR: {
        Cell& s = frame[tvar_of(t)];
        if (t & kFirstOcc) s = new_var();
        return s;
      }
      case TAG_STR:
      case TAG_LST: return build(t, frame);
      default: return t;
    }
  }
  bool unify_arg(Cell t, Cell g, Cell* frame) {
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
      default: return head_unify(t, g, frame);
    }
  }
  Choice& push_choice(ChoiceKind k, uint32_t arity, Env* ce, const Goal* cp, uint64_t cut_b, uint64_t depth);
  void cut_to(size_t b);
  // Unwinds to the innermost active catch/3 whose catcher unifies with `ball` and starts its
  // recovery (result in `ok`): true. At a barrier or the bottom: false, ball left in thrown_.
  bool handle_throw(Cell ball, bool& ok);
  Cell thrown_ = 0;
  std::vector<Cell> scratch_ = std::vector<Cell>(64);
  Goal nested_body_[3];
  Env* query_env_ = nullptr;
  bool query_started_ = false;
  bool nested_open_ = false;
  Cell nested_goal_ = 0;
  size_t query_base_tr_ = 0;
  uint64_t inferences_at_start_ = 0;
  void heap_base_init();
  void abort_query();
  void purge_dead(Pred* p);
  Ast to_ast_safe(Cell c);
  std::string describe_error(Cell ball);
  Env* make_env(const Goal* body, uint32_t nslots, Env* ce, const Goal* cp, uint64_t cut_b, uint64_t depth);
  const std::vector<Clause*>* select_clauses(Pred* p, uint32_t arity);
  bool call_tabled(Pred* p, uint32_t arity, Env* ce, const Goal* cp, uint64_t depth);
 public:
  /// Proves `goal` once inside the running machine (or runs `body` in `env` when given);
  /// bindings are kept on success. Used for directives met while a query is open.
  bool solve_nested(Cell goal, const Goal* body, Env* env);
 private:
  void evaluate_table(Pred* p, Table* t);
  void table_pass(Pred* p, Table* t);
  bool return_answers(Table* t, uint32_t arity, Env* ce, const Goal* cp, uint64_t depth, size_t from);
  void check_limits();
  void reset_to_base();

  friend void register_builtins(Machine& m);
};

void register_builtins(Machine& m);
extern const char* const kLibraryText;

}  // namespace strata::logic
