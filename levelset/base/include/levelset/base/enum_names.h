#pragma once
/// @file enum_names.h
/// @brief One table per option enum: each value with its spelling (what the CLI takes, the
/// stats JSON and files store) and a one-line description (the CLI's help, the viewer's
/// choices). Every enum's to_string / from_string / description is a lookup in its table, so
/// the CLI and the GUI offer the same choices with the same words.

#include "levelset/base/error.h"

#include <span>
#include <string>
#include <string_view>

namespace levelset {

template <typename E>
struct EnumName {
  E value;
  std::string_view name;        ///< spelling: "radial", "tvd-rk2", ...
  std::string_view description; ///< one line: "radial projection from the centre"
};

/// The spelling of `value`. @throw Error (Internal) if the table lacks it
template <typename E>
[[nodiscard]] std::string_view enum_name(std::span<const EnumName<E>> table, E value) {
  for (const EnumName<E>& entry : table)
    if (entry.value == value) return entry.name;
  throw internal_error("enum value without a name");
}

/// The description of `value`. @throw Error (Internal) if the table lacks it
template <typename E>
[[nodiscard]] std::string_view enum_description(std::span<const EnumName<E>> table, E value) {
  for (const EnumName<E>& entry : table)
    if (entry.value == value) return entry.description;
  throw internal_error("enum value without a description");
}

/// "a, b, c": the spellings, for messages and help texts.
template <typename E>
[[nodiscard]] std::string enum_names(std::span<const EnumName<E>> table) {
  std::string names;
  for (const EnumName<E>& entry : table) names += (names.empty() ? "" : ", ") + std::string(entry.name);
  return names;
}

/// The value spelt `name`. @param what what the value is, for the message ("sphere projection").
/// @throw Error (Usage) naming the spellings if there is none
template <typename E>
[[nodiscard]] E enum_from_name(std::span<const EnumName<E>> table, std::string_view name, std::string_view what) {
  for (const EnumName<E>& entry : table)
    if (entry.name == name) return entry.value;
  throw usage_error("unknown " + std::string(what) + " '" + std::string(name) + "' (" + enum_names(table) + ")");
}

} // namespace levelset
