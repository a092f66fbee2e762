#include "kinetune/toolbox/export/code_dialect.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace kinetune::toolbox {

namespace {

// The shortest %.Ng text that reads back to `value` in the given precision.
template <typename Real>
std::string Shortest(Real value, int max_digits, Real (*read)(const char*, char**)) {
  char text[48];
  for (int digits = 1; digits <= max_digits; ++digits) {
    std::snprintf(text, sizeof text, "%.*g", digits, static_cast<double>(value));
    if (read(text, nullptr) == value) break;
  }
  return text;
}

// "1" and "-3" are integer literals in C; "1e-07" and "0.5" are already floating ones.
std::string FloatingLiteral(std::string text) {
  if (text.find_first_of(".e") == std::string::npos) text += ".0";
  return text;
}

}  // namespace

std::string ShortestDecimal(double value) { return Shortest(value, 17, &std::strtod); }

std::string CodeDialect::Real(double value) const {
  if (IsFloat()) return FloatingLiteral(Shortest(static_cast<float>(value), 9, &std::strtof)) + "f";
  return FloatingLiteral(ShortestDecimal(value));
}

std::string CodeDialect::FromDouble(const std::string& name) const {
  if (!IsFloat()) return name;
  return IsCpp() ? "static_cast<kt_real>(" + name + ")" : "(kt_real)" + name;
}

std::string CodeDialect::Math(const std::string& function) const {
  if (IsCpp()) return "std::" + function;
  // isfinite is a macro of every floating type; the others have an f-suffixed float twin.
  return IsFloat() && function != "isfinite" ? function + "f" : function;
}

std::string CodeDialect::Fill(const std::string& text, const Values& values) const {
  Values all = values;
  for (const char* f : {"exp", "tanh", "cos", "sin", "ceil", "isfinite"})
    all.push_back({f, Math(f)});
  all.push_back({"helper", Helper()});
  all.push_back({"interface", Interface()});
  all.push_back({"constant", Constant()});
  std::string out;
  std::size_t at = 0;
  for (std::size_t open; (open = text.find('@', at)) != std::string::npos;) {
    const std::size_t close = text.find('@', open + 1);
    const std::string key = text.substr(open + 1, close - open - 1);
    const auto value =
        std::find_if(all.begin(), all.end(), [&](const auto& kv) { return kv.first == key; });
    if (close == std::string::npos || value == all.end()) {
      throw std::logic_error("CodeDialect::Fill: no value for @" + key + "@");
    }
    out += text.substr(at, open - at) + value->second;
    at = close + 1;
  }
  return out + text.substr(at);
}

std::string CodeDialect::Array(const std::string& comment, const std::string& name,
                               const std::vector<std::string>& extents, const double* values,
                               int rows, int columns, const std::string& row_label) const {
  std::string out = "/* " + comment + " */\n" + Constant() + " kt_real " + name;
  for (const std::string& e : extents) out += "[" + e + "]";
  out += " = {\n";
  // One row: "    {a, b, c," wrapped under its first number, then "}," and its label.
  auto add_row = [&](const double* row, const std::string& open, const std::string& close,
                     const std::string& label) {
    constexpr std::size_t kWidth = 96;
    const std::string indent(open.size(), ' ');
    std::string line = open;
    for (int c = 0; c < columns; ++c) {
      const std::string item = Real(row[c]) + (c + 1 < columns ? "," : close);
      if (line.size() > open.size() && line.size() + 1 + item.size() > kWidth) {
        out += line + "\n";
        line = indent;
      } else if (line.size() > open.size()) {
        line += " ";
      }
      line += item;
    }
    out += line + label + "\n";
  };
  if (rows == 0) {
    add_row(values, "    ", "", "");
  } else {
    for (int r = 0; r < rows; ++r) {
      const std::string label =
          row_label.empty() ? "" : "  /* " + row_label + " " + std::to_string(r) + " */";
      add_row(values + r * columns, "    {", r + 1 < rows ? "}," : "}", label);
    }
  }
  return out + "};\n";
}

std::string CommentSafe(const std::string& text) {
  std::string safe;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    const bool control = static_cast<unsigned char>(c) < 0x20 || c == 0x7f;
    safe += control ? ' ' : c;
    // "*/" would end the comment; "??" may start a trigraph in C99.
    const char next = i + 1 < text.size() ? text[i + 1] : '\0';
    if ((c == '*' && next == '/') || (c == '?' && next == '?')) safe += ' ';
  }
  return safe;
}

}  // namespace kinetune::toolbox
