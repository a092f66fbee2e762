#pragma once
// Options as data: each solver's Options struct publishes a table of named fields, so that one
// generic routine sets options from a key/value map (a JSON config), rejects unknown keys by
// name, validates values with messages naming struct, field, value and rule, and echoes the
// complete configuration back for reports.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

namespace kinetune::solvers {

/// A configuration value as it comes from JSON: a boolean, a number or a string.
using OptionValue = std::variant<bool, double, std::string>;
/// Keys are field names ("gamma", "max_evaluations", "cfa.gamma"); "preset" picks the starting
/// preset in the registry.
using OptionMap = std::map<std::string, OptionValue, std::less<>>;

/// "true", "0.5", "\"clip\"" (strings are quoted so that a report shows the type).
std::string FormatOptionValue(const OptionValue& value);

/// A closed/open interval rule for a numeric field.
struct Rule {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;
  bool allow_infinite = false;  ///< Accept +-inf (e.g. target_f defaults to -inf).

  static Rule Any() { return Rule{}; }
  static Rule AtLeast(double v) { return Rule{v, std::numeric_limits<double>::infinity()}; }
  static Rule GreaterThan(double v) {
    return Rule{v, std::numeric_limits<double>::infinity(), true, false};
  }
  static Rule Closed(double a, double b) { return Rule{a, b}; }
  static Rule OpenClosed(double a, double b) { return Rule{a, b, true, false}; }
  static Rule NotNaN() { return Rule{.allow_infinite = true}; }

  bool Contains(double v) const;
  std::string Describe() const;  ///< "must be > 0", "must be in [0, 1]", "must be finite"
  /// Describe(), or "must be finite" when v is infinite and that is what is wrong.
  std::string DescribeFailure(double v) const;
};

/// One named field of an Options struct T.
template <class T>
struct OptionField {
  std::string name;
  std::string doc;
  std::function<OptionValue(const T&)> get;
  /// Type conversion only; on failure writes "expects a number" etc. to *error.
  std::function<bool(T&, const OptionValue&, std::string*)> set;
  /// Rule check; on failure writes "= -1; must be > 0" to *why.
  std::function<bool(const T&, std::string*)> check;
};

template <class T>
using OptionTable = std::vector<OptionField<T>>;

namespace internal {
std::string FormatNumber(double v);
std::string TypeName(const OptionValue& value);
bool ToInteger(const OptionValue& value, double lo, double hi, double* out, std::string* error);
}  // namespace internal

/// A double field. `access` is a generic lambda returning a reference to the member, e.g.
/// `[](auto& o) -> auto& { return o.gamma; }`.
template <class T, class Access>
OptionField<T> RealField(std::string name, Access access, Rule rule, std::string doc) {
  OptionField<T> f;
  f.name = std::move(name);
  f.doc = std::move(doc);
  f.get = [access](const T& o) -> OptionValue { return static_cast<double>(access(o)); };
  f.set = [access](T& o, const OptionValue& v, std::string* error) {
    if (const double* d = std::get_if<double>(&v)) {
      access(o) = *d;
      return true;
    }
    *error = "expects a number, got " + internal::TypeName(v);
    return false;
  };
  f.check = [access, rule](const T& o, std::string* why) {
    const double v = access(o);
    if (rule.Contains(v)) return true;
    *why = "= " + internal::FormatNumber(v) + "; " + rule.DescribeFailure(v);
    return false;
  };
  return f;
}

/// An integer field (int, std::int64_t or std::uint64_t member). Numbers from JSON must be
/// integral and representable.
template <class T, class Access>
OptionField<T> IntegerField(std::string name, Access access, Rule rule, std::string doc) {
  OptionField<T> f;
  f.name = std::move(name);
  f.doc = std::move(doc);
  f.get = [access](const T& o) -> OptionValue { return static_cast<double>(access(o)); };
  f.set = [access](T& o, const OptionValue& v, std::string* error) {
    using Member = std::remove_reference_t<decltype(access(o))>;
    double d = 0.0;
    const double lo = static_cast<double>(std::numeric_limits<Member>::lowest());
    // Integers above 2^53 do not round-trip through a JSON number.
    const double hi = std::min(static_cast<double>(std::numeric_limits<Member>::max()), 0x1p53);
    if (!internal::ToInteger(v, lo, hi, &d, error)) return false;
    access(o) = static_cast<Member>(d);
    return true;
  };
  f.check = [access, rule](const T& o, std::string* why) {
    const double v = static_cast<double>(access(o));
    if (rule.Contains(v)) return true;
    std::ostringstream os;
    os << "= " << access(o) << "; " << rule.DescribeFailure(v);
    *why = os.str();
    return false;
  };
  return f;
}

template <class T, class Access>
OptionField<T> BoolField(std::string name, Access access, std::string doc) {
  OptionField<T> f;
  f.name = std::move(name);
  f.doc = std::move(doc);
  f.get = [access](const T& o) -> OptionValue { return static_cast<bool>(access(o)); };
  f.set = [access](T& o, const OptionValue& v, std::string* error) {
    if (const bool* b = std::get_if<bool>(&v)) {
      access(o) = *b;
      return true;
    }
    *error = "expects true or false, got " + internal::TypeName(v);
    return false;
  };
  f.check = [](const T&, std::string*) { return true; };
  return f;
}

/// An enum field spelled by name in configs: {{"clip", BoundHandling::kClip}, ...}.
template <class T, class E, class Access>
OptionField<T> EnumField(std::string name, Access access,
                         std::vector<std::pair<std::string, E>> names, std::string doc) {
  OptionField<T> f;
  f.name = std::move(name);
  f.doc = std::move(doc) + " (one of:";
  for (const auto& [n, e] : names) f.doc += " " + n;
  f.doc += ")";
  f.get = [access, names](const T& o) -> OptionValue {
    for (const auto& [n, e] : names) {
      if (e == access(o)) return n;
    }
    return std::string("?");
  };
  f.set = [access, names](T& o, const OptionValue& v, std::string* error) {
    const std::string* s = std::get_if<std::string>(&v);
    if (s != nullptr) {
      for (const auto& [n, e] : names) {
        if (n == *s) {
          access(o) = e;
          return true;
        }
      }
    }
    std::string list;
    for (const auto& [n, e] : names) list += (list.empty() ? "" : ", ") + n;
    *error = "expects one of {" + list + "}, got " +
             (s != nullptr ? "\"" + *s + "\"" : internal::TypeName(v));
    return false;
  };
  f.check = [access, names](const T& o, std::string* why) {
    for (const auto& [n, e] : names) {
      if (e == access(o)) return true;
    }
    *why = "= " + std::to_string(static_cast<long long>(access(o))) + "; not a valid value";
    return false;
  };
  return f;
}

/// Prefixes every field of an inner table ("gamma" -> "cfa.gamma") for an Outer struct that
/// holds the inner options as `member`. Fields named in `skip` are left out (the composite
/// owns them).
template <class Outer, class Inner>
void AppendNested(OptionTable<Outer>* table, const OptionTable<Inner>& inner,
                  Inner Outer::*member, const std::string& prefix,
                  const std::vector<std::string>& skip) {
  for (const OptionField<Inner>& field : inner) {
    bool skipped = false;
    for (const std::string& s : skip) skipped = skipped || s == field.name;
    if (skipped) continue;
    OptionField<Outer> f;
    f.name = prefix + "." + field.name;
    f.doc = field.doc;
    f.get = [g = field.get, member](const Outer& o) { return g(o.*member); };
    f.set = [s = field.set, member](Outer& o, const OptionValue& v, std::string* e) {
      return s(o.*member, v, e);
    };
    f.check = [c = field.check, member](const Outer& o, std::string* w) {
      return c(o.*member, w);
    };
    table->push_back(std::move(f));
  }
}

/// Sets the fields named in `values`. Unknown keys and wrong types fail with a message naming
/// the struct, the key and the valid keys. Fields not named keep their value. Values are not
/// range-checked here (call CheckOptionFields / IsValid).
template <class T>
bool SetOptionFields(T* options, const OptionTable<T>& table, std::string_view struct_name,
                     const OptionMap& values, std::string* error) {
  for (const auto& [key, value] : values) {
    const OptionField<T>* field = nullptr;
    for (const OptionField<T>& f : table) {
      if (f.name == key) field = &f;
    }
    if (field == nullptr) {
      if (error != nullptr) {
        std::string list;
        for (const OptionField<T>& f : table) list += (list.empty() ? "" : ", ") + f.name;
        *error = std::string(struct_name) + ": unknown option '" + key + "'; valid options: " +
                 list;
      }
      return false;
    }
    std::string why;
    if (!field->set(*options, value, &why)) {
      if (error != nullptr) *error = std::string(struct_name) + "::" + key + " " + why;
      return false;
    }
  }
  return true;
}

/// Checks every field's rule; the first failure gives "FireflyOptions::gamma = -1; must be > 0".
template <class T>
bool CheckOptionFields(const T& options, const OptionTable<T>& table,
                       std::string_view struct_name, std::string* why) {
  for (const OptionField<T>& f : table) {
    std::string rule;
    if (!f.check(options, &rule)) {
      if (why != nullptr) *why = std::string(struct_name) + "::" + f.name + " " + rule;
      return false;
    }
  }
  return true;
}

/// Every field and its current value (for reports and the saved design config).
template <class T>
OptionMap GetOptionFields(const T& options, const OptionTable<T>& table) {
  OptionMap map;
  for (const OptionField<T>& f : table) map[f.name] = f.get(options);
  return map;
}

/// The fields of SolverOptions, shared by every solver's table.
template <class T>
void AppendSolverOptionFields(OptionTable<T>* table) {
  table->push_back(IntegerField<T>(
      "seed", [](auto& o) -> auto& { return o.seed; }, Rule::AtLeast(0),
      "seed of the solver's own mt19937_64"));
  table->push_back(IntegerField<T>(
      "max_evaluations", [](auto& o) -> auto& { return o.stop.max_evaluations; },
      Rule::AtLeast(0), "objective evaluations allowed, 0 = no limit"));
  table->push_back(IntegerField<T>(
      "max_iterations", [](auto& o) -> auto& { return o.stop.max_iterations; },
      Rule::AtLeast(0), "iterations allowed, 0 = no limit"));
  table->push_back(RealField<T>(
      "target_f", [](auto& o) -> auto& { return o.stop.target_f; }, Rule::NotNaN(),
      "stop once the best objective is <= target_f"));
  table->push_back(RealField<T>(
      "time_limit_s", [](auto& o) -> auto& { return o.stop.time_limit_s; }, Rule::AtLeast(0),
      "wall-clock limit in seconds, 0 = none"));
  table->push_back(BoolField<T>(
      "finish_iteration", [](auto& o) -> auto& { return o.stop.finish_iteration; },
      "complete the iteration in which the evaluation budget runs out"));
  table->push_back(BoolField<T>(
      "parallel", [](auto& o) -> auto& { return o.parallel; },
      "evaluate populations on a thread pool (bit-identical to serial)"));
  table->push_back(IntegerField<T>(
      "threads", [](auto& o) -> auto& { return o.threads; }, Rule::AtLeast(0),
      "threads when parallel, 0 = hardware concurrency"));
}

}  // namespace kinetune::solvers
