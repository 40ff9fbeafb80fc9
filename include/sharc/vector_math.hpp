#pragma once
//! The classifier's vectorised exp and tanh (src/core/mlp.cpp) over whole arrays, on the widest vectors
//! the CPU has. The trainer uses them so that training and the controller compute the same activation,
//! and because std::tanh, one opaque library call per element, would take a third of training time.

#include <cstddef>

namespace sharc {

//! x[i] = tanh(x[i]) for i < n; a few ulp from std::tanh, NaN propagates. `simd_width`: 0 for the
//! widest vectors this CPU runs, 2, 4 or 8 to cap them.
void tanh_in_place(double* x, std::size_t n, int simd_width = 0) noexcept;
//! x[i] = exp(x[i]) for i < n, arguments clamped to [-708, 708] (never inf, never subnormal); a few ulp.
void exp_in_place(double* x, std::size_t n, int simd_width = 0) noexcept;

}  // namespace sharc
