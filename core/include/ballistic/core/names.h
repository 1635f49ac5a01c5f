// One name table per enum: every enum <-> name pair of the library goes through these two
// functions, so an enum's names are written once and every parse error reads alike.
//
//   constexpr core::NameTable<Order, 3> kOrderNames{{{Order::Sequential, "sequential"}, ...}};
//   name_of(kOrderNames, Order::Random);                 // "random"
//   parse_name(kOrderNames, "fully-random", "order");    // Order::FullyRandom
#pragma once

#include <array>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace ballistic::core {

template <class E, std::size_t N>
using NameTable = std::array<std::pair<E, std::string_view>, N>;

// The name of `value`; "?" for a value the table does not hold.
template <class E, std::size_t N>
constexpr std::string_view name_of(const NameTable<E, N>& table, E value) {
  for (const auto& [v, name] : table)
    if (v == value) return name;
  return "?";
}

// The name table of a table of rows that each hold a value and its name (FamilyTraits, say).
template <class E, class Row, std::size_t N>
constexpr NameTable<E, N> name_table(const Row (&rows)[N], E Row::*value, std::string_view Row::*name) {
  NameTable<E, N> t{};
  for (std::size_t i = 0; i < N; ++i) t[i] = {rows[i].*value, rows[i].*name};
  return t;
}

// "a, b or c": the table's names, for messages.
template <class E, std::size_t N>
std::string names_list(const NameTable<E, N>& table) {
  std::string out;
  for (std::size_t i = 0; i < N; ++i) {
    if (i > 0) out += i + 1 == N ? " or " : ", ";
    out += table[i].second;
  }
  return out;
}

// The value named `name`. Throws std::invalid_argument "<what> '<name>' is not a, b or c".
template <class E, std::size_t N>
E parse_name(const NameTable<E, N>& table, std::string_view name, std::string_view what) {
  for (const auto& [v, n] : table)
    if (n == name) return v;
  throw std::invalid_argument(std::string(what) + " '" + std::string(name) + "' is not " + names_list(table));
}

}  // namespace ballistic::core
