#pragma once
// One byte per coordinate: the coarse copy of a FrameIndex bound's
// coordinates e, a lower bound of their Euclidean distance that reads a
// quarter of the float rows' bytes (docs/metric-runtime.md). Internal to the
// runtime (frame_index.cpp); not installed.
//
// The coordinates are quantised on one step δ from a per-coordinate origin,
//   c_d = round((e_d − low_d) / δ), clamped to [0, 127],
// and each point keeps its residual r = |e − low − δ·c|. For two points,
// by the triangle inequality,
//   |e − e'| >= δ·|c − c'| − r − r',
// where |c − c'|² = |c|² + |c'|² − 2 c·c' is a sum of integers: exact, and
// the same on every instruction set. Seven bits, not eight, so that the dot
// product runs on AVX2's byte multiply-add (two 7-bit products fit its
// 16-bit sums) where the CPU has it; else portable code.
#include <cstdint>
#include <vector>

namespace plm::coarse {

// Bytes of one code row: the coordinates rounded up to whole 32-byte chunks
// (the padding codes are 0 in every row, so they add nothing).
int row_bytes(int dims);

// Most coordinates a row may have: |c − c'|² must fit an int32.
constexpr int kMaxDims = 30000;

constexpr int kLevels = 127;  // codes are 0 ... kLevels

// The step that puts the widest of the ranges [low_d, high_d] on kLevels steps
// (1 when every range is empty).
double step_for(const std::vector<double>& low, const std::vector<double>& high);

// Codes of e (low.size() coordinates) on the grid (low, step) into `row`
// (row_bytes(low.size()) bytes, padding zeroed); returns e's residual r.
double encode(const std::vector<double>& low, double step, const double* e, uint8_t* row);

// |c|² of a row of `stride` bytes.
int32_t squared_norm(const uint8_t* row, int stride);

// Rows of codes: row i at first + i·stride, and their |c|².
struct CodeRows {
  const uint8_t* first = nullptr;
  const int32_t* norms = nullptr;
  int stride = 0;  // row_bytes(dims)
};

// |q − c|² of the query row q (|q|² = q_norm) against `count` rows: rows
// 0, 1, ... of `rows` (idx null), or rows idx[i], into out[i].
void squared_distances(CodeRows rows, int count, const int* idx, const uint8_t* q, int32_t q_norm, int32_t* out);
// The portable code alone (what the AVX2 path is tested against).
void squared_distances_portable(CodeRows rows, int count, const int* idx, const uint8_t* q, int32_t q_norm,
                                int32_t* out);

}  // namespace plm::coarse
