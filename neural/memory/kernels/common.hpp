#pragma once
/// @file
/// What the recall's kernels of every instruction set share (included by
/// neural/memory/recall.cpp through kernel_set.hpp only: the kernels have
/// internal linkage, so they inline there as in one file).
///
/// The AVX2 and AVX-512 kernels give the same results: the float sums are
/// laid out the same way (lanes are units or slots, summed in the same
/// order), so a recall does not depend on the CPU. The portable build's
/// product is Eigen's, whose order differs (see recall_kernels).

#include <cstdint>
#include <cstring>

namespace darwin::neural::memory::kernels {
namespace {

// The next float above x >= 0 (std::nextafter without the library call).
float next_up(float x) {
  uint32_t b;
  std::memcpy(&b, &x, sizeof b);
  ++b;
  std::memcpy(&x, &b, sizeof b);
  return x;
}

// One pass over the slots' u (8 at a time, slots padded with u = 0): the
// sums of V over all, the sheet's and the cue's slots, and the largest V
// of a context slot and of a cue slot (u >= 0 on every slot at a step's
// start: a slot whose u fell to 0 or below was left). sum_slots computes it.
struct step_sums {
  float all = 0, sheet = 0, cue = 0, context_max = 0, cue_max = 0;
};

} // namespace
} // namespace darwin::neural::memory::kernels
