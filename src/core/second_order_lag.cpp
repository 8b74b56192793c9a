#include "grindforce/core/second_order_lag.hpp"

#include <Eigen/Core>
#include <numbers>
#include <unsupported/Eigen/MatrixFunctions>

namespace grindforce {

SecondOrderLagStep discretize_second_order_lag(double natural_frequency_hz, double damping_ratio, double ts) {
  // exp([[A, B], [0, 0]] ts) holds phi = exp(A ts) and gamma = int_0^ts exp(A s) B ds
  const double wn = 2.0 * std::numbers::pi * natural_frequency_hz;
  Eigen::Matrix3d aug = Eigen::Matrix3d::Zero();
  aug << 0.0, 1.0, 0.0, -wn * wn, -2.0 * damping_ratio * wn, wn * wn, 0.0, 0.0, 0.0;
  const Eigen::Matrix3d e = (aug * ts).exp();
  SecondOrderLagStep step;
  step.phi[0][0] = e(0, 0);
  step.phi[0][1] = e(0, 1);
  step.phi[1][0] = e(1, 0);
  step.phi[1][1] = e(1, 1);
  step.gamma[0] = e(0, 2);
  step.gamma[1] = e(1, 2);
  return step;
}

}  // namespace grindforce
