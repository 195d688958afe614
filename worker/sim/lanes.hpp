#pragma once
/// INTERNAL to worker/sim: W doubles in one value (GCC/Clang vector extensions; W = 1 is plain
/// double), so that one template of the episode's arithmetic serves a single episode and W
/// episodes in SIMD lanes. Every operation is per lane and IEEE-exact (+, -, *, /, sqrt,
/// comparisons), and the library functions (sincos, fabs, pow) are called per lane, so lane i
/// of a W-lane computation gives the same bits as the same computation on plain doubles. That
/// holds only without floating-point contraction (an FMA in one form and not in the other):
/// worker/sim builds with -ffp-contract=off.

/// Every helper on lanes is always inlined: the AVX2 form of a trial step (episode_batch.cpp)
/// then compiles them for AVX2 inside it, and no lane value crosses a call between code of
/// different instruction sets (whose ABIs for them differ).
#define DPTUNE_LANES_INLINE inline __attribute__((always_inline))

#include <cmath>

namespace dptune::sim::lanes {

typedef double V2 __attribute__((vector_size(16)));
typedef double V4 __attribute__((vector_size(32)));
typedef double V8 __attribute__((vector_size(64)));
/// Lane masks of the same widths: all bits set in a lane where true.
typedef long long M2 __attribute__((vector_size(16)));
typedef long long M4 __attribute__((vector_size(32)));
typedef long long M8 __attribute__((vector_size(64)));

template <int W>
struct LaneType;
template <>
struct LaneType<1> {
  using type = double;
  using mask = long long;  // unused: one lane needs no blend
};
template <>
struct LaneType<2> {
  using type = V2;
  using mask = M2;
};
template <>
struct LaneType<4> {
  using type = V4;
  using mask = M4;
};
template <>
struct LaneType<8> {
  using type = V8;
  using mask = M8;
};
template <int W>
using Lanes = typename LaneType<W>::type;

template <class T>
inline constexpr int kWidth = sizeof(T) / sizeof(double);

template <class T>
DPTUNE_LANES_INLINE double Get(const T& v, int lane) {
  if constexpr (kWidth<T> == 1) {
    (void)lane;
    return v;
  } else {
    return v[lane];
  }
}

template <class T>
DPTUNE_LANES_INLINE void Set(T& v, int lane, double value) {
  if constexpr (kWidth<T> == 1) {
    (void)lane;
    v = value;
  } else {
    v[lane] = value;
  }
}

template <class T>
DPTUNE_LANES_INLINE T Splat(double value) {
  if constexpr (kWidth<T> == 1) {
    return value;
  } else {
    return T{} + value;
  }
}

/// f applied to each lane (the library's scalar function: the same bits in every width).
template <class T, class F>
DPTUNE_LANES_INLINE T Map(const T& v, F f) {
  if constexpr (kWidth<T> == 1) {
    return f(v);
  } else {
    T out;
    for (int i = 0; i < kWidth<T>; ++i) out[i] = f(v[i]);
    return out;
  }
}

/// sin and cos of each lane, by one sincos call per lane (glibc's, whose results are its sin's
/// and cos's; one call costs about what one of them does).
template <class T>
DPTUNE_LANES_INLINE void SinCos(const T& v, T& s, T& c) {
  if constexpr (kWidth<T> == 1) {
    ::sincos(v, &s, &c);
  } else {
    for (int i = 0; i < kWidth<T>; ++i) {
      double si, ci;
      ::sincos(v[i], &si, &ci);
      s[i] = si;
      c[i] = ci;
    }
  }
}

/// A lane mask of T's width (W > 1).
template <class T>
using Mask = typename LaneType<kWidth<T>>::mask;

/// where the mask is set, a; elsewhere b; bit for bit (no arithmetic on either).
template <class T>
DPTUNE_LANES_INLINE T Blend(const Mask<T>& mask, const T& a, const T& b) {
  return reinterpret_cast<T>((reinterpret_cast<Mask<T>>(a) & mask) |
                             (reinterpret_cast<Mask<T>>(b) & ~mask));
}

/// a < b ? b : a per lane (std::max's rule).
template <class T>
DPTUNE_LANES_INLINE T Max(const T& a, const T& b) {
  return a < b ? b : a;
}

}  // namespace dptune::sim::lanes
