#include "kinetune/toolbox/config/controllers/controller_kinds.h"

#include <type_traits>
#include <utility>

#include "kinetune/toolbox/io/config_error.h"

namespace kinetune::toolbox {

namespace {

template <std::size_t... I>
std::vector<std::string> NamesOf(std::index_sequence<I...>) {
  return {std::string(std::variant_alternative_t<I, ControllerKind>::kName)...};
}

template <std::size_t... I>
bool Named(std::string_view name, ControllerKind* kind, std::index_sequence<I...>) {
  return ((std::variant_alternative_t<I, ControllerKind>::kName == name
               ? (kind->emplace<I>(), true)
               : false) ||
          ...);
}

constexpr auto kIndices = std::make_index_sequence<std::variant_size_v<ControllerKind>>();

}  // namespace

std::vector<std::string> ControllerKindNames() { return NamesOf(kIndices); }

std::string ControllerKindList() {
  std::string valid;
  for (const auto& n : ControllerKindNames()) valid += (valid.empty() ? "" : ", ") + n;
  return valid;
}

std::optional<ControllerKind> FindControllerKind(std::string_view name) {
  ControllerKind kind;
  if (Named(name, &kind, kIndices)) return kind;
  return std::nullopt;
}

ControllerKind ControllerKindNamed(std::string_view name, const std::string& field) {
  std::optional<ControllerKind> kind = FindControllerKind(name);
  if (!kind) {
    throw ConfigError(field + " = \"" + std::string(name) + "\"; must be one of: " +
                      ControllerKindList());
  }
  return *std::move(kind);
}

std::string_view NameOf(const ControllerKind& kind) {
  return std::visit([](const auto& k) { return std::remove_cvref_t<decltype(k)>::kName; }, kind);
}

}  // namespace kinetune::toolbox
