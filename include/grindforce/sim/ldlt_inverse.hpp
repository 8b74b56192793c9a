#pragma once
//! \file ldlt_inverse.hpp
//! \brief The inverse of a 6x6 matrix from its Eigen LDLT factorisation, in Eigen's own arithmetic
//! without its run-time blocking, two columns at a time: the damped least-squares IK's A^-1, about
//! 100 ns sooner per step.

#include <Eigen/Cholesky>
#include <Eigen/Core>

//! 1 where ldlt_inverse's own loops are Eigen's arithmetic: Eigen 3.4 vectorised for x86-64
//! without fused multiply-adds (Eigen's block-panel kernel then adds each product separately, in
//! the order the loops follow). Elsewhere ldlt_inverse is Eigen's own solve.
#if defined(__x86_64__) && !defined(__FMA__) && !defined(__FP_FAST_FMA) && !defined(EIGEN_VECTORIZE_FMA) &&             \
    !defined(EIGEN_HAS_SINGLE_INSTRUCTION_MADD) && !defined(EIGEN_DONT_VECTORIZE) && EIGEN_VERSION_AT_LEAST(3, 4, 0) && \
    !EIGEN_VERSION_AT_LEAST(3, 4, 90)
#define GRINDFORCE_LDLT_INVERSE_LOOPS 1
#else
#define GRINDFORCE_LDLT_INVERSE_LOOPS 0
#endif

namespace grindforce::sim {

//! A 6x6 matrix of doubles.
using Matrix6d = Eigen::Matrix<double, 6, 6>;

namespace detail {
//! ldlt_inverse's fixed-size loops (ldlt_inverse.cpp; built where GRINDFORCE_LDLT_INVERSE_LOOPS is 1).
Matrix6d ldlt_inverse_loops(const Eigen::LDLT<Matrix6d>& ldlt) noexcept;
}  // namespace detail

//! `ldlt.solve(Matrix6d::Identity())`, the same doubles bit for bit, computed by fixed-size loops.
//!
//! Eigen 3.4 solves with a matrix right-hand side through its blocked triangular solver: the
//! permutation, then the unit lower triangle L in vertical panels of max(mr, nr) rows of its
//! general block-panel kernel (4 for doubles in SSE2), each panel by forward substitution
//! (x_r -= x_i L_ri, i in the panel) and the rows below it by the kernel (x_r -= sum over the panel
//! of L_rk x_k, summed from zero in k's order), then the division by D (a row zeroed where
//! |D_i| <= the smallest normal double), then L^T the same way from the bottom (each row's panel
//! sum from zero, in the columns' order), then the permutation back. The loops perform those
//! operations in that order. Where that is not Eigen's arithmetic (GRINDFORCE_LDLT_INVERSE_LOOPS is
//! 0: fused multiply-adds, another architecture or version of Eigen) this is Eigen's solve itself,
//! compiled here with the caller's flags, so the result is Eigen's on every build.
inline Matrix6d ldlt_inverse(const Eigen::LDLT<Matrix6d>& ldlt) noexcept {
#if GRINDFORCE_LDLT_INVERSE_LOOPS
  return detail::ldlt_inverse_loops(ldlt);
#else
  return ldlt.solve(Matrix6d::Identity());
#endif
}

}  // namespace grindforce::sim
