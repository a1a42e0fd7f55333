// Arithmetic evaluation (is/2 and comparison), following SWI-Prolog without bignums:
// integers are 61-bit and overflow is an evaluation error.
#include <cmath>
#include <limits>

#include "machine.hpp"

namespace strata::logic {

namespace {
enum Op : uint8_t {
  O_NONE, O_ADD, O_SUB, O_MUL, O_DIV, O_IDIV, O_MOD, O_REM, O_DIVF, O_MIN, O_MAX, O_NEG, O_POS, O_ABS, O_SIGN,
  O_GCD, O_MSB, O_TRUNC, O_ROUND, O_CEIL, O_FLOOR, O_SQRT, O_POW, O_CARET, O_EXP, O_LOG, O_LOG2, O_LOG2ARG,
  O_SIN, O_COS, O_TAN, O_ASIN, O_ACOS, O_ATAN, O_ATAN2, O_FLOAT, O_INTEGER, O_FIP, O_FFP, O_SHR, O_SHL, O_AND,
  O_OR, O_XOR, O_NOT, O_PI, O_E, O_INF, O_NAN, O_EPSILON, O_MAXTAGGED, O_MINTAGGED, O_RANDOM, O_RANDOM_FLOAT,
  O_CPUTIME, O_REALTIME, O_COPYSIGN, O_TRUNCATE_INT, O_SINH, O_COSH, O_TANH, O_CMPFLAGS, O_MAXINT, O_MININT
};
}

static Op op_for(const std::string& n, uint32_t arity) {
  static const std::unordered_map<std::string, Op> un = {
      {"-", O_NEG}, {"+", O_POS}, {"abs", O_ABS}, {"sign", O_SIGN}, {"msb", O_MSB}, {"truncate", O_TRUNC},
      {"round", O_ROUND}, {"ceiling", O_CEIL}, {"floor", O_FLOOR}, {"sqrt", O_SQRT}, {"exp", O_EXP},
      {"log", O_LOG}, {"log2", O_LOG2}, {"sin", O_SIN}, {"cos", O_COS}, {"tan", O_TAN}, {"asin", O_ASIN},
      {"acos", O_ACOS}, {"atan", O_ATAN}, {"float", O_FLOAT}, {"integer", O_INTEGER},
      {"float_integer_part", O_FIP}, {"float_fractional_part", O_FFP}, {"\\", O_NOT}, {"random", O_RANDOM},
      {"sinh", O_SINH}, {"cosh", O_COSH}, {"tanh", O_TANH}};
  static const std::unordered_map<std::string, Op> bin = {
      {"+", O_ADD}, {"-", O_SUB}, {"*", O_MUL}, {"/", O_DIV}, {"//", O_IDIV}, {"mod", O_MOD}, {"rem", O_REM},
      {"div", O_DIVF}, {"min", O_MIN}, {"max", O_MAX}, {"gcd", O_GCD}, {"**", O_POW}, {"^", O_CARET},
      {"atan2", O_ATAN2}, {"atan", O_ATAN2}, {">>", O_SHR}, {"<<", O_SHL}, {"/\\", O_AND}, {"\\/", O_OR},
      {"xor", O_XOR}, {"log", O_LOG2ARG}, {"copysign", O_COPYSIGN}, {"truncate", O_TRUNCATE_INT}};
  static const std::unordered_map<std::string, Op> zero = {
      {"pi", O_PI}, {"e", O_E}, {"inf", O_INF}, {"infinite", O_INF}, {"nan", O_NAN}, {"epsilon", O_EPSILON},
      {"max_tagged_integer", O_MAXTAGGED}, {"min_tagged_integer", O_MINTAGGED}, {"random_float", O_RANDOM_FLOAT},
      {"cputime", O_CPUTIME}, {"realtime", O_REALTIME}, {"max_integer", O_MAXINT}, {"min_integer", O_MININT}};
  const auto& m = arity == 0 ? zero : arity == 1 ? un : bin;
  if (arity > 2) return O_NONE;
  auto it = m.find(n);
  return it == m.end() ? O_NONE : it->second;
}

Cell Machine::number_cell(const Number& n) { return n.is_int ? new_int(n.i) : new_float(n.f); }

int Machine::num_compare(const Number& a, const Number& b) {
  if (a.is_int && b.is_int) return a.i < b.i ? -1 : a.i > b.i ? 1 : 0;
  double x = a.as_double(), y = b.as_double();
  return x < y ? -1 : x > y ? 1 : 0;
}

static Number mk_i(int64_t v) { return Number{true, v, 0}; }
static Number mk_f(double v) { return Number{false, 0, v}; }

Number Machine::eval(Cell c, int depth) {
  c = deref(c);
  switch (tag_of(c)) {
    case TAG_INT: return mk_i(int_of(c));
    case TAG_FLT: return mk_f(flt_of(c));
    case TAG_REF: instantiation_error();
    default: break;
  }
  if (depth > 100000) representation_error("expression_depth");
  uint32_t name, arity;
  if (tag_of(c) == TAG_ATM) {
    name = atom_of(c);
    arity = 0;
  } else if (tag_of(c) == TAG_LST) {
    // "a" / [X]: the value of X
    Cell t = deref(ptr_of(c)[1]);
    if (tag_of(t) == TAG_ATM && atom_of(t) == A_NIL) return eval(ptr_of(c)[0], depth + 1);
    type_error("evaluable", pred_indicator(A_DOT_LIST, 2));
  } else {
    const Functor& f = functors_[fun_of(*ptr_of(c))];
    name = f.name;
    arity = f.arity;
  }
  Op op = op_for(syms.name(name), arity);
  if (op == O_NONE) type_error("evaluable", pred_indicator(name, arity));
  auto need_int = [&](const Number& n) {
    if (!n.is_int) type_error("integer", new_float(n.f));
  };
  auto check = [&](double v) {
    if (std::isnan(v)) evaluation_error("undefined");
    if (std::isinf(v)) evaluation_error("float_overflow");
    return mk_f(v);
  };
  auto to_int = [&](double v) {
    if (std::isnan(v) || std::isinf(v) || v >= 9.2e18 || v <= -9.2e18)
      evaluation_error("int_overflow");
    return mk_i(int64_t(v));
  };
  if (arity == 0) {
    switch (op) {
      case O_PI: return mk_f(M_PI);
      case O_E: return mk_f(M_E);
      case O_INF: return mk_f(std::numeric_limits<double>::infinity());
      case O_NAN: return mk_f(std::numeric_limits<double>::quiet_NaN());
      case O_EPSILON: return mk_f(std::numeric_limits<double>::epsilon());
      case O_MAXTAGGED:
      case O_MAXINT: return mk_i(kIntMax);
      case O_MINTAGGED:
      case O_MININT: return mk_i(kIntMin);
      case O_RANDOM_FLOAT: {
        rng_state_ = rng_state_ * 6364136223846793005ULL + 1442695040888963407ULL;
        return mk_f(double(rng_state_ >> 11) / double(uint64_t(1) << 53));
      }
      case O_CPUTIME:
        return mk_f(double(std::clock()) / CLOCKS_PER_SEC);
      case O_REALTIME:
        return mk_i(int64_t(std::time(nullptr)));
      default: break;
    }
    type_error("evaluable", pred_indicator(name, 0));
  }
  Number x = eval(arg_of(c, 0), depth + 1);
  if (arity == 1) {
    switch (op) {
      case O_NEG:
        if (x.is_int) {
          if (x.i == INT64_MIN) evaluation_error("int_overflow");
          return mk_i(-x.i);
        }
        return mk_f(-x.f);
      case O_POS: return x;
      case O_ABS:
        if (x.is_int) return mk_i(x.i < 0 ? -x.i : x.i);
        return mk_f(std::fabs(x.f));
      case O_SIGN:
        if (x.is_int) return mk_i(x.i > 0 ? 1 : x.i < 0 ? -1 : 0);
        return mk_f(x.f > 0 ? 1.0 : x.f < 0 ? -1.0 : 0.0);
      case O_MSB:
        need_int(x);
        if (x.i <= 0) type_error("not_less_than_one", mk_int(x.i));
        return mk_i(63 - __builtin_clzll(uint64_t(x.i)));
      case O_TRUNC:
        if (x.is_int) return x;
        return to_int(std::trunc(x.f));
      case O_INTEGER:
      case O_ROUND:
        if (x.is_int) return x;
        return to_int(std::round(x.f));
      case O_CEIL:
        if (x.is_int) return x;
        return to_int(std::ceil(x.f));
      case O_FLOOR:
        if (x.is_int) return x;
        return to_int(std::floor(x.f));
      case O_SQRT:
        if (x.as_double() < 0) evaluation_error("undefined");
        return mk_f(std::sqrt(x.as_double()));
      case O_EXP: return check(std::exp(x.as_double()));
      case O_LOG:
        if (x.as_double() <= 0) {
          if (x.as_double() == 0) evaluation_error("undefined");
          evaluation_error("undefined");
        }
        return mk_f(std::log(x.as_double()));
      case O_LOG2:
        if (x.as_double() <= 0) evaluation_error("undefined");
        return mk_f(std::log2(x.as_double()));
      case O_SIN: return mk_f(std::sin(x.as_double()));
      case O_COS: return mk_f(std::cos(x.as_double()));
      case O_TAN: return check(std::tan(x.as_double()));
      case O_ASIN: return check(std::asin(x.as_double()));
      case O_ACOS: return check(std::acos(x.as_double()));
      case O_ATAN: return mk_f(std::atan(x.as_double()));
      case O_SINH: return check(std::sinh(x.as_double()));
      case O_COSH: return check(std::cosh(x.as_double()));
      case O_TANH: return mk_f(std::tanh(x.as_double()));
      case O_FLOAT: return mk_f(x.as_double());
      case O_FIP:
        if (x.is_int) return x;
        return mk_f(std::trunc(x.f));
      case O_FFP:
        if (x.is_int) return mk_i(0);
        return mk_f(x.f - std::trunc(x.f));
      case O_NOT: need_int(x); return mk_i(~x.i);
      case O_RANDOM: {
        need_int(x);
        if (x.i <= 0) domain_error("positive_integer", mk_int(x.i));
        rng_state_ = rng_state_ * 6364136223846793005ULL + 1442695040888963407ULL;
        return mk_i(int64_t((rng_state_ >> 11) % uint64_t(x.i)));
      }
      default: break;
    }
    type_error("evaluable", pred_indicator(name, 1));
  }
  Number y = eval(arg_of(c, 1), depth + 1);
  bool ints = x.is_int && y.is_int;
  auto ovf = [&](bool overflow, int64_t r) {
    if (overflow) evaluation_error("int_overflow");
    return mk_i(r);
  };
  switch (op) {
    case O_ADD: {
      if (ints) {
        int64_t r;
        bool o = __builtin_add_overflow(x.i, y.i, &r);
        return ovf(o, r);
      }
      return check(x.as_double() + y.as_double());
    }
    case O_SUB: {
      if (ints) {
        int64_t r;
        bool o = __builtin_sub_overflow(x.i, y.i, &r);
        return ovf(o, r);
      }
      return check(x.as_double() - y.as_double());
    }
    case O_MUL: {
      if (ints) {
        int64_t r;
        bool o = __builtin_mul_overflow(x.i, y.i, &r);
        return ovf(o, r);
      }
      return check(x.as_double() * y.as_double());
    }
    case O_DIV:
      if (ints) {
        if (y.i == 0) evaluation_error("zero_divisor");
        if (x.i % y.i == 0) return mk_i(x.i / y.i);
        return mk_f(double(x.i) / double(y.i));
      }
      if (y.as_double() == 0.0) evaluation_error("zero_divisor");
      return check(x.as_double() / y.as_double());
    case O_IDIV:
      need_int(x);
      need_int(y);
      if (y.i == 0) evaluation_error("zero_divisor");
      return mk_i(x.i / y.i);
    case O_MOD: {
      need_int(x);
      need_int(y);
      if (y.i == 0) evaluation_error("zero_divisor");
      int64_t m = x.i % y.i;
      if (m != 0 && ((m < 0) != (y.i < 0))) m += y.i;
      return mk_i(m);
    }
    case O_REM:
      need_int(x);
      need_int(y);
      if (y.i == 0) evaluation_error("zero_divisor");
      return mk_i(x.i % y.i);
    case O_DIVF: {
      need_int(x);
      need_int(y);
      if (y.i == 0) evaluation_error("zero_divisor");
      int64_t q = x.i / y.i;
      if ((x.i % y.i != 0) && ((x.i < 0) != (y.i < 0))) --q;
      return mk_i(q);
    }
    case O_MIN: {
      int c = num_compare(y, x);
      if (c == 0 && x.is_int != y.is_int) return x.is_int ? y : x;  // SWI: the float on a tie
      return c < 0 ? y : x;
    }
    case O_MAX: {
      int c = num_compare(y, x);
      if (c == 0 && x.is_int != y.is_int) return x.is_int ? y : x;
      return c > 0 ? y : x;
    }
    case O_GCD: {
      need_int(x);
      need_int(y);
      int64_t a = x.i < 0 ? -x.i : x.i, b = y.i < 0 ? -y.i : y.i;
      while (b) {
        int64_t t = a % b;
        a = b;
        b = t;
      }
      return mk_i(a);
    }
    case O_POW:
    case O_CARET:
      if (ints) {
        if (y.i < 0) {
          if (x.i == 1) return mk_i(1);
          if (x.i == -1) return mk_i(y.i % 2 == 0 ? 1 : -1);
          if (op == O_POW) return mk_f(std::pow(double(x.i), double(y.i)));
          if (x.i == 0) evaluation_error("zero_divisor");
          type_error("float", mk_int(x.i));
        }
        int64_t r = 1, b = x.i, e = y.i;
        bool over = false;
        while (e > 0) {
          if (e & 1) over |= __builtin_mul_overflow(r, b, &r);
          e >>= 1;
          if (e) over |= __builtin_mul_overflow(b, b, &b);
        }
        return ovf(over, r);
      }
      if (op == O_CARET && (x.is_int != y.is_int) && false) return mk_f(0);
      return check(std::pow(x.as_double(), y.as_double()));
    case O_ATAN2: return mk_f(std::atan2(x.as_double(), y.as_double()));
    case O_LOG2ARG:
      if (x.as_double() <= 0 || y.as_double() <= 0) evaluation_error("undefined");
      return mk_f(std::log(y.as_double()) / std::log(x.as_double()));
    case O_COPYSIGN: return mk_f(std::copysign(x.as_double(), y.as_double()));
    case O_SHR:
      need_int(x);
      need_int(y);
      return mk_i(y.i >= 63 ? (x.i < 0 ? -1 : 0) : x.i >> y.i);
    case O_SHL: {
      need_int(x);
      need_int(y);
      if (y.i >= 62) evaluation_error("int_overflow");
      int64_t r = int64_t(uint64_t(x.i) << y.i);
      if ((r >> y.i) != x.i) evaluation_error("int_overflow");
      return ovf(false, r);
    }
    case O_AND: need_int(x); need_int(y); return mk_i(x.i & y.i);
    case O_OR: need_int(x); need_int(y); return mk_i(x.i | y.i);
    case O_XOR: need_int(x); need_int(y); return mk_i(x.i ^ y.i);
    case O_TRUNCATE_INT: break;
    default: break;
  }
  type_error("evaluable", pred_indicator(name, 2));
}

}  // namespace strata::logic
