// Run-time flags to compile-time ones: with_flags(f, a, b, c) calls f(std::bool_constant<a>{},
// std::bool_constant<b>{}, std::bool_constant<c>{}) through a table of the 2^n instances of f,
// built by index sequences. A style compiles one loop per combination of the effects a deck may
// ask for and pays at run time for one indirect call; adding an effect adds a flag, not a row of
// hand-written table entries.
#ifndef PDEM_COMMON_DISPATCH_H
#define PDEM_COMMON_DISPATCH_H

#include <cstddef>
#include <type_traits>
#include <utility>

namespace PDEM {

namespace detail {

// Bit k of `Index` (the first flag is the highest bit) as the k-th argument.
template <std::size_t Index, class F, std::size_t... Bit>
decltype(auto) call_with_bits(F &f, std::index_sequence<Bit...>)
{
  constexpr std::size_t n = sizeof...(Bit);
  return f(std::bool_constant<((Index >> (n - 1 - Bit)) & 1u) != 0>{}...);
}

template <std::size_t N, class F> struct FlagTable {
  using Result = decltype(call_with_bits<0>(std::declval<F &>(), std::make_index_sequence<N>{}));
  using Entry = Result (*)(F &);
  template <std::size_t Index> static Result entry(F &f)
  {
    return call_with_bits<Index>(f, std::make_index_sequence<N>{});
  }
  template <std::size_t... Index> static Result call(std::size_t which, F &f, std::index_sequence<Index...>)
  {
    static constexpr Entry table[] = {&entry<Index>...};
    return table[which](f);
  }
};

}    // namespace detail

template <class F, class... Flags> decltype(auto) with_flags(F &&f, Flags... flags)
{
  constexpr std::size_t n = sizeof...(Flags);
  static_assert(n > 0 && n <= 8, "with_flags: 1 to 8 flags (2^n instances are compiled)");
  std::size_t which = 0;
  ((which = (which << 1) | (static_cast<bool>(flags) ? 1u : 0u)), ...);
  using Table = detail::FlagTable<n, std::remove_reference_t<F>>;
  return Table::call(which, f, std::make_index_sequence<(std::size_t{1} << n)>{});
}

}    // namespace PDEM

#endif
