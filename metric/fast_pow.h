#pragma once
// uⁿ over arrays of float, u ≥ 0 and n > 0, in branch-free arithmetic the
// compiler vectorises: the fit's power tables raise every sample of every
// phase they hold (about a billion for the paper's table), and Eigen's float
// log and exp cost 6 ns a sample on SSE2. Internal; not installed.
namespace plm::kernels {

// out[i] = u[i]ⁿ: e^(n ln u), with ln u from the float's exponent and an
// atanh series of its mantissa, and e^y from 2^k and a Taylor series.
// Relative error below 2e-7·(1 + |n ln u|) (the float rounding of n ln u
// itself). u below the smallest normal float (about 1.2e-38) counts as 0,
// and 0ⁿ = 0; so does a result below about 1.6e-38 (n ln u < −87).
// out may equal u. Built for AVX2 too, picked at run time where the CPU has
// it; both give the same values.
void pow_positive(const float* u, float* out, int count, float n);

// The portable 4-lane build alone (for the test that both agree).
void pow_positive_portable(const float* u, float* out, int count, float n);

}  // namespace plm::kernels
