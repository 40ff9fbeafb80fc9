#pragma once
//! The classifier's vectorised exp and tanh (src/core/mlp.cpp) over whole arrays, on the widest vectors
//! the CPU has. The trainer uses them so that training and the controller compute the same activation,
//! and because std::tanh, one opaque library call per element, was a third of training time.

#include <cstddef>

namespace sharc::detail {

//! x[i] = tanh(x[i]) for i < n; a few ulp from std::tanh, NaN propagates.
void tanh_in_place(double* x, std::size_t n) noexcept;
//! x[i] = exp(x[i]) for i < n, arguments clamped to [-708, 708] (never inf, never subnormal); a few ulp.
void exp_in_place(double* x, std::size_t n) noexcept;
//! The same on vectors of `width` doubles (2, 4 or 8, capped by what the CPU has), for tests.
void tanh_in_place(int width, double* x, std::size_t n) noexcept;
void exp_in_place(int width, double* x, std::size_t n) noexcept;

}  // namespace sharc::detail
