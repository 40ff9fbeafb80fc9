#pragma once
// Vector helpers shared by the core's kernels (mlp.cpp, features.cpp). Internal: not installed.

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define SHARC_SIMD_X86_KERNELS 1
#endif
// GCC's x86 kernels take a few instructions as inline asm (clamp, exp_bounded): GCC does not find them
// itself, and its intrinsics cannot be called from these generic templates (their target attribute).
// Clang finds vmaxpd / vminpd in the selects, and rejects a zmm asm operand outside an AVX-512 function.
#if defined(SHARC_SIMD_X86_KERNELS) && !defined(__clang__)
#define SHARC_SIMD_GCC_ASM 1
#endif

// The helpers below pass 32- and 64-byte vectors by value; all of them are inlined into the kernels
// compiled for AVX2 / AVX-512, so the calling convention GCC warns about is never used. (GCC reports
// it when the translation unit ends, hence no matching pop.)
#if defined(__GNUC__)  // GCC and Clang
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

namespace sharc::simd {

// Vectors of W doubles (GCC and Clang vector extensions): elementwise arithmetic, scalar operands
// broadcast. Plain C++ leaves the activation scalar, and std::exp / std::tanh are opaque library calls
// that the compiler cannot vectorise. W = 2 is SSE2 / NEON; W = 4 and 8 are compiled for AVX2 and
// AVX-512 below and chosen at run time.
// (Spelled out per width: GCC drops a vector_size attribute that depends on a template parameter.)
template <int W>
struct Vectors;
template <>
struct Vectors<2> {
  using D = double __attribute__((vector_size(16)));
  using U = std::uint64_t __attribute__((vector_size(16)));
};
template <>
struct Vectors<4> {
  using D = double __attribute__((vector_size(32)));
  using U = std::uint64_t __attribute__((vector_size(32)));
};
template <>
struct Vectors<8> {
  using D = double __attribute__((vector_size(64)));
  using U = std::uint64_t __attribute__((vector_size(64)));
};
template <int W>
using Vd = typename Vectors<W>::D;
template <int W>
using Vu = typename Vectors<W>::U;
static_assert(sizeof(Vd<2>) == 16 && sizeof(Vd<4>) == 32 && sizeof(Vd<8>) == 64 && sizeof(Vu<8>) == 64);

constexpr std::size_t kMaxWidth = 8;  // doubles in the widest vector (AVX-512)

template <int W>
[[gnu::always_inline]] inline Vd<W> splat(double x) noexcept {
  return Vd<W>{} + x;
}
template <int W>
[[gnu::always_inline]] inline Vd<W> load(const double* p) noexcept {
  Vd<W> v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
template <int W>
[[gnu::always_inline]] inline void store(double* p, Vd<W> v) noexcept {
  std::memcpy(p, &v, sizeof v);
}

// Clamps to [lo, hi]; a NaN compares false and passes through, so it propagates as with std::tanh.
// On AVX and AVX-512 the two selects are vmaxpd(lo, x) (lo > x ? lo : x) and vminpd(hi, x)
// (hi < x ? hi : x), which return their second operand, x, for a NaN as the selects do: one operation
// each instead of a comparison and a blend.
template <int W>
[[gnu::always_inline]] inline Vd<W> clamp(Vd<W> x, double lo, double hi) noexcept {
#ifdef SHARC_SIMD_GCC_ASM
  if constexpr (W >= 4) {
    asm("vmaxpd %2, %1, %0" : "=v"(x) : "v"(splat<W>(lo)), "vm"(x));
    asm("vminpd %2, %1, %0" : "=v"(x) : "v"(splat<W>(hi)), "vm"(x));
    return x;
  }
#endif
  x = x < lo ? splat<W>(lo) : x;
  return x > hi ? splat<W>(hi) : x;
}

// exp(x) for x in [-708, 708] (callers clamp). x = n ln2 + r with |r| <= ln2/2, ln2 in two parts so
// that n ln2 is exact (Cody-Waite); exp(r) by a degree-10 Chebyshev fit (2e-16 relative);
// 2^n written straight into the exponent bits. Error: a few ulp.
template <int W>
[[gnu::always_inline]] inline Vd<W> exp_bounded(Vd<W> x) noexcept {
  constexpr double kLog2e = 0x1.71547652b82fep0;
  constexpr double kLn2Hi = 0x1.62e42fefa3800p-1;  // trailing zero bits: n * kLn2Hi is exact
  constexpr double kLn2Lo = 0x1.ef35793c76730p-45;
  constexpr double kRound = 0x1.8p52;  // adding it rounds to an integer kept in the low mantissa bits
  const Vd<W> shifted = x * kLog2e + kRound;
  const Vd<W> n = shifted - kRound;
  const Vd<W> r = (x - n * kLn2Hi) - n * kLn2Lo;
  // Estrin's scheme: the same polynomial as Horner's but a third of its dependency chain, which is what
  // bounds a single classify() (the activations of one layer wait for it).
  const Vd<W> r2 = r * r;
  const Vd<W> r4 = r2 * r2;
  const Vd<W> r8 = r4 * r4;
  const Vd<W> q0 = r * 0x1.000000000001ep+0 + 1.0;
  const Vd<W> q1 = r * 0x1.555555554b757p-3 + 0x1.0000000000005p-1;
  const Vd<W> q2 = r * 0x1.1111112dd67c5p-7 + 0x1.55555555520afp-5;
  const Vd<W> q3 = r * 0x1.a01978c6baf81p-13 + 0x1.6c16c17f43a58p-10;
  const Vd<W> q4 = r * 0x1.72faf024b693bp-19 + 0x1.a019a66a75dd4p-16;
  const Vd<W> s0 = q1 * r2 + q0;
  const Vd<W> s1 = q3 * r2 + q2;
  const Vd<W> s2 = r2 * 0x1.28a2c0a7209fbp-22 + q4;
  const Vd<W> p = (s2 * r8 + s1 * r4) + s0;
  // The low 12 bits of `shifted` hold n (two's complement); n + 1023 is the biased exponent of 2^n.
  // (__builtin_bit_cast is what std::bit_cast is in libstdc++ and libc++; the libc++ of emscripten 3.1.6,
  // the WebAssembly build's compiler, has no std::bit_cast yet.)
#ifdef SHARC_SIMD_GCC_ASM
  if constexpr (W == 8) {
    // The same 2^n in one operation: vscalefpd(1, n) is 1 * 2^floor(n), exact for an integer n in
    // [-1022, 1023].
    Vd<W> two_n;
    asm("vscalefpd %2, %1, %0" : "=v"(two_n) : "v"(splat<W>(1.0)), "vm"(n));
    return p * two_n;
  }
#endif
  const Vu<W> biased = (__builtin_bit_cast(Vu<W>, shifted) + 1023u) << 52;
  return p * __builtin_bit_cast(Vd<W>, biased);
}

// tanh(x) = (e^2x - 1) / (e^2x + 1). |tanh(x)| rounds to 1 beyond |x| = 19.1, so clamping at 20 changes
// nothing; near 0 the absolute error stays at a few 1e-17.
template <int W>
[[gnu::always_inline]] inline Vd<W> tanh_fast(Vd<W> x) noexcept {
  const Vd<W> e = exp_bounded<W>(2.0 * clamp<W>(x, -20.0, 20.0));
  return (e - 1.0) / (e + 1.0);
}

// Square root per lane, correctly rounded. Written as a loop so that it stays generic (an intrinsic
// would tie it to one target); compiled with -fno-math-errno (CMakeLists.txt) the loop is one
// vsqrtpd / sqrtpd in each kernel, without it a library call per lane.
template <int W>
[[gnu::always_inline]] inline Vd<W> sqrt(Vd<W> x) noexcept {
  for (int i = 0; i < W; ++i) x[i] = __builtin_sqrt(x[i]);
  return x;
}

// atan2(y, x) for y >= 0 (a cross product's norm), in [0, pi]; 0 when both are 0. t = min / max in
// [0, 1], reduced to |u| <= tan(pi/8) by atan(t) = pi/4 + atan((t - 1) / (t + 1)); there
// atan(u) = u + u z g(z), z = u^2, with g a degree-10 Chebyshev interpolant of
// (atan(sqrt z) / sqrt z - 1) / z (7e-18 relative; scripts/fit_atan.py). A few ulp from std::atan2.
template <int W>
[[gnu::always_inline]] inline Vd<W> atan2_upper(Vd<W> y, Vd<W> x) noexcept {
  constexpr double kPi = 0x1.921fb54442d18p+1;
  constexpr double kTanPi8 = 0x1.a827999fcef32p-2;
  const Vd<W> ax = x < 0.0 ? -x : x;
  const Vd<W> lo = y < ax ? y : ax;
  const Vd<W> hi = y < ax ? ax : y;
  const Vd<W> t = hi > 0.0 ? lo / (hi > 0.0 ? hi : splat<W>(1.0)) : splat<W>(0.0);
  const Vd<W> u = t > kTanPi8 ? (t - 1.0) / (t + 1.0) : t;
  const Vd<W> z = u * u;
  const Vd<W> z2 = z * z;
  const Vd<W> z4 = z2 * z2;
  const Vd<W> z8 = z4 * z4;
  // Estrin's scheme, as in exp_bounded.
  const Vd<W> q0 = z * 0x1.999999999934cp-3 + -0x1.5555555555555p-2;
  const Vd<W> q1 = z * 0x1.c71c71853d7fap-4 + -0x1.2492492436201p-3;
  const Vd<W> q2 = z * 0x1.3b1263064f6b9p-4 + -0x1.745d0b28a7e37p-4;
  const Vd<W> q3 = z * 0x1.dfe6497e96323p-5 + -0x1.10fa77b1a6d57p-4;
  const Vd<W> q4 = z * 0x1.4162c02b1dda3p-5 + -0x1.a0999c632b6edp-5;
  const Vd<W> s0 = q1 * z2 + q0;
  const Vd<W> s1 = q3 * z2 + q2;
  const Vd<W> s2 = z2 * -0x1.3a31b1c0fd3b7p-6 + q4;
  const Vd<W> g = (s2 * z8 + s1 * z4) + s0;
  Vd<W> a = u + u * z * g;
  a = t > kTanPi8 ? a + kPi / 4 : a;
  a = y > ax ? kPi / 2 - a : a;
  return x < 0.0 ? kPi - a : a;
}

// The widest kernel this CPU runs, capped by `requested` unless that is 0.
inline int choose_width(int requested = 0) noexcept {
  int width = 2;
#ifdef SHARC_SIMD_X86_KERNELS
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) width = 4;
  // VL and FMA too: the 8-wide kernels also run 4- and 2-wide vectors (the rest of a batch), and those
  // must contract a * b + c into an FMA exactly as the 8-wide code does, or a batch's rounding would
  // depend on how many inputs it has.
  if (width == 4 && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
      __builtin_cpu_supports("avx512vl"))
    width = 8;
#endif
  return requested == 0 ? width : std::min(width, requested);
}

}  // namespace sharc::simd
