#pragma once
//! \file ldlt_inverse.hpp
//! \brief The inverse of a 6x6 matrix from its Eigen LDLT factorisation, in Eigen's own arithmetic
//! without its run-time blocking: the damped least-squares IK's A^-1, about 0.2 us sooner per step.

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace grindforce::sim {

//! A 6x6 matrix of doubles.
using Matrix6d = Eigen::Matrix<double, 6, 6>;

//! `ldlt.solve(Matrix6d::Identity())`, the same doubles bit for bit, computed by fixed-size loops.
//!
//! Eigen 3.4 solves with a matrix right-hand side through its blocked triangular solver: the
//! permutation, then the unit lower triangle L in vertical panels of max(mr, nr) rows of its
//! general block-panel kernel (4 for doubles in SSE2), each panel by forward substitution
//! (x_r -= x_i L_ri, i in the panel) and the rows below it by the kernel (x_r -= sum over the panel
//! of L_rk x_k, summed from zero in k's order), then the division by D (a row zeroed where
//! |D_i| <= the smallest normal double), then L^T the same way from the bottom (each row's panel
//! sum from zero, in the columns' order), then the permutation back. This function performs those
//! operations in that order. Where Eigen fuses multiply-adds (EIGEN_VECTORIZE_FMA) or is another
//! version than 3.4, it calls Eigen's solve instead, so the result is Eigen's on every build.
Matrix6d ldlt_inverse(const Eigen::LDLT<Matrix6d>& ldlt) noexcept;

}  // namespace grindforce::sim
