#pragma once
// How the exported code is spelled in one language and precision. The controller's functions
// are one text for C and C++; only what this class returns differs: the arithmetic type's
// literals, the math functions (exp or expf from <math.h>, std::exp from <cmath>), and the
// linkage of constants and functions (file-local in the C source, inline in the C++ header).

#include <string>
#include <utility>
#include <vector>

#include "kinetune/toolbox/export/export_options.h"

namespace kinetune::toolbox {

class CodeDialect {
 public:
  explicit CodeDialect(ExportOptions options) : options_(options) {}

  const ExportOptions& options() const { return options_; }
  bool IsFloat() const { return options_.precision == ExportPrecision::kFloat; }
  bool IsCpp() const { return options_.language == ExportLanguage::kCpp; }

  /// "double" or "float": what kt_real stands for.
  std::string RealType() const { return IsFloat() ? "float" : "double"; }

  /// `value` as a literal of kt_real: the shortest decimal that reads back to the same double
  /// (or to the same float, with the suffix f). `value` must be finite (in float's range).
  std::string Real(double value) const;

  /// A `double` parameter as kt_real: "ex", or in single precision "(kt_real)ex" (C),
  /// "static_cast<kt_real>(ex)" (C++).
  std::string FromDouble(const std::string& name) const;

  /// A <math.h> function of kt_real: "exp", "expf" (C, float) or "std::exp" (C++).
  std::string Math(const std::string& function) const;

  /// Before a file-scope constant: "static const" (C) or "inline constexpr" (C++).
  std::string Constant() const { return IsCpp() ? "inline constexpr" : "static const"; }
  /// Before a helper function: "static " (C) or "inline " (C++).
  std::string Helper() const { return IsCpp() ? "inline " : "static "; }
  /// Before a function of the interface: "" (C: declared in the header) or "inline " (C++).
  std::string Interface() const { return IsCpp() ? "inline " : ""; }

  /// Keys and values for Fill.
  using Values = std::vector<std::pair<std::string, std::string>>;
  /// `text` (C code) with each "@key@" replaced by its value: first those of `values`, then the
  /// dialect's own: @exp@, @tanh@, @cos@, @sin@, @ceil@, @isfinite@ (Math), @helper@ (Helper),
  /// @interface@ (Interface), @constant@ (Constant). An unknown key is a std::logic_error.
  std::string Fill(const std::string& text, const Values& values = {}) const;

  /// A named constant array of kt_real, row by row (rows = 0: one dimension, `values` has
  /// `columns` entries), after a comment; lines wrap before 100 columns.
  /// `row_label` (e.g. "node") labels each row in a comment.
  std::string Array(const std::string& comment, const std::string& name,
                    const std::vector<std::string>& extents, const double* values, int rows,
                    int columns, const std::string& row_label = "") const;

 private:
  ExportOptions options_;
};

/// The shortest decimal that reads back to `value`: "0.3", "2", "1e-07".
std::string ShortestDecimal(double value);

/// Text safe inside a C comment: no "*/", no trigraph, no control characters.
std::string CommentSafe(const std::string& text);

}  // namespace kinetune::toolbox
